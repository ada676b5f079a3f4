<?xml version="1.0" encoding="UTF-8"?>
<!-- junction: an urban crossroads; the ego crosses west to east, SUMO traffic north-south. -->
<nodes>
    <node id="C" x="0.0" y="0.0" type="priority"/>
    <node id="W" x="-70.0" y="0.0"/>
    <node id="E" x="70.0" y="0.0"/>
    <node id="S" x="0.0" y="-70.0"/>
    <node id="N" x="0.0" y="70.0"/>
</nodes>
