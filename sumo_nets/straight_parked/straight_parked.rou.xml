<?xml version="1.0" encoding="UTF-8"?>
<!-- straight_parked traffic: cars parked at both kerbs (stopped on their lane, at a lateral
     offset, so they block it), and the ego. -->
<routes>
    <vType id="ego_t" length="4.0" width="1.8" minGap="0.5" vClass="passenger" color="0,0.4,1"/>
    <vType id="car_t" length="4.5" width="1.8" vClass="passenger" color="1,0.2,0.2"/>
    <route id="road_r" edges="road"/>
    <vehicle id="parked0" type="car_t" route="road_r" depart="0" departLane="0"
             departPos="42.250" departPosLat="-0.65" departSpeed="0">
        <stop lane="road_0" endPos="42.250" posLat="-0.65" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="parked1" type="car_t" route="road_r" depart="0" departLane="1"
             departPos="64.250" departPosLat="0.65" departSpeed="0">
        <stop lane="road_1" endPos="64.250" posLat="0.65" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="parked2" type="car_t" route="road_r" depart="0" departLane="0"
             departPos="87.250" departPosLat="-0.65" departSpeed="0">
        <stop lane="road_0" endPos="87.250" posLat="-0.65" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="parked3" type="car_t" route="road_r" depart="0" departLane="0"
             departPos="94.250" departPosLat="-0.65" departSpeed="0">
        <stop lane="road_0" endPos="94.250" posLat="-0.65" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="parked4" type="car_t" route="road_r" depart="0" departLane="1"
             departPos="120.250" departPosLat="0.65" departSpeed="0">
        <stop lane="road_1" endPos="120.250" posLat="0.65" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="parked5" type="car_t" route="road_r" depart="0" departLane="0"
             departPos="142.250" departPosLat="-0.65" departSpeed="0">
        <stop lane="road_0" endPos="142.250" posLat="-0.65" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="parked6" type="car_t" route="road_r" depart="0" departLane="1"
             departPos="162.250" departPosLat="0.65" departSpeed="0">
        <stop lane="road_1" endPos="162.250" posLat="0.65" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="ego" type="ego_t" route="road_r" depart="0" departLane="0" departPos="8.3"/>
</routes>
