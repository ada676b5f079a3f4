<?xml version="1.0" encoding="UTF-8"?>
<!-- two_bends traffic: the ego (placed every step by the co-simulation master) and the
     parked car of SPEC section 8, stopped on the left lane at its lateral offset. -->
<routes>
    <vType id="ego_t" length="4.0" width="1.8" minGap="0.5" vClass="passenger" color="0,0.4,1"/>
    <vType id="car_t" length="4.5" width="1.8" vClass="passenger" color="1,0.2,0.2"/>
    <route id="road_r" edges="road"/>
    <vehicle id="parked0" type="car_t" route="road_r" depart="0" departLane="1"
             departPos="20.955" departPosLat="0.414" departSpeed="0">
        <stop lane="road_1" endPos="20.955" posLat="0.414" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="ego" type="ego_t" route="road_r" depart="0" departLane="0" departPos="8.30"/>
</routes>
