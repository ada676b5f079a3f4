<?xml version="1.0" encoding="UTF-8"?>
<!-- straight_parked: a straight 200 m road along +x. -->
<nodes>
    <node id="west" x="0.0" y="0.0"/>
    <node id="east" x="200.0" y="0.0"/>
</nodes>
