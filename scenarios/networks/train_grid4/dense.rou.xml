<?xml version="1.0" encoding="UTF-8"?>
<!-- train_grid4: heavy flows into junctions B2 and C1 (queues). Written by make_demand.py; do not edit. -->
<routes>
    <flow id="dense0" type="cars" begin="0.0" end="3600" period="3.0" from="left2A2" to="D2right2" departLane="best" departSpeed="max"/>
    <flow id="dense3" type="cars" begin="0.4" end="3600" period="3.5" from="top2C3" to="C0bottom2" departLane="best" departSpeed="max"/>
    <flow id="dense1" type="cars" begin="1.3" end="3600" period="3.5" from="bottom1B0" to="B3top1" departLane="best" departSpeed="max"/>
    <flow id="dense2" type="cars" begin="2.6" end="3600" period="3.0" from="right1D1" to="A1left1" departLane="best" departSpeed="max"/>
    <flow id="dense4" type="cars" begin="5.2" end="3600" period="9.0" from="left2A2" to="C3top2" departLane="best" departSpeed="max"/>
    <flow id="dense5" type="cars" begin="6.5" end="3600" period="9.0" from="right1D1" to="B0bottom1" departLane="best" departSpeed="max"/>
</routes>
