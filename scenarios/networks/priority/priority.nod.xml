<?xml version="1.0" encoding="UTF-8"?>
<!-- Four-arm junction without lights: major road W-E, minor road S-N. -->
<nodes>
    <node id="C" x="0.0" y="0.0" type="priority"/>
    <node id="W" x="-400.0" y="0.0"/>
    <node id="E" x="400.0" y="0.0"/>
    <node id="S" x="0.0" y="-400.0"/>
    <node id="N" x="0.0" y="400.0"/>
</nodes>
