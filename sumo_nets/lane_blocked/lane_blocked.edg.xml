<?xml version="1.0" encoding="UTF-8"?>
<!-- lane_blocked: two 3.5 m lanes centred on y = 0 (lane 0 right, y < 0).
     Regenerate the net with: nsbswr-cosim build-net lane_blocked -->
<edges>
    <edge id="road" from="west" to="east" numLanes="2" width="3.5" spreadType="center"
          speed="13.89"/>
</edges>
