<?xml version="1.0" encoding="UTF-8"?>
<edges>
    <edge id="two" from="u" to="d" priority="2" numLanes="2" speed="13.89"/>
    <edge id="one" from="d" to="v" priority="2" numLanes="1" speed="13.89"/>
</edges>
