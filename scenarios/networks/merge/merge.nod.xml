<?xml version="1.0" encoding="UTF-8"?>
<!-- A motorway on-ramp: the ramp joins at m, its acceleration lane ends at a. -->
<nodes>
    <node id="w" x="-900.0" y="0.0"/>
    <node id="r" x="-500.0" y="-100.0"/>
    <node id="m" x="0.0" y="0.0" type="priority"/>
    <node id="a" x="220.0" y="0.0" type="priority"/>
    <node id="e" x="1000.0" y="0.0"/>
</nodes>
