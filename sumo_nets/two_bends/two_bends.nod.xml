<?xml version="1.0" encoding="UTF-8"?>
<!-- two_bends: the two ends of the road centreline (SPEC section 8). -->
<nodes>
    <node id="start" x="6.0900" y="21.5980"/>
    <node id="end" x="58.5608" y="-23.1549"/>
</nodes>
