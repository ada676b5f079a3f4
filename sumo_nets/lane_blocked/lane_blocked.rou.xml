<?xml version="1.0" encoding="UTF-8"?>
<!-- lane_blocked traffic: one car stopped in the middle of the right lane, on the line of
     the ego's waypoints, and the ego. -->
<routes>
    <vType id="ego_t" length="4.0" width="1.8" minGap="0.5" vClass="passenger" color="0,0.4,1"/>
    <vType id="car_t" length="4.5" width="1.8" vClass="passenger" color="1,0.2,0.2"/>
    <route id="road_r" edges="road"/>
    <vehicle id="blocker" type="car_t" route="road_r" depart="0" departLane="0"
             departPos="62.250" departSpeed="0">
        <stop lane="road_0" endPos="62.250" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="ego" type="ego_t" route="road_r" depart="0" departLane="0" departPos="8.3"/>
</routes>
