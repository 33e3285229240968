<?xml version="1.0" encoding="UTF-8"?>
<!-- Both lanes continue into the single lane and zip. The right lane's
     connector is a 64-m taper through the long junction (lanedrop.nod.xml):
     a smoothstep, at most 4.3 degrees. Input coordinates (node d at 0,0). -->
<connections>
    <connection from="two" to="one" fromLane="0" toLane="0" shape="-56.00,-4.80 -52.00,-4.76 -48.00,-4.66 -44.00,-4.50 -40.00,-4.30 -36.00,-4.06 -32.00,-3.79 -28.00,-3.50 -24.00,-3.20 -20.00,-2.90 -16.00,-2.61 -12.00,-2.34 -8.00,-2.10 -4.00,-1.90 0.00,-1.74 4.00,-1.64 8.00,-1.60"/>
    <connection from="two" to="one" fromLane="1" toLane="0"/>
</connections>
