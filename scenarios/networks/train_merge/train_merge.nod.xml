<?xml version="1.0" encoding="UTF-8"?>
<!-- Training: a three-lane motorway with an on-ramp (parallel acceleration
     lane ending at a), then a lane drop from three lanes to two at d. -->
<nodes>
    <node id="w" x="-1000.0" y="0.0"/>
    <node id="r" x="-600.0" y="-120.0"/>
    <node id="m" x="0.0" y="0.0" type="priority"/>
    <node id="a" x="300.0" y="0.0" type="priority"/>
    <node id="d" x="900.0" y="0.0" type="zipper"/>
    <node id="e" x="1700.0" y="0.0"/>
</nodes>
