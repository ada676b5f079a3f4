<?xml version="1.0" encoding="UTF-8"?>
<!-- curve_traffic: a 40 m straight then a 120 degree left curve of radius 60 m. -->
<nodes>
    <node id="a" x="-40.0000" y="0.0000"/>
    <node id="b" x="51.9615" y="90.0000"/>
</nodes>
