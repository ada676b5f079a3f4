<edges>
    <edge id="in0" from="a0" to="r0" numLanes="1" speed="13.89" width="4.0"/>
    <edge id="out0" from="r0" to="a0" numLanes="1" speed="13.89" width="4.0"/>
    <edge id="ring0" from="r0" to="r1" numLanes="1" speed="8.33" width="5.0" shape="16.00,0.00 15.86,2.09 15.45,4.14 14.78,6.12 13.86,8.00 12.69,9.74 11.31,11.31 9.74,12.69 8.00,13.86 6.12,14.78 4.14,15.45 2.09,15.86 0.00,16.00"/>
    <edge id="in1" from="a1" to="r1" numLanes="1" speed="13.89" width="4.0"/>
    <edge id="out1" from="r1" to="a1" numLanes="1" speed="13.89" width="4.0"/>
    <edge id="ring1" from="r1" to="r2" numLanes="1" speed="8.33" width="5.0" shape="0.00,16.00 -2.09,15.86 -4.14,15.45 -6.12,14.78 -8.00,13.86 -9.74,12.69 -11.31,11.31 -12.69,9.74 -13.86,8.00 -14.78,6.12 -15.45,4.14 -15.86,2.09 -16.00,0.00"/>
    <edge id="in2" from="a2" to="r2" numLanes="1" speed="13.89" width="4.0"/>
    <edge id="out2" from="r2" to="a2" numLanes="1" speed="13.89" width="4.0"/>
    <edge id="ring2" from="r2" to="r3" numLanes="1" speed="8.33" width="5.0" shape="-16.00,0.00 -15.86,-2.09 -15.45,-4.14 -14.78,-6.12 -13.86,-8.00 -12.69,-9.74 -11.31,-11.31 -9.74,-12.69 -8.00,-13.86 -6.12,-14.78 -4.14,-15.45 -2.09,-15.86 -0.00,-16.00"/>
    <edge id="in3" from="a3" to="r3" numLanes="1" speed="13.89" width="4.0"/>
    <edge id="out3" from="r3" to="a3" numLanes="1" speed="13.89" width="4.0"/>
    <edge id="ring3" from="r3" to="r0" numLanes="1" speed="8.33" width="5.0" shape="-0.00,-16.00 2.09,-15.86 4.14,-15.45 6.12,-14.78 8.00,-13.86 9.74,-12.69 11.31,-11.31 12.69,-9.74 13.86,-8.00 14.78,-6.12 15.45,-4.14 15.86,-2.09 16.00,-0.00"/>
    <roundabout nodes="r0 r1 r2 r3" edges="ring0 ring1 ring2 ring3"/>
</edges>
