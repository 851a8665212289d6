<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13T08:37:50.451164+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="highway.nod.xml"/>
        <edge-files value="highway.edg.xml"/>
    </input>

    <output>
        <output-file value="highway.net.xml"/>
    </output>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

    <report>
        <no-warnings value="true"/>
    </report>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,5000.00,0.00" origBoundary="0.00,0.00,5000.00,0.00" projParameter="!"/>

    <edge id="highway" from="start" to="end" priority="-1">
        <lane id="highway_0" index="0" speed="50.00" length="5000.00" width="4.00" shape="0.00,-10.00 5000.00,-10.00"/>
        <lane id="highway_1" index="1" speed="50.00" length="5000.00" width="4.00" shape="0.00,-6.00 5000.00,-6.00"/>
        <lane id="highway_2" index="2" speed="50.00" length="5000.00" width="4.00" shape="0.00,-2.00 5000.00,-2.00"/>
    </edge>

    <junction id="end" type="dead_end" x="5000.00" y="0.00" incLanes="highway_0 highway_1 highway_2" intLanes="" shape="5000.00,-12.00 5000.00,0.00"/>
    <junction id="start" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-12.00"/>

</net>
