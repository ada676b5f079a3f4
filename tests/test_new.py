"""``nsbswr-cosim new``: a scenario from a user's network that ``run`` runs as it is, from a
net, a .sumocfg with its routes, or an OpenDRIVE road; bad input says what and writes
nothing."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from nsbswr_cosim import cli, loader
from nsbswr_cosim.sumo import collisions


def _sumo_tool(tool: str) -> str:
    import sumo

    return str(Path(sumo.SUMO_HOME) / "bin" / tool)


@pytest.fixture(scope="module")
def grid(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("net")
    import sumo

    env = dict(os.environ, SUMO_HOME=str(sumo.SUMO_HOME))
    subprocess.run([_sumo_tool("netgenerate"), "--grid", "--grid.number", "3", "--grid.length",
                    "100", "-L", "2", "--default.junctions.radius", "15", "--no-turnarounds",
                    "true", "--no-warnings", "true", "-o", str(d / "g.net.xml")], check=True,
                   capture_output=True, env=env)
    subprocess.run([_sumo_tool("netconvert"), "-s", str(d / "g.net.xml"), "--opendrive-output",
                    str(d / "g.xodr"), "--no-warnings", "true"], check=True, capture_output=True,
                   env=env)
    (d / "g.rou.xml").write_text('<routes><vType id="car" length="4.5" width="1.8"/>'
                                 '<route id="r1" edges="A0A1 A1A2"/></routes>')
    (d / "g.sumocfg").write_text('<configuration><input><net-file value="g.net.xml"/>'
                                 '<route-files value="g.rou.xml"/></input></configuration>')
    return d


@pytest.mark.parametrize("source", ["net", "sumocfg", "opendrive"])
def test_new_scenario_runs_as_it_is(grid, tmp_path, capsys, source) -> None:
    """The guide's two commands: `new`, then `run` with no hand edit; the ego is inserted by
    the tool and the run ends with a documented stop reason."""
    args = {"net": ["--net", str(grid / "g.net.xml"), "--from", "A0A1", "--to", "A1A2"],
            "sumocfg": ["--sumocfg", str(grid / "g.sumocfg"), "--route", "r1"],
            "opendrive": ["--opendrive", str(grid / "g.xodr")]}[source]
    folder = tmp_path / f"mine_{source}"
    assert cli.main(["new", str(folder), *args]) == 0
    assert "run it with: nsbswr-cosim run" in capsys.readouterr().out
    if source == "sumocfg":
        assert (folder / "g.rou.xml").read_text() == (grid / "g.rou.xml").read_text()
    rc = cli.main(["run", str(folder), "--out", str(tmp_path / "out"), "--no-progress"])
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["stop_reason"] in ("done", "blocked", "timeout") and rc in (0, 1)
    assert s["extra"]["ego_inserted"] is True and s["extra"]["collisions"] == 0
    if source != "opendrive":  # a straight route on the grid: it gets there
        assert s["stop_reason"] == "done" and s["switches"] == s["waypoints"]


@pytest.mark.parametrize("args,message", [
    (["--from", "A0A1", "--to", "nope"], "edge 'nope' is not in the network"),
    (["--from", "A0A1"], "--from and --to go together"),
    (["--route", "r9"], "no route (or vehicle) of that id"),
    (["--from", "A0A1", "--via", "Q1", "--to", "A1A2"], "edge 'Q1' is not in the network"),
    (["--net", "/nonexistent/x.net.xml"], "/nonexistent/x.net.xml: file not found"),
    (["--sumocfg", "CFG"], "argument --sumocfg: not allowed with argument --net"),
    (["--net", "CUT"], "cut.net.xml: not a readable SUMO network"),
])
def test_new_rejects_bad_input_and_writes_nothing(grid, tmp_path, capsys, args, message):
    folder = tmp_path / "bad"
    net = grid / "g.net.xml"
    (tmp_path / "cut.net.xml").write_text(net.read_text()[:3000])  # a download cut short
    args = [{"CFG": str(grid / "g.sumocfg"), "CUT": str(tmp_path / "cut.net.xml")}.get(a, a)
            for a in args]
    base = [] if "--net" in args else ["--net", str(net)]
    try:
        rc = cli.main(["new", str(folder), *base, *args])
    except SystemExit as exc:  # argparse's own usage errors
        rc = exc.code
    assert rc == 2
    assert message in capsys.readouterr().err
    assert not folder.exists()


@pytest.mark.parametrize("override,message", [
    ("road.LD=0.5", "road.LD: the [road] table describes a road for runs without SUMO"),
    ("risk.LX=0.5", "risk.LX: unknown key"),
    ("risk.LD=-1", "risk.LD: expected a value >= 0.0"),
    ('sumo.route=["E9"]', "sumo.route"),
])
def test_risk_and_route_keys_fail_at_load(override, message) -> None:
    """LD is risk.LD in any scenario (a SUMO one too); a [road] table holding only LD, an
    unknown [risk] key, a bad value or a route edge the net lacks is a one-line error naming
    the file and the key, before anything runs."""
    from nsbswr_cosim import scenario

    with pytest.raises(scenario.ScenarioError) as e:
        loader.load("curve_traffic", [override])
    assert str(e.value).startswith(f"--set {override}: ")  # the option, not the file
    assert message in str(e.value)
    assert loader.load("curve_traffic", ["risk.LD=0.5"]).LD == 0.5


def test_twenty_random_networks_scaffold_and_run(tmp_path) -> None:
    """20 netgenerate networks (grid, spider, random; 1-3 lanes): `new` with a random
    connected route on each, then `run` without a hand edit: every run starts and ends with
    a documented stop reason, and SUMO records no ego collision."""
    from nsbswr_cosim import stress

    reasons = []
    for k in range(20):
        kind, lanes = stress.KINDS[k % 3], 1 + k % 3
        net = stress.netgenerate(kind, lanes, 100 + k, tmp_path / f"n{k}.net.xml")
        folder = tmp_path / f"s{k}"
        assert cli.main(["new", str(folder), "--net", str(net), "--seed", str(k),
                         "--V-T", "5"]) == 0
        out = tmp_path / f"r{k}"
        cli.main(["run", str(folder), "--out", str(out), "--no-progress"])
        s = json.loads((out / "summary.json").read_text())
        reasons.append(s["stop_reason"])
        assert collisions.ego_collisions(out) == 0, (k, s["error"])
    assert set(reasons) <= {"done", "blocked", "timeout"}, reasons
    assert reasons.count("done") >= 10, reasons


@pytest.fixture(scope="module")
def scaffolded(grid, tmp_path_factory) -> Path:
    """A scenario `new` wrote on the grid (route A0A1 -> A1A2 -> A2? : three edges)."""
    folder = tmp_path_factory.mktemp("scaffolded") / "mine"
    assert cli.main(["new", str(folder), "--net", str(grid / "g.net.xml"), "--from", "A0A1",
                     "--to", "A1A2"]) == 0
    return folder


# Every bad input of a user's network (issue: bring your own network): the --set option or
# the file edit, the key the one-line message names, and the reason it gives.
BAD_NETWORK_INPUTS = [
    ('waypoints.generate.lane=["A0A1_0", "A1A2_0"]', "waypoints.generate.lane",
     "expected \"right\", \"left\" or a lane index >= 0"),
    ("waypoints.generate.end=5000.0", "waypoints.generate.end",
     "lies past the end of the route's lane chain"),
    ("waypoints.generate.spacing=-1", "waypoints.generate.spacing", "expected a value > 0.0"),
    ('sumo.route=["A0A1", "B1C1"]', "sumo.route", "'A0A1' and 'B1C1' are not connected"),
    ('sumo.route=["A0A1", "Q9"]', "sumo.route", "the route edge 'Q9' is not in the network"),
    ("road.LD=0.5", "road.LD", "the safety distance of any scenario is risk.LD"),
    ("risk.LD=abc", "risk.LD", "expected a number, got 'abc'"),
    ('sumo.config="nope.sumocfg"', "sumo.config", "not found"),
    ("waypoints.generate.lane=7", "waypoints.generate.lane", "lane 7 does not exist"),
]


@pytest.mark.parametrize("override,key,reason", BAD_NETWORK_INPUTS)
def test_bad_network_input_is_one_line_exit_2_nothing_written(scaffolded, tmp_path, capsys,
                                                              override, key, reason) -> None:
    out = tmp_path / "out"
    rc = cli.main(["run", str(scaffolded), "--set", override, "--out", str(out),
                   "--no-progress"])
    err = capsys.readouterr().err.strip()
    assert rc == 2, err
    assert len(err.splitlines()) == 1, err
    assert f"--set {override}: " in err and f"{key}:" in err and reason in err, err
    assert not out.exists()


def test_truncated_net_is_one_line_exit_2(scaffolded, tmp_path, capsys) -> None:
    import shutil

    folder = tmp_path / "cut"
    shutil.copytree(scaffolded, folder)
    net = next(folder.glob("*.net.xml"))
    net.write_text(net.read_text()[: len(net.read_text()) // 2])
    rc = cli.main(["run", str(folder), "--out", str(tmp_path / "out"), "--no-progress"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert net.name in err and "sumo.route" in err, err
    assert not (tmp_path / "out").exists()


def test_more_waypoints_than_the_fmu_has_slots_is_a_clear_error(tmp_path, capsys) -> None:
    """A route generated at a spacing that needs more than NSbSWR.fmu's waypoint slots: one
    line naming the key and the limit, exit 2 (not a traceback from the FMU's variables)."""
    from nsbswr_cosim import cli, core
    from nsbswr_cosim.scenario.parse import MAX_WAYPOINTS

    assert MAX_WAYPOINTS == core.max_waypoints()
    rc = cli.main(["run", "lane_change", "--out", str(tmp_path / "o"), "--no-progress",
                   "--set", 'waypoints.generate={route=true,spacing=1.0,lane="right"}'])
    err = capsys.readouterr().err
    assert rc == 2 and "generate" in err and "more than NSbSWR.fmu's 64 slots" in err, err
