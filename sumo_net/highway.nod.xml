<nodes>
    <node id="start" x="0.00" y="0.00"/>
    <node id="end" x="5000.00" y="0.00"/>
</nodes>
