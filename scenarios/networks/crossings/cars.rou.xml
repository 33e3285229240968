<?xml version="1.0" encoding="UTF-8"?>
<!-- crossings: cars from every fringe road. Written by make_demand.py; do not edit. -->
<routes>
    <flow id="f_left0A0_s" type="cars" begin="0.0" end="3600" period="25.0" from="left0A0" to="C0right0" departLane="best" departSpeed="max"/>
    <flow id="f_left0A0_S" type="cars" begin="0.0" end="3600" period="60.0" from="left0A0" to="A0bottom0" departLane="best" departSpeed="max"/>
    <flow id="f_left1A1_s" type="cars" begin="1.7" end="3600" period="25.0" from="left1A1" to="C1right1" departLane="best" departSpeed="max"/>
    <flow id="f_left1A1_S" type="cars" begin="2.3" end="3600" period="60.0" from="left1A1" to="B0bottom1" departLane="best" departSpeed="max"/>
    <flow id="f_right0C0_s" type="cars" begin="3.4" end="3600" period="25.0" from="right0C0" to="A0left0" departLane="best" departSpeed="max"/>
    <flow id="f_right0C0_N" type="cars" begin="4.6" end="3600" period="60.0" from="right0C0" to="A1top0" departLane="best" departSpeed="max"/>
    <flow id="f_left0A0_N" type="cars" begin="5.0" end="3600" period="60.0" from="left0A0" to="B1top1" departLane="best" departSpeed="max"/>
    <flow id="f_right1C1_s" type="cars" begin="5.1" end="3600" period="25.0" from="right1C1" to="A1left1" departLane="best" departSpeed="max"/>
    <flow id="f_bottom0A0_s" type="cars" begin="6.8" end="3600" period="25.0" from="bottom0A0" to="A1top0" departLane="best" departSpeed="max"/>
    <flow id="f_right1C1_N" type="cars" begin="6.9" end="3600" period="60.0" from="right1C1" to="B1top1" departLane="best" departSpeed="max"/>
    <flow id="f_left1A1_N" type="cars" begin="7.3" end="3600" period="60.0" from="left1A1" to="C1top2" departLane="best" departSpeed="max"/>
    <flow id="f_bottom1B0_s" type="cars" begin="8.5" end="3600" period="25.0" from="bottom1B0" to="B1top1" departLane="best" departSpeed="max"/>
    <flow id="f_bottom0A0_E" type="cars" begin="9.2" end="3600" period="60.0" from="bottom0A0" to="C0right0" departLane="best" departSpeed="max"/>
    <flow id="f_right0C0_S" type="cars" begin="9.6" end="3600" period="60.0" from="right0C0" to="B0bottom1" departLane="best" departSpeed="max"/>
    <flow id="f_bottom2C0_s" type="cars" begin="10.2" end="3600" period="25.0" from="bottom2C0" to="C1top2" departLane="best" departSpeed="max"/>
    <flow id="f_bottom1B0_E" type="cars" begin="11.5" end="3600" period="60.0" from="bottom1B0" to="C1right1" departLane="best" departSpeed="max"/>
    <flow id="f_right1C1_S" type="cars" begin="11.9" end="3600" period="60.0" from="right1C1" to="C0bottom2" departLane="best" departSpeed="max"/>
    <flow id="f_top0A1_s" type="cars" begin="11.9" end="3600" period="25.0" from="top0A1" to="A0bottom0" departLane="best" departSpeed="max"/>
    <flow id="f_top1B1_s" type="cars" begin="13.6" end="3600" period="25.0" from="top1B1" to="B0bottom1" departLane="best" departSpeed="max"/>
    <flow id="f_bottom2C0_E" type="cars" begin="13.8" end="3600" period="60.0" from="bottom2C0" to="C0right0" departLane="best" departSpeed="max"/>
    <flow id="f_bottom0A0_W" type="cars" begin="14.2" end="3600" period="60.0" from="bottom0A0" to="A1left1" departLane="best" departSpeed="max"/>
    <flow id="f_top2C1_s" type="cars" begin="15.3" end="3600" period="25.0" from="top2C1" to="C0bottom2" departLane="best" departSpeed="max"/>
    <flow id="f_top0A1_W" type="cars" begin="16.1" end="3600" period="60.0" from="top0A1" to="A0left0" departLane="best" departSpeed="max"/>
    <flow id="f_bottom1B0_W" type="cars" begin="16.5" end="3600" period="60.0" from="bottom1B0" to="A0left0" departLane="best" departSpeed="max"/>
    <flow id="f_top1B1_W" type="cars" begin="18.4" end="3600" period="60.0" from="top1B1" to="A1left1" departLane="best" departSpeed="max"/>
    <flow id="f_bottom2C0_W" type="cars" begin="18.8" end="3600" period="60.0" from="bottom2C0" to="A1left1" departLane="best" departSpeed="max"/>
    <flow id="f_top2C1_W" type="cars" begin="20.7" end="3600" period="60.0" from="top2C1" to="A0left0" departLane="best" departSpeed="max"/>
    <flow id="f_top0A1_E" type="cars" begin="21.1" end="3600" period="60.0" from="top0A1" to="C1right1" departLane="best" departSpeed="max"/>
    <flow id="f_top1B1_E" type="cars" begin="23.4" end="3600" period="60.0" from="top1B1" to="C0right0" departLane="best" departSpeed="max"/>
    <flow id="f_top2C1_E" type="cars" begin="25.7" end="3600" period="60.0" from="top2C1" to="C1right1" departLane="best" departSpeed="max"/>
</routes>
