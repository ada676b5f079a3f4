<routes>
    <vType id="car_t" length="4.5" width="1.8" accel="2.6" decel="4.5" emergencyDecel="9" sigma="0.5"/>
    <route id="west_east" edges="in2 ring2 ring3 out0"/>
    <route id="north_east" edges="in1 ring1 ring2 ring3 out0"/>
    <flow id="we" type="car_t" route="west_east" begin="0" end="200" period="9" departSpeed="max"/>
    <flow id="ne" type="car_t" route="north_east" begin="3" end="200" period="13" departSpeed="max"/>
</routes>
