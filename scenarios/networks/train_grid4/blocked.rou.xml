<?xml version="1.0" encoding="UTF-8"?>
<!-- train_grid4: cars standing in a lane all hour. Written by make_demand.py; do not edit. -->
<routes>
    <vehicle id="blocker_B1C1" type="blocker" depart="0.0" departLane="0" departPos="100.0" departSpeed="0"><route edges="B1C1"/><stop lane="B1C1_0" endPos="100.0" duration="3600"/></vehicle>
    <vehicle id="blocker_C2C1" type="blocker" depart="0.0" departLane="0" departPos="90.0" departSpeed="0"><route edges="C2C1"/><stop lane="C2C1_0" endPos="90.0" duration="3600"/></vehicle>
    <vehicle id="blocker_A2B2" type="blocker" depart="0.0" departLane="1" departPos="110.0" departSpeed="0"><route edges="A2B2"/><stop lane="A2B2_1" endPos="110.0" duration="3600"/></vehicle>
</routes>
