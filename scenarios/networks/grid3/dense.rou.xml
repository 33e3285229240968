<?xml version="1.0" encoding="UTF-8"?>
<!-- grid3: heavy flows into junction B1 from all four sides (queues). Written by make_demand.py; do not edit. -->
<routes>
    <flow id="dense0" type="cars" begin="0.0" end="3600" period="3.0" from="left1A1" to="C1right1" departLane="best" departSpeed="max"/>
    <flow id="dense4" type="cars" begin="0.4" end="3600" period="4.0" from="top1B2" to="B0bottom1" departLane="best" departSpeed="max"/>
    <flow id="dense1" type="cars" begin="1.1" end="3600" period="9.0" from="left1A1" to="B2top1" departLane="best" departSpeed="max"/>
    <flow id="dense2" type="cars" begin="2.2" end="3600" period="4.0" from="right1C1" to="A1left1" departLane="best" departSpeed="max"/>
    <flow id="dense3" type="cars" begin="3.3" end="3600" period="3.5" from="bottom1B0" to="B2top1" departLane="best" departSpeed="max"/>
    <flow id="dense5" type="cars" begin="5.5" end="3600" period="10.0" from="top1B2" to="C1right1" departLane="best" departSpeed="max"/>
</routes>
