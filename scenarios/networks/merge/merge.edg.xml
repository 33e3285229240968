<?xml version="1.0" encoding="UTF-8"?>
<!-- Main carriageway 2 lanes at 90 km/h, ramp 1 lane at 60 km/h, 220 m acceleration lane. -->
<edges>
    <edge id="main_in" from="w" to="m" priority="3" numLanes="2" speed="25.0"/>
    <edge id="ramp" from="r" to="m" priority="1" numLanes="1" speed="16.67"/>
    <edge id="accel" from="m" to="a" priority="3" numLanes="3" speed="25.0"/>
    <edge id="main_out" from="a" to="e" priority="3" numLanes="2" speed="25.0"/>
</edges>
