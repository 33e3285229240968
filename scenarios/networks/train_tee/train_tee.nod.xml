<?xml version="1.0" encoding="UTF-8"?>
<!-- Training: a T-junction (stem from the south) and, 350 m east, a
     four-arm priority crossing, on a major road W-E; no lights. -->
<nodes>
    <node id="W" x="-450.0" y="0.0"/>
    <node id="T" x="0.0" y="0.0" type="priority"/>
    <node id="X" x="350.0" y="0.0" type="priority"/>
    <node id="E" x="800.0" y="0.0"/>
    <node id="TS" x="0.0" y="-400.0"/>
    <node id="XS" x="350.0" y="-380.0"/>
    <node id="XN" x="350.0" y="420.0"/>
</nodes>
