<?xml version="1.0" encoding="UTF-8"?>
<!-- An urban road narrowing from two lanes to one (zipper merge at d). The
     junction is drawn 64 m long so that the right lane's connector can taper
     (lanedrop.con.xml); netconvert's own shape is 16 m. -->
<nodes>
    <node id="u" x="-600.0" y="0.0"/>
    <node id="d" x="0.0" y="0.0" type="zipper" shape="-56.0,0.0 8.0,0.0 8.0,-3.2 -56.0,-6.4"/>
    <node id="v" x="700.0" y="0.0"/>
</nodes>
