<edges>
    <edge id="highway" from="start" to="end" numLanes="3" speed="50.00" width="4.00"/>
</edges>
