<?xml version="1.0" encoding="UTF-8"?>
<!-- Major road priority 3 at 60 km/h (two lanes each way between T and X),
     side roads priority 1 at 40 km/h. -->
<edges>
    <edge id="WT" from="W" to="T" priority="3" numLanes="1" speed="16.67"/>
    <edge id="TW" from="T" to="W" priority="3" numLanes="1" speed="16.67"/>
    <edge id="TX" from="T" to="X" priority="3" numLanes="2" speed="16.67"/>
    <edge id="XT" from="X" to="T" priority="3" numLanes="2" speed="16.67"/>
    <edge id="XE" from="X" to="E" priority="3" numLanes="1" speed="16.67"/>
    <edge id="EX" from="E" to="X" priority="3" numLanes="1" speed="16.67"/>
    <edge id="TST" from="TS" to="T" priority="1" numLanes="1" speed="11.11"/>
    <edge id="TTS" from="T" to="TS" priority="1" numLanes="1" speed="11.11"/>
    <edge id="XSX" from="XS" to="X" priority="1" numLanes="1" speed="11.11"/>
    <edge id="XXS" from="X" to="XS" priority="1" numLanes="1" speed="11.11"/>
    <edge id="XNX" from="XN" to="X" priority="1" numLanes="1" speed="11.11"/>
    <edge id="XXN" from="X" to="XN" priority="1" numLanes="1" speed="11.11"/>
</edges>
