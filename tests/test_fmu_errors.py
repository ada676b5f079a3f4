"""Bad input never crashes the importer: every case returns fmi2Error with a logger
message that says what was expected, changes nothing, and leaves other instances alone."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from nsbswr_cosim import cosim
from nsbswr_cosim.fmu import FMU, FMUError, UnknownVariableError


@pytest.fixture()
def ctrl(nsbswr_fmu: Path):
    with FMU(nsbswr_fmu, "ctrl") as f:
        yield f


def started(f: FMU, scn) -> FMU:
    f.initialize(0.0, cosim.nsbswr_parameters(scn),
                 {"pose.x": scn.start.x, "pose.y": scn.start.y, "pose.theta": scn.start.theta})
    return f


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_pose_is_refused(ctrl: FMU, two_bends, value: float) -> None:
    started(ctrl, two_bends)
    before = ctrl.get(["pose.x"])
    with pytest.raises(FMUError) as e:
        ctrl.set({"pose.x": value})
    assert e.value.function == "fmi2SetReal" and e.value.status == 3
    assert "expected a finite value for 'pose.x'" in str(e.value)
    assert ctrl.get(["pose.x"]) == before  # nothing changed
    ctrl.do_step(0.0, two_bends.dt)  # and the instance still works


@pytest.mark.parametrize("name", ["K_d", "K_theta", "K_o", "V_max", "l_b"])
def test_negative_or_zero_gain_is_refused(ctrl: FMU, name: str) -> None:
    for bad in (-0.1, 0.0):
        with pytest.raises(FMUError, match=rf"expected '{name}' in \(0"):
            ctrl.set({name: bad})


def test_zero_waypoints_is_refused(ctrl: FMU) -> None:
    with pytest.raises(FMUError, match=r"expected 'wp.count' in \[1, 64\] but was 0"):
        ctrl.set({"wp.count": 0})
    with pytest.raises(FMUError, match=r"but was 65"):
        ctrl.set({"wp.count": 65})


def test_coincident_waypoints_are_refused_at_initialization(ctrl: FMU, two_bends) -> None:
    p = cosim.nsbswr_parameters(two_bends)
    p["wp[3].x"], p["wp[3].y"] = p["wp[2].x"], p["wp[2].y"]
    with pytest.raises(FMUError, match=r"wp\[2\] and wp\[3\] coincide"):
        ctrl.initialize(0.0, p)
    # the instance stays in initialization mode, where the parameter can be corrected
    ctrl.set({"wp[3].x": p["wp[3].x"] + 1.0})
    ctrl.exit_initialization()
    ctrl.do_step(0.0, two_bends.dt)


def test_do_step_before_initialization(ctrl: FMU) -> None:
    with pytest.raises(FMUError, match=r"fmi2DoStep: not allowed in state 'instantiated'"):
        ctrl.do_step(0.0, 0.02)


def test_step_size_must_be_a_multiple_of_dt(ctrl: FMU, two_bends) -> None:
    started(ctrl, two_bends)
    with pytest.raises(FMUError, match=r"expected communicationStepSize to be a multiple of "
                                       r"dt = 0.02 s but was 0.03 s"):
        ctrl.do_step(0.0, 0.03)
    with pytest.raises(FMUError, match=r"expected currentCommunicationPoint = 0 but was 0.5"):
        ctrl.do_step(0.5, 0.02)
    ctrl.do_step(0.0, 0.1)  # a multiple works: 5 samples
    ctrl.do_step(0.1, 0.02)


def test_outputs_and_fixed_parameters_cannot_be_set(ctrl: FMU, two_bends) -> None:
    with pytest.raises(FMUError, match=r"'V' is an output"):
        ctrl.set({"V": 1.0})
    started(ctrl, two_bends)
    with pytest.raises(FMUError, match=r"'K_theta' is a fixed parameter"):
        ctrl.set({"K_theta": 0.3})


def test_unknown_name_is_a_python_error(ctrl: FMU) -> None:
    with pytest.raises(UnknownVariableError):
        ctrl.set({"no.such": 1.0})


def test_second_instance_is_independent(nsbswr_fmu: Path, two_bends) -> None:
    with FMU(nsbswr_fmu, "a") as a, FMU(nsbswr_fmu, "b") as b:
        started(a, two_bends)
        p = cosim.nsbswr_parameters(two_bends)
        p["K_theta"] = 0.5
        b.initialize(0.0, p, {"pose.x": 0.0, "pose.y": 0.0, "pose.theta": 0.0})
        with pytest.raises(FMUError):
            a.set({"pose.y": math.nan})
        a.do_step(0.0, 0.02)
        b.do_step(0.0, 0.02)
        ga, gb = a.get(["gamma"])["gamma"], b.get(["gamma"])["gamma"]
        assert ga != gb
        # a's value is what a fresh instance with the same inputs computes
        with FMU(nsbswr_fmu, "c") as c:
            started(c, two_bends)
            c.do_step(0.0, 0.02)
            assert c.get(["gamma"])["gamma"] == ga


def test_fmu_state_round_trip(vehicle_fmu: Path, two_bends) -> None:
    with FMU(vehicle_fmu, "v") as v:
        params = cosim.vehicle_parameters(two_bends)
        params.update({"w.x": 0.1, "w.y": 0.1, "w.theta": 0.01})
        v.initialize(0.0, params, {"V": 3.0, "gamma": 0.1})
        state = v.get_state()
        for k in range(20):
            v.do_step(k * 0.02, 0.02)
        first = v.get(cosim.POSE)
        v.set_state(state)
        for k in range(20):
            v.do_step(k * 0.02, 0.02)
        assert v.get(cosim.POSE) == first  # same noise sequence replayed
        v.free_state(state)


def test_vehicle_disturbance_is_seeded(vehicle_fmu: Path, two_bends) -> None:
    def track(seed: int) -> list[float]:
        with FMU(vehicle_fmu, "v") as v:
            params = cosim.vehicle_parameters(two_bends, seed=seed)
            params.update({"w.x": 0.15, "w.y": 0.15, "w.theta": 0.8 * math.pi / 180})
            v.initialize(0.0, params, {"V": 5.0, "gamma": 0.05})
            for k in range(100):
                v.do_step(k * 0.02, 0.02)
            return list(v.get(cosim.POSE).values())

    assert track(7) == track(7)
    assert track(7) != track(8)


def test_errors_are_logged_with_expectation(ctrl: FMU) -> None:
    with pytest.raises(FMUError):
        ctrl.set({"K_d": -1.0})
    err = [r for r in ctrl.records if r.status == "Error"]
    assert err and err[-1].category == "logStatusError"
    assert "expected" in err[-1].message and "-1" in err[-1].message


def test_log_messages_reach_their_own_instance(nsbswr_fmu, vehicle_fmu) -> None:
    """Two FMUs in one process: each error message lands on the instance that said it."""
    with FMU(nsbswr_fmu, "ctrl_a") as a, FMU(vehicle_fmu, "veh_b") as b:
        with pytest.raises(FMUError, match="K_d"):
            a.set({"K_d": -1.0})
        with pytest.raises(FMUError, match="l_b"):
            b.set({"l_b": -1.0})
        assert all("K_d" in r.message for r in a.records)
        assert all("l_b" in r.message for r in b.records)
        with pytest.raises(ValueError, match="unique"):
            FMU(nsbswr_fmu, "ctrl_a")
