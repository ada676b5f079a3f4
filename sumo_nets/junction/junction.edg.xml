<?xml version="1.0" encoding="UTF-8"?>
<!-- junction: one 3.5 m lane per direction (lanes to the right of the node line); the
     east-west road has priority. Regenerate the net with: nsbswr-cosim build-net junction -->
<edges>
    <edge id="W2C" from="W" to="C" numLanes="1" width="3.5" priority="2" speed="13.89"/>
    <edge id="C2E" from="C" to="E" numLanes="1" width="3.5" priority="2" speed="13.89"/>
    <edge id="E2C" from="E" to="C" numLanes="1" width="3.5" priority="2" speed="13.89"/>
    <edge id="C2W" from="C" to="W" numLanes="1" width="3.5" priority="2" speed="13.89"/>
    <edge id="S2C" from="S" to="C" numLanes="1" width="3.5" priority="1" speed="13.89"/>
    <edge id="C2N" from="C" to="N" numLanes="1" width="3.5" priority="1" speed="13.89"/>
    <edge id="N2C" from="N" to="C" numLanes="1" width="3.5" priority="1" speed="13.89"/>
    <edge id="C2S" from="C" to="S" numLanes="1" width="3.5" priority="1" speed="13.89"/>
</edges>
