<?xml version="1.0" encoding="UTF-8"?>
<!-- The ramp joins on the right (lane 0 of mw_accel, no continuation at a);
     at d the right lane zips into the middle one. -->
<connections>
    <connection from="mw_in" to="mw_accel" fromLane="0" toLane="1"/>
    <connection from="mw_in" to="mw_accel" fromLane="1" toLane="2"/>
    <connection from="mw_in" to="mw_accel" fromLane="2" toLane="3"/>
    <connection from="mw_ramp" to="mw_accel" fromLane="0" toLane="0"/>
    <connection from="mw_accel" to="mw_mid" fromLane="1" toLane="0"/>
    <connection from="mw_accel" to="mw_mid" fromLane="2" toLane="1"/>
    <connection from="mw_accel" to="mw_mid" fromLane="3" toLane="2"/>
    <connection from="mw_mid" to="mw_out" fromLane="0" toLane="0"/>
    <connection from="mw_mid" to="mw_out" fromLane="1" toLane="0"/>
    <connection from="mw_mid" to="mw_out" fromLane="2" toLane="1"/>
</connections>
