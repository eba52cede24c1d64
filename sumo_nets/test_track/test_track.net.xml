<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-18T15:12:34.083223+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="test_track.nod.xml"/>
        <edge-files value="test_track.edg.xml"/>
        <type-files value="test_track.typ.xml"/>
    </input>

    <output>
        <output-file value="test_track.net.xml"/>
    </output>

    <processing>
        <geometry.remove value="false"/>
        <lefthand value="true"/>
    </processing>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

    <report>
        <no-warnings value="false"/>
    </report>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" lefthand="true" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,-0.00,2610.00,-0.00" origBoundary="0.00,0.00,2610.00,0.00" projParameter="!"/>

    <type id="test_track" priority="10" numLanes="2" speed="27.78" spreadType="center" width="3.60"/>

    <edge id=":TT_test_end_0" function="internal">
        <lane id=":TT_test_end_0_0" index="0" speed="27.78" length="0.10" width="3.60" shape="2110.00,1.80 2110.00,1.80"/>
        <lane id=":TT_test_end_0_1" index="1" speed="27.78" length="0.10" width="3.60" shape="2110.00,-1.80 2110.00,-1.80"/>
    </edge>
    <edge id=":TT_test_start_0" function="internal">
        <lane id=":TT_test_start_0_0" index="0" speed="27.78" length="0.10" width="3.60" shape="2000.00,1.80 2000.00,1.80"/>
        <lane id=":TT_test_start_0_1" index="1" speed="27.78" length="0.10" width="3.60" shape="2000.00,-1.80 2000.00,-1.80"/>
    </edge>

    <edge id="TT_runin" from="TT_start" to="TT_test_start" priority="10" type="test_track" spreadType="center">
        <lane id="TT_runin_0" index="0" speed="27.78" length="2000.00" width="3.60" shape="0.00,1.80 2000.00,1.80"/>
        <lane id="TT_runin_1" index="1" speed="27.78" length="2000.00" width="3.60" shape="0.00,-1.80 2000.00,-1.80"/>
    </edge>
    <edge id="TT_runout" from="TT_test_end" to="TT_end" priority="10" type="test_track" spreadType="center">
        <lane id="TT_runout_0" index="0" speed="27.78" length="500.00" width="3.60" shape="2110.00,1.80 2610.00,1.80"/>
        <lane id="TT_runout_1" index="1" speed="27.78" length="500.00" width="3.60" shape="2110.00,-1.80 2610.00,-1.80"/>
    </edge>
    <edge id="TT_test_straight" from="TT_test_start" to="TT_test_end" priority="10" type="test_track" spreadType="center">
        <lane id="TT_test_straight_0" index="0" speed="27.78" length="110.00" width="3.60" shape="2000.00,1.80 2110.00,1.80"/>
        <lane id="TT_test_straight_1" index="1" speed="27.78" length="110.00" width="3.60" shape="2000.00,-1.80 2110.00,-1.80"/>
    </edge>

    <junction id="TT_end" type="dead_end" x="2610.00" y="-0.00" incLanes="TT_runout_0 TT_runout_1" intLanes="" shape="2610.00,3.60 2610.00,-3.60"/>
    <junction id="TT_start" type="dead_end" x="0.00" y="-0.00" incLanes="" intLanes="" shape="0.00,-3.60 0.00,3.60"/>
    <junction id="TT_test_end" type="priority" x="2110.00" y="-0.00" incLanes="TT_test_straight_0 TT_test_straight_1" intLanes=":TT_test_end_0_0 :TT_test_end_0_1" shape="2110.00,-3.60 2110.00,3.60 2110.00,-3.60">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="TT_test_start" type="priority" x="2000.00" y="-0.00" incLanes="TT_runin_0 TT_runin_1" intLanes=":TT_test_start_0_0 :TT_test_start_0_1" shape="2000.00,-3.60 2000.00,3.60 2000.00,-3.60">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>

    <connection from="TT_runin" to="TT_test_straight" fromLane="0" toLane="0" via=":TT_test_start_0_0" dir="s" state="M"/>
    <connection from="TT_runin" to="TT_test_straight" fromLane="1" toLane="1" via=":TT_test_start_0_1" dir="s" state="M"/>
    <connection from="TT_test_straight" to="TT_runout" fromLane="0" toLane="0" via=":TT_test_end_0_0" dir="s" state="M"/>
    <connection from="TT_test_straight" to="TT_runout" fromLane="1" toLane="1" via=":TT_test_end_0_1" dir="s" state="M"/>

    <connection from=":TT_test_end_0" to="TT_runout" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":TT_test_end_0" to="TT_runout" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":TT_test_start_0" to="TT_test_straight" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":TT_test_start_0" to="TT_test_straight" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
