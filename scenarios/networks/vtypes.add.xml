<?xml version="1.0" encoding="UTF-8"?>
<!-- Vehicle types of the synthetic suites (every scenario on a generated or
     hand-written network loads this file as an additional file). -->
<additional>
    <!-- Background traffic: mostly cars, some vans and trucks (drawn with the scenario seed). -->
    <vTypeDistribution id="cars">
        <vType id="car" vClass="passenger" length="4.6" width="1.8" accel="2.6" decel="4.5" sigma="0.5" probability="0.85"/>
        <vType id="van" vClass="delivery" length="6.5" width="2.1" accel="2.0" decel="4.0" sigma="0.5" probability="0.10"/>
        <vType id="truck" vClass="truck" length="10.0" width="2.5" accel="1.3" decel="4.0" sigma="0.5" maxSpeed="25.0" probability="0.05"/>
    </vTypeDistribution>
    <!-- Cyclists share the car lanes (no sublane model: one per lane width). -->
    <vType id="bike" vClass="bicycle" length="1.7" width="0.65" minGap="0.5" accel="1.2" decel="3.0" sigma="0.5" maxSpeed="5.5" speedDev="0.15"/>
    <!-- Parked or broken-down cars that block a lane. -->
    <vType id="blocker" vClass="passenger" length="4.6" width="1.8"/>
</additional>
