<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-24T02:42:56.503070+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="sumo_nets/lane_change/lane_change.nod.xml"/>
        <edge-files value="sumo_nets/lane_change/lane_change.edg.xml"/>
    </input>

    <output>
        <output-file value="sumo_nets/lane_change/lane_change.net.xml"/>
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

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,260.00,0.00" origBoundary="0.00,0.00,260.00,0.00" projParameter="!"/>

    <edge id="road" from="west" to="east" priority="-1" spreadType="center">
        <lane id="road_0" index="0" speed="13.89" length="260.00" width="3.20" shape="0.00,-3.20 260.00,-3.20"/>
        <lane id="road_1" index="1" speed="13.89" length="260.00" width="3.20" shape="0.00,0.00 260.00,0.00"/>
        <lane id="road_2" index="2" speed="13.89" length="260.00" width="3.20" shape="0.00,3.20 260.00,3.20"/>
    </edge>

    <junction id="east" type="dead_end" x="260.00" y="0.00" incLanes="road_0 road_1 road_2" intLanes="" shape="260.00,-4.80 260.00,4.80"/>
    <junction id="west" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,4.80 0.00,-4.80"/>

</net>
