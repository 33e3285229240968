<?xml version="1.0" encoding="UTF-8"?>
<!-- grid3: cyclists in the right lane along row 1 and column B. Written by make_demand.py; do not edit. -->
<routes>
    <flow id="bike0" type="bike" begin="0.0" end="3600" period="12.0" from="left1A1" to="C1right1" departLane="0" departSpeed="desired"/>
    <flow id="bike1" type="bike" begin="2.0" end="3600" period="15.0" from="right1C1" to="A1left1" departLane="0" departSpeed="desired"/>
    <flow id="bike2" type="bike" begin="4.0" end="3600" period="14.0" from="bottom1B0" to="B2top1" departLane="0" departSpeed="desired"/>
    <flow id="bike3" type="bike" begin="6.0" end="3600" period="16.0" from="top1B2" to="B0bottom1" departLane="0" departSpeed="desired"/>
</routes>
