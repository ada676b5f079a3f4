<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-24T05:15:28.163444+00:00 by Eclipse SUMO netconvert 1.28.0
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
        <lane id=":r0_0_0" index="0" speed="11.11" length="23.49" shape="32.90,1.60 28.18,2.96 22.36,6.15 16.69,9.87 12.45,12.80"/>
    </edge>
    <edge id=":r0_1" function="internal">
        <lane id=":r0_1_0" index="0" speed="11.11" length="23.64" shape="12.91,-12.28 16.85,-7.61 21.50,-4.27 26.85,-2.27 32.90,-1.60"/>
    </edge>
    <edge id=":r0_2" function="internal">
        <lane id=":r0_2_0" index="0" speed="8.33" length="28.34" shape="12.91,-12.28 17.18,-4.32 18.53,2.52 16.95,8.22 12.45,12.80"/>
    </edge>
    <edge id=":r1_0" function="internal">
        <lane id=":r1_0_0" index="0" speed="11.11" length="23.49" shape="-1.60,32.90 -2.96,28.18 -6.15,22.36 -9.87,16.69 -12.80,12.45"/>
    </edge>
    <edge id=":r1_1" function="internal">
        <lane id=":r1_1_0" index="0" speed="11.11" length="23.64" shape="12.28,12.91 7.61,16.85 4.27,21.50 2.27,26.85 1.60,32.90"/>
    </edge>
    <edge id=":r1_2" function="internal">
        <lane id=":r1_2_0" index="0" speed="8.33" length="28.34" shape="12.28,12.91 4.32,17.18 -2.52,18.53 -8.22,16.95 -12.80,12.45"/>
    </edge>
    <edge id=":r2_0" function="internal">
        <lane id=":r2_0_0" index="0" speed="11.11" length="23.64" shape="-12.91,12.28 -16.85,7.61 -21.50,4.27 -26.85,2.27 -32.90,1.60"/>
    </edge>
    <edge id=":r2_1" function="internal">
        <lane id=":r2_1_0" index="0" speed="8.33" length="28.34" shape="-12.91,12.28 -17.18,4.32 -18.53,-2.52 -16.95,-8.22 -12.45,-12.80"/>
    </edge>
    <edge id=":r2_2" function="internal">
        <lane id=":r2_2_0" index="0" speed="11.11" length="23.49" shape="-32.90,-1.60 -28.18,-2.96 -22.36,-6.15 -16.69,-9.87 -12.45,-12.80"/>
    </edge>
    <edge id=":r3_0" function="internal">
        <lane id=":r3_0_0" index="0" speed="11.11" length="23.49" shape="1.60,-32.90 2.96,-28.18 6.15,-22.36 9.87,-16.69 12.80,-12.45"/>
    </edge>
    <edge id=":r3_1" function="internal">
        <lane id=":r3_1_0" index="0" speed="11.11" length="23.64" shape="-12.28,-12.91 -7.61,-16.85 -4.27,-21.50 -2.27,-26.85 -1.60,-32.90"/>
    </edge>
    <edge id=":r3_2" function="internal">
        <lane id=":r3_2_0" index="0" speed="8.33" length="28.34" shape="-12.28,-12.91 -4.32,-17.18 2.52,-18.53 8.22,-16.95 12.80,-12.45"/>
    </edge>

    <edge id="in0" from="a0" to="r0" priority="-1">
        <lane id="in0_0" index="0" speed="13.89" length="87.10" shape="120.00,1.60 32.90,1.60"/>
    </edge>
    <edge id="in1" from="a1" to="r1" priority="-1">
        <lane id="in1_0" index="0" speed="13.89" length="87.10" shape="-1.60,120.00 -1.60,32.90"/>
    </edge>
    <edge id="in2" from="a2" to="r2" priority="-1">
        <lane id="in2_0" index="0" speed="13.89" length="87.10" shape="-120.00,-1.60 -32.90,-1.60"/>
    </edge>
    <edge id="in3" from="a3" to="r3" priority="-1">
        <lane id="in3_0" index="0" speed="13.89" length="87.10" shape="1.60,-120.00 1.60,-32.90"/>
    </edge>
    <edge id="out0" from="r0" to="a0" priority="-1">
        <lane id="out0_0" index="0" speed="13.89" length="87.10" shape="32.90,-1.60 120.00,-1.60"/>
    </edge>
    <edge id="out1" from="r1" to="a1" priority="-1">
        <lane id="out1_0" index="0" speed="13.89" length="87.10" shape="1.60,32.90 1.60,120.00"/>
    </edge>
    <edge id="out2" from="r2" to="a2" priority="-1">
        <lane id="out2_0" index="0" speed="13.89" length="87.10" shape="-32.90,1.60 -120.00,1.60"/>
    </edge>
    <edge id="out3" from="r3" to="a3" priority="-1">
        <lane id="out3_0" index="0" speed="13.89" length="87.10" shape="-1.60,-32.90 -1.60,-120.00"/>
    </edge>
    <edge id="ring0" from="r0" to="r1" priority="-1" shape="16.00,0.00 15.86,2.09 15.45,4.14 14.78,6.12 13.86,8.00 12.69,9.74 11.31,11.31 9.74,12.69 8.00,13.86 6.12,14.78 4.14,15.45 2.09,15.86 0.00,16.00">
        <lane id="ring0_0" index="0" speed="8.33" length="0.20" shape="12.45,12.80 12.28,12.91"/>
    </edge>
    <edge id="ring1" from="r1" to="r2" priority="-1" shape="0.00,16.00 -2.09,15.86 -4.14,15.45 -6.12,14.78 -8.00,13.86 -9.74,12.69 -11.31,11.31 -12.69,9.74 -13.86,8.00 -14.78,6.12 -15.45,4.14 -15.86,2.09 -16.00,0.00">
        <lane id="ring1_0" index="0" speed="8.33" length="0.20" shape="-12.80,12.45 -12.91,12.28"/>
    </edge>
    <edge id="ring2" from="r2" to="r3" priority="-1" shape="-16.00,0.00 -15.86,-2.09 -15.45,-4.14 -14.78,-6.12 -13.86,-8.00 -12.69,-9.74 -11.31,-11.31 -9.74,-12.69 -8.00,-13.86 -6.12,-14.78 -4.14,-15.45 -2.09,-15.86 0.00,-16.00">
        <lane id="ring2_0" index="0" speed="8.33" length="0.20" shape="-12.45,-12.80 -12.28,-12.91"/>
    </edge>
    <edge id="ring3" from="r3" to="r0" priority="-1" shape="0.00,-16.00 2.09,-15.86 4.14,-15.45 6.12,-14.78 8.00,-13.86 9.74,-12.69 11.31,-11.31 12.69,-9.74 13.86,-8.00 14.78,-6.12 15.45,-4.14 15.86,-2.09 16.00,0.00">
        <lane id="ring3_0" index="0" speed="8.33" length="0.20" shape="12.80,-12.45 12.91,-12.28"/>
    </edge>

    <junction id="a0" type="dead_end" x="120.00" y="0.00" incLanes="out0_0" intLanes="" shape="120.00,0.00 120.00,-3.20 120.00,0.00"/>
    <junction id="a1" type="dead_end" x="0.00" y="120.00" incLanes="out1_0" intLanes="" shape="0.00,120.00 3.20,120.00 0.00,120.00"/>
    <junction id="a2" type="dead_end" x="-120.00" y="0.00" incLanes="out2_0" intLanes="" shape="-120.00,0.00 -120.00,3.20 -120.00,0.00"/>
    <junction id="a3" type="dead_end" x="0.00" y="-120.00" incLanes="out3_0" intLanes="" shape="0.00,-120.00 -3.20,-120.00 0.00,-120.00"/>
    <junction id="r0" type="priority" x="16.00" y="0.00" incLanes="in0_0 ring3_0" intLanes=":r0_0_0 :r0_1_0 :r0_2_0" shape="32.90,3.20 32.90,-3.20 27.81,-3.52 24.14,-4.50 21.31,-6.12 18.73,-8.41 15.81,-11.37 11.97,-14.99 7.76,-13.98 13.58,-10.01 17.06,-5.21 18.23,0.00 17.06,5.21 13.58,10.01 7.76,13.98 11.97,14.99 15.81,11.37 18.73,8.41 21.31,6.12 24.14,4.50 27.81,3.52" radius="14.00">
        <request index="0" response="100" foes="100" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="001" cont="0"/>
    </junction>
    <junction id="r1" type="priority" x="0.00" y="16.00" incLanes="in1_0 ring0_0" intLanes=":r1_0_0 :r1_1_0 :r1_2_0" shape="-3.20,32.90 3.20,32.90 3.52,27.81 4.50,24.14 6.12,21.31 8.41,18.73 11.37,15.81 14.99,11.97 13.98,7.76 10.01,13.58 5.21,17.06 -0.00,18.23 -5.21,17.06 -10.01,13.58 -13.98,7.76 -14.99,11.97 -11.37,15.81 -8.41,18.73 -6.12,21.31 -4.50,24.14 -3.52,27.81" radius="14.00">
        <request index="0" response="100" foes="100" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="001" cont="0"/>
    </junction>
    <junction id="r2" type="priority" x="-16.00" y="0.00" incLanes="ring1_0 in2_0" intLanes=":r2_0_0 :r2_1_0 :r2_2_0" shape="-11.97,14.99 -7.76,13.98 -13.58,10.01 -17.06,5.21 -18.23,-0.00 -17.06,-5.21 -13.58,-10.01 -7.76,-13.98 -11.97,-14.99 -15.81,-11.37 -18.73,-8.41 -21.31,-6.12 -24.14,-4.50 -27.81,-3.52 -32.90,-3.20 -32.90,3.20 -27.81,3.52 -24.14,4.50 -21.31,6.12 -18.73,8.41 -15.81,11.37" radius="14.00">
        <request index="0" response="000" foes="000" cont="0"/>
        <request index="1" response="000" foes="100" cont="0"/>
        <request index="2" response="010" foes="010" cont="0"/>
    </junction>
    <junction id="r3" type="priority" x="0.00" y="-16.00" incLanes="in3_0 ring2_0" intLanes=":r3_0_0 :r3_1_0 :r3_2_0" shape="13.98,-7.76 14.99,-11.97 11.37,-15.81 8.41,-18.73 6.12,-21.31 4.50,-24.14 3.52,-27.81 3.20,-32.90 -3.20,-32.90 -3.52,-27.81 -4.50,-24.14 -6.12,-21.31 -8.41,-18.73 -11.37,-15.81 -14.99,-11.97 -13.98,-7.76 -10.01,-13.58 -5.21,-17.06 0.00,-18.23 5.21,-17.06 10.01,-13.58" radius="14.00">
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
