<?xml version="1.0" encoding="UTF-8"?>
<!-- train_town: cyclists riding across the town west-east and east-west. Written by make_demand.py; do not edit. -->
<routes>
    <flow id="bike_left0A0" type="bike" begin="0.0" end="3600" period="25.0" from="left0A0" to="D0right0" departLane="best" departSpeed="desired"/>
    <flow id="bike_left1A1" type="bike" begin="3.1" end="3600" period="25.0" from="left1A1" to="D1right1" departLane="best" departSpeed="desired"/>
    <flow id="bike_right0D0" type="bike" begin="6.2" end="3600" period="25.0" from="right0D0" to="A0left0" departLane="best" departSpeed="desired"/>
    <flow id="bike_right1D1" type="bike" begin="9.3" end="3600" period="25.0" from="right1D1" to="A1left1" departLane="best" departSpeed="desired"/>
</routes>
