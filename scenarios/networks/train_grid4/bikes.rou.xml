<?xml version="1.0" encoding="UTF-8"?>
<!-- train_grid4: cyclists along rows 1 and 2. Written by make_demand.py; do not edit. -->
<routes>
    <flow id="bike0" type="bike" begin="0.0" end="3600" period="14.0" from="left1A1" to="D1right1" departLane="0" departSpeed="desired"/>
    <flow id="bike1" type="bike" begin="3.0" end="3600" period="13.0" from="right2D2" to="A2left2" departLane="0" departSpeed="desired"/>
</routes>
