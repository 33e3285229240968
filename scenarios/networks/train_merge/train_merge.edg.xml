<?xml version="1.0" encoding="UTF-8"?>
<!-- 100 km/h motorway, ramp from the south (right) side at 70 km/h. -->
<edges>
    <edge id="mw_in" from="w" to="m" priority="3" numLanes="3" speed="27.78"/>
    <edge id="mw_ramp" from="r" to="m" priority="1" numLanes="1" speed="19.44"/>
    <edge id="mw_accel" from="m" to="a" priority="3" numLanes="4" speed="27.78"/>
    <edge id="mw_mid" from="a" to="d" priority="3" numLanes="3" speed="27.78"/>
    <edge id="mw_out" from="d" to="e" priority="3" numLanes="2" speed="27.78"/>
</edges>
