<?xml version="1.0" encoding="UTF-8"?>
<!-- junction traffic: vehicles crossing north-south through the junction before and after
     the ego crosses it west to east. -->
<routes>
    <vType id="ego_t" length="4.0" width="1.8" minGap="0.5" vClass="passenger" color="0,0.4,1"/>
    <vType id="car_t" length="4.5" width="1.8" vClass="passenger" color="1,0.6,0" sigma="0"/>
    <route id="ego_r" edges="W2C C2E"/>
    <route id="sn" edges="S2C C2N"/>
    <route id="ns" edges="N2C C2S"/>
    <vehicle id="ego" type="ego_t" route="ego_r" depart="0" departPos="18.3"/>
    <vehicle id="north0" type="car_t" route="sn" depart="0" departPos="20" departSpeed="10"/>
    <vehicle id="south0" type="car_t" route="ns" depart="0" departPos="10" departSpeed="10"/>
    <vehicle id="north1" type="car_t" route="sn" depart="2" departSpeed="10"/>
    <vehicle id="south1" type="car_t" route="ns" depart="28" departSpeed="10"/>
</routes>
