<?xml version="1.0" encoding="UTF-8"?>
<!-- Both lanes continue into the single lane and zip. -->
<connections>
    <connection from="two" to="one" fromLane="0" toLane="0"/>
    <connection from="two" to="one" fromLane="1" toLane="0"/>
</connections>
