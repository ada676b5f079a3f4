<?xml version="1.0" encoding="UTF-8"?>
<!-- lane_change traffic: two cars parked in the ego's (right) lane, a flow in the middle
     lane that the ego must find a gap in, faster cars in the left lane, and the ego. -->
<routes>
    <vType id="ego_t" length="4.0" width="1.8" minGap="0.5" vClass="passenger" color="0,0.4,1"/>
    <vType id="car_t" length="4.5" width="1.8" vClass="passenger" color="1,0.6,0" sigma="0"/>
    <vType id="parked_t" length="4.5" width="1.8" vClass="passenger" color="1,0.2,0.2"/>
    <route id="road_r" edges="road"/>
    <vehicle id="parked0" type="parked_t" route="road_r" depart="0" departLane="0"
             departPos="62.0" departSpeed="0">
        <stop lane="road_0" endPos="62.0" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="parked1" type="parked_t" route="road_r" depart="0" departLane="0"
             departPos="160.0" departSpeed="0">
        <stop lane="road_0" endPos="160.0" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="ego" type="ego_t" route="road_r" depart="0" departLane="0" departPos="8.3"/>
    <flow id="middle" type="car_t" route="road_r" begin="0" end="40" period="4.5"
          departLane="1" departSpeed="9.0"/>
    <flow id="left" type="car_t" route="road_r" begin="2" end="40" period="6"
          departLane="2" departSpeed="max"/>
</routes>
