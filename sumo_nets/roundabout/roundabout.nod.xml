<nodes>
    <node id="r0" x="16.00" y="0.00" type="priority" radius="14"/>
    <node id="a0" x="120.00" y="0.00" type="dead_end"/>
    <node id="r1" x="0.00" y="16.00" type="priority" radius="14"/>
    <node id="a1" x="0.00" y="120.00" type="dead_end"/>
    <node id="r2" x="-16.00" y="0.00" type="priority" radius="14"/>
    <node id="a2" x="-120.00" y="0.00" type="dead_end"/>
    <node id="r3" x="-0.00" y="-16.00" type="priority" radius="14"/>
    <node id="a3" x="-0.00" y="-120.00" type="dead_end"/>
</nodes>
