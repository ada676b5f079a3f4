<?xml version="1.0" encoding="UTF-8"?>
<!-- lane_change: three 3.2 m lanes centred on y = 0 (lane 0 right, y < 0), 50 km/h.
     Regenerate the net with: nsbswr-cosim build-net lane_change -->
<edges>
    <edge id="road" from="west" to="east" numLanes="3" width="3.2" spreadType="center"
          speed="13.89"/>
</edges>
