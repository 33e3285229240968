<?xml version="1.0" encoding="UTF-8"?>
<!-- An urban road narrowing from two lanes to one (zipper merge at d). -->
<nodes>
    <node id="u" x="-600.0" y="0.0"/>
    <node id="d" x="0.0" y="0.0" type="zipper"/>
    <node id="v" x="700.0" y="0.0"/>
</nodes>
