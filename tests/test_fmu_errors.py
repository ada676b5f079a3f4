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


OUTS = ("V", "gamma", "e_d", "e_theta", "V_L", "K_theta_used", "reach.status")


def _sampled(f: FMU, h: float, T: float, outs) -> dict[float, tuple]:
    """The outputs after each communication step of h up to T, keyed by time (rounded)."""
    got, t = {}, 0.0
    for k in range(int(round(T / h))):
        f.do_step(k * h, h)
        t = round((k + 1) * h, 9)
        got[t] = tuple(f.get(outs).values())
    return got


@pytest.mark.parametrize("h", [0.005, 0.01, 0.03, 0.05, 0.1])
def test_any_communication_step_samples_at_dt(nsbswr_fmu, vehicle_fmu, two_bends, h) -> None:
    """A step that is not a multiple of dt (or is shorter) is accepted: each FMU samples at
    its own dt and holds its outputs between samples, so at the times both runs share the
    outputs are the 0.02 run's, exactly (open loop: fixed inputs)."""
    T = 0.6
    with FMU(nsbswr_fmu, "a") as a, FMU(nsbswr_fmu, "b") as b:
        ref = _sampled(started(a, two_bends), 0.02, T, OUTS)
        got = _sampled(started(b, two_bends), h, T, OUTS)
    shared = sorted(set(ref) & set(got))
    assert len(shared) >= 6
    assert all(got[t] == ref[t] for t in shared), [t for t in shared if got[t] != ref[t]]
    par = cosim.vehicle_parameters(two_bends, 3)
    pose = ("pose.x", "pose.y", "pose.theta", "V_applied")
    with FMU(vehicle_fmu, "v1") as v1, FMU(vehicle_fmu, "v2") as v2:
        runs = []
        for v, step in ((v1, 0.02), (v2, h)):
            v.initialize(0.0, par, {"V": 5.0, "gamma": 0.1})
            runs.append(_sampled(v, step, T, pose))
    shared = sorted(set(runs[0]) & set(runs[1]))
    assert all(runs[0][t] == runs[1][t] for t in shared)
    assert runs[0][shared[-1]] != runs[0][shared[0]]  # it did move


def test_a_step_too_long_and_wrong_points_are_refused(ctrl: FMU, two_bends) -> None:
    started(ctrl, two_bends)
    with pytest.raises(FMUError, match=r"is 1e\+09 samples of dt = 0.02 s; at most 100000 per "
                                       r"call"):
        ctrl.do_step(0.0, 1e9 * 0.02)
    with pytest.raises(FMUError, match=r"expected currentCommunicationPoint = 0 but was 0.5"):
        ctrl.do_step(0.5, 0.02)
    ctrl.do_step(0.0, 0.1)  # 5 samples at once
    ctrl.do_step(0.1, 0.02)


@pytest.mark.parametrize("x", [-1e308, 1e300])
def test_a_non_finite_output_is_refused_naming_the_cause(nsbswr_fmu, two_bends, x) -> None:
    """A finite but extreme pose makes the Lyapunov function overflow: the FMU refuses to
    hand out inf, at initialization or in a step, naming the output and the cause."""
    start = {"pose.x": two_bends.start.x, "pose.y": two_bends.start.y,
             "pose.theta": two_bends.start.theta}
    with FMU(nsbswr_fmu, "a") as a:
        with pytest.raises(FMUError) as e:
            a.initialize(0.0, cosim.nsbswr_parameters(two_bends), start | {"pose.x": x})
        assert e.value.function == "fmi2ExitInitializationMode"
        assert (f"the output 'V_L' would be inf at t = 0 (extreme values: pose.x = {x:g}); "
                "refused") in str(e.value)
    with FMU(nsbswr_fmu, "b") as b:
        b.initialize(0.0, cosim.nsbswr_parameters(two_bends), start)
        b.do_step(0.0, 0.02)
        b.set({"pose.x": x})
        with pytest.raises(FMUError, match=r"fmi2DoStep: the output '\w+' would be (inf|nan)"):
            b.do_step(0.02, 0.02)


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
