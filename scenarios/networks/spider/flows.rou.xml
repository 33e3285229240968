<?xml version="1.0" encoding="UTF-8"?>
<!-- spider: seeded random origin-destination flows. Written by make_demand.py; do not edit. -->
<routes>
    <flow id="f8" type="cars" begin="0.6" end="3600" period="30.0" from="C1B1" to="B3C3" departLane="best" departSpeed="max"/>
    <flow id="f3" type="cars" begin="0.8" end="3600" period="60.0" from="C3B3" to="C2B2" departLane="best" departSpeed="max"/>
    <flow id="f32" type="cars" begin="1.2" end="3600" period="60.0" from="D2D1" to="C1D1" departLane="best" departSpeed="max"/>
    <flow id="f10" type="cars" begin="2.6" end="3600" period="30.0" from="D2D3" to="D5D1" departLane="best" departSpeed="max"/>
    <flow id="f2" type="cars" begin="4.9" end="3600" period="30.0" from="D2C2" to="C5C1" departLane="best" departSpeed="max"/>
    <flow id="f5" type="cars" begin="6.8" end="3600" period="60.0" from="B5B1" to="B2C2" departLane="best" departSpeed="max"/>
    <flow id="f11" type="cars" begin="7.7" end="3600" period="60.0" from="A1B5" to="B3B4" departLane="best" departSpeed="max"/>
    <flow id="f16" type="cars" begin="8.0" end="3600" period="60.0" from="B3A1" to="C4C5" departLane="best" departSpeed="max"/>
    <flow id="f14" type="cars" begin="8.7" end="3600" period="45.0" from="D5C5" to="B2B1" departLane="best" departSpeed="max"/>
    <flow id="f9" type="cars" begin="9.2" end="3600" period="60.0" from="C5C4" to="B3B2" departLane="best" departSpeed="max"/>
    <flow id="f26" type="cars" begin="9.3" end="3600" period="30.0" from="B3A1" to="C5C1" departLane="best" departSpeed="max"/>
    <flow id="f19" type="cars" begin="9.4" end="3600" period="60.0" from="D1D5" to="A1B5" departLane="best" departSpeed="max"/>
    <flow id="f35" type="cars" begin="9.6" end="3600" period="30.0" from="C5C1" to="D2D1" departLane="best" departSpeed="max"/>
    <flow id="f24" type="cars" begin="10.0" end="3600" period="45.0" from="A1B1" to="C5C1" departLane="best" departSpeed="max"/>
    <flow id="f7" type="cars" begin="10.3" end="3600" period="60.0" from="C1D1" to="C3B3" departLane="best" departSpeed="max"/>
    <flow id="f30" type="cars" begin="11.8" end="3600" period="30.0" from="C1C2" to="B4C4" departLane="best" departSpeed="max"/>
    <flow id="f39" type="cars" begin="11.9" end="3600" period="30.0" from="D4D5" to="B1C1" departLane="best" departSpeed="max"/>
    <flow id="f13" type="cars" begin="13.0" end="3600" period="60.0" from="C5B5" to="D3C3" departLane="best" departSpeed="max"/>
    <flow id="f4" type="cars" begin="13.7" end="3600" period="45.0" from="B3B4" to="D1D2" departLane="best" departSpeed="max"/>
    <flow id="f1" type="cars" begin="13.9" end="3600" period="45.0" from="B4B5" to="C5D5" departLane="best" departSpeed="max"/>
    <flow id="f25" type="cars" begin="14.1" end="3600" period="60.0" from="B4A1" to="C1B1" departLane="best" departSpeed="max"/>
    <flow id="f22" type="cars" begin="15.2" end="3600" period="45.0" from="C2C3" to="C2D2" departLane="best" departSpeed="max"/>
    <flow id="f23" type="cars" begin="15.5" end="3600" period="60.0" from="A1B5" to="A1B1" departLane="best" departSpeed="max"/>
    <flow id="f27" type="cars" begin="17.3" end="3600" period="60.0" from="B1A1" to="D2D3" departLane="best" departSpeed="max"/>
    <flow id="f20" type="cars" begin="17.4" end="3600" period="60.0" from="C4C5" to="B1A1" departLane="best" departSpeed="max"/>
    <flow id="f17" type="cars" begin="17.7" end="3600" period="45.0" from="C5D5" to="D4D5" departLane="best" departSpeed="max"/>
    <flow id="f29" type="cars" begin="17.9" end="3600" period="30.0" from="B4C4" to="C1B1" departLane="best" departSpeed="max"/>
    <flow id="f18" type="cars" begin="18.2" end="3600" period="30.0" from="C1B1" to="B3B2" departLane="best" departSpeed="max"/>
    <flow id="f15" type="cars" begin="19.9" end="3600" period="30.0" from="B2A1" to="C3B3" departLane="best" departSpeed="max"/>
    <flow id="f0" type="cars" begin="20.0" end="3600" period="60.0" from="C2C1" to="D3D4" departLane="best" departSpeed="max"/>
    <flow id="f6" type="cars" begin="20.6" end="3600" period="60.0" from="C5C4" to="D5D4" departLane="best" departSpeed="max"/>
    <flow id="f38" type="cars" begin="22.4" end="3600" period="45.0" from="C4C3" to="C1C2" departLane="best" departSpeed="max"/>
    <flow id="f28" type="cars" begin="22.9" end="3600" period="30.0" from="C1C2" to="C1C5" departLane="best" departSpeed="max"/>
    <flow id="f21" type="cars" begin="23.4" end="3600" period="30.0" from="B4C4" to="B1B2" departLane="best" departSpeed="max"/>
    <flow id="f34" type="cars" begin="25.5" end="3600" period="45.0" from="C1D1" to="C2C3" departLane="best" departSpeed="max"/>
    <flow id="f12" type="cars" begin="26.8" end="3600" period="45.0" from="C2C1" to="A1B1" departLane="best" departSpeed="max"/>
    <flow id="f37" type="cars" begin="26.9" end="3600" period="45.0" from="B4B5" to="D5C5" departLane="best" departSpeed="max"/>
    <flow id="f36" type="cars" begin="27.9" end="3600" period="60.0" from="C5C1" to="B4B5" departLane="best" departSpeed="max"/>
    <flow id="f33" type="cars" begin="28.2" end="3600" period="30.0" from="B4A1" to="B4B5" departLane="best" departSpeed="max"/>
    <flow id="f31" type="cars" begin="29.2" end="3600" period="45.0" from="A1B4" to="C1C5" departLane="best" departSpeed="max"/>
</routes>
