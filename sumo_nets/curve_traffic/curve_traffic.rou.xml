<?xml version="1.0" encoding="UTF-8"?>
<!-- curve_traffic: moving traffic on the two left lanes, and a slower car ahead of the ego
     in the ego's (right) lane that the ego does not reach within the run. -->
<routes>
    <vType id="ego_t" length="4.0" width="1.8" minGap="0.5" vClass="passenger" color="0,0.4,1"/>
    <vType id="car_t" length="4.5" width="1.8" vClass="passenger" color="1,0.6,0" sigma="0"/>
    <vType id="slow_t" length="4.5" width="1.8" vClass="passenger" color="1,0.2,0.2" sigma="0"
           maxSpeed="3.0"/>
    <route id="road_r" edges="road"/>
    <vehicle id="slow0" type="slow_t" route="road_r" depart="0" departLane="0" departPos="75"
             departSpeed="3.0"/>
    <vehicle id="car0" type="car_t" route="road_r" depart="0" departLane="1" departPos="30"
             departSpeed="9.0"/>
    <vehicle id="car1" type="car_t" route="road_r" depart="0" departLane="2" departPos="10"
             departSpeed="11.0"/>
    <vehicle id="car2" type="car_t" route="road_r" depart="0" departLane="1" departPos="2"
             departSpeed="10.0"/>
    <vehicle id="ego" type="ego_t" route="road_r" depart="0" departLane="0" departPos="8.3"/>
    <flow id="left" type="car_t" route="road_r" begin="1" end="20" period="4" departLane="2"
          departSpeed="max"/>
</routes>
