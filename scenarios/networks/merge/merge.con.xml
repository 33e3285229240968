<?xml version="1.0" encoding="UTF-8"?>
<!-- The ramp feeds the acceleration lane (accel_0), which has no continuation. -->
<connections>
    <connection from="main_in" to="accel" fromLane="0" toLane="1"/>
    <connection from="main_in" to="accel" fromLane="1" toLane="2"/>
    <connection from="ramp" to="accel" fromLane="0" toLane="0"/>
    <connection from="accel" to="main_out" fromLane="1" toLane="0"/>
    <connection from="accel" to="main_out" fromLane="2" toLane="1"/>
</connections>
