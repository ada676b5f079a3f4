<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-24T05:45:59.438781+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="sumo_nets/roundabout/roundabout.nod.xml"/>
        <edge-files value="sumo_nets/roundabout/roundabout.edg.xml"/>
    </input>

    <output>
        <output-file value="sumo_nets/roundabout/roundabout.net.xml"/>
    </output>

    <processing>
        <geometry.remove value="false"/>
        <offset.disable-normalization value="true"/>
    </processing>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

    <report>
        <no-warnings value="true"/>
    </report>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="-120.00,-120.00,120.00,120.00" origBoundary="-120.00,-120.00,120.00,120.00" projParameter="!"/>

    <edge id=":r0_0" function="internal">
        <lane id=":r0_0_0" index="0" speed="11.11" length="24.50" width="5.00" shape="34.58,2.00 29.70,3.40 23.52,6.68 17.50,10.48 13.10,13.44"/>
    </edge>
    <edge id=":r0_1" function="internal">
        <lane id=":r0_1_0" index="0" speed="11.11" length="24.71" width="4.00" shape="13.55,-12.93 17.63,-8.15 22.49,-4.73 28.14,-2.68 34.58,-2.00"/>
    </edge>
    <edge id=":r0_2" function="internal">
        <lane id=":r0_2_0" index="0" speed="8.33" length="29.81" width="5.00" shape="13.55,-12.93 18.05,-4.55 19.48,2.64 17.83,8.64 13.10,13.44"/>
    </edge>
    <edge id=":r1_0" function="internal">
        <lane id=":r1_0_0" index="0" speed="11.11" length="24.50" width="5.00" shape="-2.00,34.58 -3.40,29.70 -6.68,23.52 -10.48,17.50 -13.44,13.10"/>
    </edge>
    <edge id=":r1_1" function="internal">
        <lane id=":r1_1_0" index="0" speed="11.11" length="24.71" width="4.00" shape="12.93,13.55 8.15,17.63 4.73,22.49 2.68,28.14 2.00,34.58"/>
    </edge>
    <edge id=":r1_2" function="internal">
        <lane id=":r1_2_0" index="0" speed="8.33" length="29.81" width="5.00" shape="12.93,13.55 4.55,18.05 -2.64,19.48 -8.64,17.83 -13.44,13.10"/>
    </edge>
    <edge id=":r2_0" function="internal">
        <lane id=":r2_0_0" index="0" speed="11.11" length="24.71" width="4.00" shape="-13.55,12.93 -17.63,8.15 -22.49,4.73 -28.14,2.68 -34.58,2.00"/>
    </edge>
    <edge id=":r2_1" function="internal">
        <lane id=":r2_1_0" index="0" speed="8.33" length="29.81" width="5.00" shape="-13.55,12.93 -18.05,4.55 -19.48,-2.64 -17.83,-8.64 -13.10,-13.44"/>
    </edge>
    <edge id=":r2_2" function="internal">
        <lane id=":r2_2_0" index="0" speed="11.11" length="24.50" width="5.00" shape="-34.58,-2.00 -29.70,-3.40 -23.52,-6.68 -17.50,-10.48 -13.10,-13.44"/>
    </edge>
    <edge id=":r3_0" function="internal">
        <lane id=":r3_0_0" index="0" speed="11.11" length="24.50" width="5.00" shape="2.00,-34.58 3.40,-29.70 6.68,-23.52 10.48,-17.50 13.44,-13.10"/>
    </edge>
    <edge id=":r3_1" function="internal">
        <lane id=":r3_1_0" index="0" speed="11.11" length="24.71" width="4.00" shape="-12.93,-13.55 -8.15,-17.63 -4.73,-22.49 -2.68,-28.14 -2.00,-34.58"/>
    </edge>
    <edge id=":r3_2" function="internal">
        <lane id=":r3_2_0" index="0" speed="8.33" length="29.81" width="5.00" shape="-12.93,-13.55 -4.55,-18.05 2.64,-19.48 8.64,-17.83 13.44,-13.10"/>
    </edge>

    <edge id="in0" from="a0" to="r0" priority="-1">
        <lane id="in0_0" index="0" speed="13.89" length="85.42" width="4.00" shape="120.00,2.00 34.58,2.00"/>
    </edge>
    <edge id="in1" from="a1" to="r1" priority="-1">
        <lane id="in1_0" index="0" speed="13.89" length="85.42" width="4.00" shape="-2.00,120.00 -2.00,34.58"/>
    </edge>
    <edge id="in2" from="a2" to="r2" priority="-1">
        <lane id="in2_0" index="0" speed="13.89" length="85.42" width="4.00" shape="-120.00,-2.00 -34.58,-2.00"/>
    </edge>
    <edge id="in3" from="a3" to="r3" priority="-1">
        <lane id="in3_0" index="0" speed="13.89" length="85.42" width="4.00" shape="2.00,-120.00 2.00,-34.58"/>
    </edge>
    <edge id="out0" from="r0" to="a0" priority="-1">
        <lane id="out0_0" index="0" speed="13.89" length="85.42" width="4.00" shape="34.58,-2.00 120.00,-2.00"/>
    </edge>
    <edge id="out1" from="r1" to="a1" priority="-1">
        <lane id="out1_0" index="0" speed="13.89" length="85.42" width="4.00" shape="2.00,34.58 2.00,120.00"/>
    </edge>
    <edge id="out2" from="r2" to="a2" priority="-1">
        <lane id="out2_0" index="0" speed="13.89" length="85.42" width="4.00" shape="-34.58,2.00 -120.00,2.00"/>
    </edge>
    <edge id="out3" from="r3" to="a3" priority="-1">
        <lane id="out3_0" index="0" speed="13.89" length="85.42" width="4.00" shape="-2.00,-34.58 -2.00,-120.00"/>
    </edge>
    <edge id="ring0" from="r0" to="r1" priority="-1" shape="16.00,0.00 15.86,2.09 15.45,4.14 14.78,6.12 13.86,8.00 12.69,9.74 11.31,11.31 9.74,12.69 8.00,13.86 6.12,14.78 4.14,15.45 2.09,15.86 0.00,16.00">
        <lane id="ring0_0" index="0" speed="8.33" length="0.20" width="5.00" shape="13.10,13.44 12.93,13.55"/>
    </edge>
    <edge id="ring1" from="r1" to="r2" priority="-1" shape="0.00,16.00 -2.09,15.86 -4.14,15.45 -6.12,14.78 -8.00,13.86 -9.74,12.69 -11.31,11.31 -12.69,9.74 -13.86,8.00 -14.78,6.12 -15.45,4.14 -15.86,2.09 -16.00,0.00">
        <lane id="ring1_0" index="0" speed="8.33" length="0.20" width="5.00" shape="-13.44,13.10 -13.55,12.93"/>
    </edge>
    <edge id="ring2" from="r2" to="r3" priority="-1" shape="-16.00,0.00 -15.86,-2.09 -15.45,-4.14 -14.78,-6.12 -13.86,-8.00 -12.69,-9.74 -11.31,-11.31 -9.74,-12.69 -8.00,-13.86 -6.12,-14.78 -4.14,-15.45 -2.09,-15.86 0.00,-16.00">
        <lane id="ring2_0" index="0" speed="8.33" length="0.20" width="5.00" shape="-13.10,-13.44 -12.93,-13.55"/>
    </edge>
    <edge id="ring3" from="r3" to="r0" priority="-1" shape="0.00,-16.00 2.09,-15.86 4.14,-15.45 6.12,-14.78 8.00,-13.86 9.74,-12.69 11.31,-11.31 12.69,-9.74 13.86,-8.00 14.78,-6.12 15.45,-4.14 15.86,-2.09 16.00,0.00">
        <lane id="ring3_0" index="0" speed="8.33" length="0.20" width="5.00" shape="13.44,-13.10 13.55,-12.93"/>
    </edge>

    <junction id="a0" type="dead_end" x="120.00" y="0.00" incLanes="out0_0" intLanes="" shape="120.00,0.00 120.00,-4.00 120.00,0.00"/>
    <junction id="a1" type="dead_end" x="0.00" y="120.00" incLanes="out1_0" intLanes="" shape="0.00,120.00 4.00,120.00 0.00,120.00"/>
    <junction id="a2" type="dead_end" x="-120.00" y="0.00" incLanes="out2_0" intLanes="" shape="-120.00,0.00 -120.00,4.00 -120.00,0.00"/>
    <junction id="a3" type="dead_end" x="0.00" y="-120.00" incLanes="out3_0" intLanes="" shape="0.00,-120.00 -4.00,-120.00 0.00,-120.00"/>
    <junction id="r0" type="priority" x="16.00" y="0.00" incLanes="in0_0 ring3_0" intLanes=":r0_0_0 :r0_1_0 :r0_2_0" shape="34.58,4.00 34.58,-4.00 29.49,-4.33 25.83,-5.32 23.01,-6.96 20.45,-9.27 17.54,-12.24 13.69,-15.87 7.14,-14.28 13.08,-10.23 16.64,-5.33 17.83,-0.00 16.64,5.33 13.08,10.23 7.14,14.28 13.69,15.87 17.54,12.24 20.45,9.27 23.01,6.96 25.83,5.32 29.49,4.33" radius="14.00">
        <request index="0" response="100" foes="100" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="001" cont="0"/>
    </junction>
    <junction id="r1" type="priority" x="0.00" y="16.00" incLanes="in1_0 ring0_0" intLanes=":r1_0_0 :r1_1_0 :r1_2_0" shape="-4.00,34.58 4.00,34.58 4.33,29.49 5.32,25.83 6.96,23.01 9.27,20.45 12.24,17.54 15.87,13.69 14.28,7.14 10.23,13.08 5.33,16.64 0.00,17.83 -5.33,16.64 -10.23,13.08 -14.28,7.14 -15.87,13.69 -12.24,17.54 -9.27,20.45 -6.96,23.01 -5.32,25.83 -4.33,29.49" radius="14.00">
        <request index="0" response="100" foes="100" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="001" cont="0"/>
    </junction>
    <junction id="r2" type="priority" x="-16.00" y="0.00" incLanes="ring1_0 in2_0" intLanes=":r2_0_0 :r2_1_0 :r2_2_0" shape="-13.69,15.87 -7.14,14.28 -13.08,10.23 -16.64,5.33 -17.83,0.00 -16.64,-5.33 -13.08,-10.23 -7.14,-14.28 -13.69,-15.87 -17.54,-12.24 -20.45,-9.27 -23.01,-6.96 -25.83,-5.32 -29.49,-4.33 -34.58,-4.00 -34.58,4.00 -29.49,4.33 -25.83,5.32 -23.01,6.96 -20.45,9.27 -17.54,12.24" radius="14.00">
        <request index="0" response="000" foes="000" cont="0"/>
        <request index="1" response="000" foes="100" cont="0"/>
        <request index="2" response="010" foes="010" cont="0"/>
    </junction>
    <junction id="r3" type="priority" x="0.00" y="-16.00" incLanes="in3_0 ring2_0" intLanes=":r3_0_0 :r3_1_0 :r3_2_0" shape="14.28,-7.14 15.87,-13.69 12.24,-17.54 9.27,-20.45 6.96,-23.01 5.32,-25.83 4.33,-29.49 4.00,-34.58 -4.00,-34.58 -4.33,-29.49 -5.32,-25.83 -6.96,-23.01 -9.27,-20.45 -12.24,-17.54 -15.87,-13.69 -14.28,-7.14 -10.23,-13.08 -5.33,-16.64 -0.00,-17.83 5.33,-16.64 10.23,-13.08" radius="14.00">
        <request index="0" response="100" foes="100" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="001" cont="0"/>
    </junction>

    <connection from="in0" to="ring0" fromLane="0" toLane="0" via=":r0_0_0" dir="r" state="m" visibility="9.00"/>
    <connection from="in1" to="ring1" fromLane="0" toLane="0" via=":r1_0_0" dir="r" state="m" visibility="9.00"/>
    <connection from="in2" to="ring2" fromLane="0" toLane="0" via=":r2_2_0" dir="r" state="m" visibility="9.00"/>
    <connection from="in3" to="ring3" fromLane="0" toLane="0" via=":r3_0_0" dir="r" state="m" visibility="9.00"/>
    <connection from="ring0" to="out1" fromLane="0" toLane="0" via=":r1_1_0" dir="r" state="M"/>
    <connection from="ring0" to="ring1" fromLane="0" toLane="0" via=":r1_2_0" dir="s" state="M"/>
    <connection from="ring1" to="out2" fromLane="0" toLane="0" via=":r2_0_0" dir="r" state="M"/>
    <connection from="ring1" to="ring2" fromLane="0" toLane="0" via=":r2_1_0" dir="s" state="M"/>
    <connection from="ring2" to="out3" fromLane="0" toLane="0" via=":r3_1_0" dir="r" state="M"/>
    <connection from="ring2" to="ring3" fromLane="0" toLane="0" via=":r3_2_0" dir="s" state="M"/>
    <connection from="ring3" to="out0" fromLane="0" toLane="0" via=":r0_1_0" dir="r" state="M"/>
    <connection from="ring3" to="ring0" fromLane="0" toLane="0" via=":r0_2_0" dir="s" state="M"/>

    <connection from=":r0_0" to="ring0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":r0_1" to="out0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":r0_2" to="ring0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":r1_0" to="ring1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":r1_1" to="out1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":r1_2" to="ring1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":r2_0" to="out2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":r2_1" to="ring2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":r2_2" to="ring2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":r3_0" to="ring3" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":r3_1" to="out3" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":r3_2" to="ring3" fromLane="0" toLane="0" dir="s" state="M"/>

    <roundabout nodes="r0 r1 r2 r3" edges="ring0 ring1 ring2 ring3"/>

</net>
