<?xml version="1.0" encoding="UTF-8"?>
<!-- lane_change: a straight 260 m road along +x. -->
<nodes>
    <node id="west" x="0.0" y="0.0"/>
    <node id="east" x="260.0" y="0.0"/>
</nodes>
