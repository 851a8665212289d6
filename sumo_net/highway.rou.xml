<routes>
    <vType id="traffic" carFollowModel="IDM" accel="6" decel="5" emergencyDecel="9" tau="1.5" minGap="5" delta="4" stepping="0.05" length="5" width="2" speedDev="0" collisionMinGapFactor="0" maxSpeed="50" color="0.2,0.7,0.3"/>
    <vType id="ego" carFollowModel="IDM" accel="6" decel="5" emergencyDecel="9" tau="1.5" minGap="5" delta="4" stepping="0.05" length="5" width="2" speedDev="0" collisionMinGapFactor="0" maxSpeed="40" color="1,0.5,0"/>
    <route id="highway_route" edges="highway"/>
</routes>
