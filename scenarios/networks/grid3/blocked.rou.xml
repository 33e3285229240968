<?xml version="1.0" encoding="UTF-8"?>
<!-- grid3: cars standing in a lane all hour. Written by make_demand.py; do not edit. -->
<routes>
    <vehicle id="blocker_A1B1" type="blocker" depart="0.0" departLane="0" departPos="120.0" departSpeed="0"><route edges="A1B1"/><stop lane="A1B1_0" endPos="120.0" duration="3600"/></vehicle>
    <vehicle id="blocker_B0B1" type="blocker" depart="0.0" departLane="0" departPos="110.0" departSpeed="0"><route edges="B0B1"/><stop lane="B0B1_0" endPos="110.0" duration="3600"/></vehicle>
    <vehicle id="blocker_C1B1" type="blocker" depart="0.0" departLane="0" departPos="125.0" departSpeed="0"><route edges="C1B1"/><stop lane="C1B1_0" endPos="125.0" duration="3600"/></vehicle>
    <vehicle id="blocker_B2B1" type="blocker" depart="0.0" departLane="1" departPos="115.0" departSpeed="0"><route edges="B2B1"/><stop lane="B2B1_1" endPos="115.0" duration="3600"/></vehicle>
</routes>
