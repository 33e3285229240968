<?xml version="1.0" encoding="UTF-8"?>
<!-- crossings: cyclists riding straight across the town. Written by make_demand.py; do not edit. -->
<routes>
    <flow id="bike_left0A0" type="bike" begin="0.0" end="3600" period="30.0" from="left0A0" to="C0right0" departLane="best" departSpeed="desired"/>
    <flow id="bike_left1A1" type="bike" begin="3.1" end="3600" period="30.0" from="left1A1" to="C1right1" departLane="best" departSpeed="desired"/>
    <flow id="bike_right0C0" type="bike" begin="6.2" end="3600" period="30.0" from="right0C0" to="A0left0" departLane="best" departSpeed="desired"/>
    <flow id="bike_right1C1" type="bike" begin="9.3" end="3600" period="30.0" from="right1C1" to="A1left1" departLane="best" departSpeed="desired"/>
    <flow id="bike_bottom0A0" type="bike" begin="12.4" end="3600" period="30.0" from="bottom0A0" to="A1top0" departLane="best" departSpeed="desired"/>
    <flow id="bike_bottom1B0" type="bike" begin="15.5" end="3600" period="30.0" from="bottom1B0" to="B1top1" departLane="best" departSpeed="desired"/>
    <flow id="bike_bottom2C0" type="bike" begin="18.6" end="3600" period="30.0" from="bottom2C0" to="C1top2" departLane="best" departSpeed="desired"/>
    <flow id="bike_top0A1" type="bike" begin="21.7" end="3600" period="30.0" from="top0A1" to="A0bottom0" departLane="best" departSpeed="desired"/>
    <flow id="bike_top1B1" type="bike" begin="24.8" end="3600" period="30.0" from="top1B1" to="B0bottom1" departLane="best" departSpeed="desired"/>
    <flow id="bike_top2C1" type="bike" begin="27.9" end="3600" period="30.0" from="top2C1" to="C0bottom2" departLane="best" departSpeed="desired"/>
</routes>
