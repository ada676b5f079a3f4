"""``nsbswr-cosim new``: a scenario from a user's network that ``run`` runs as it is, from a
net, a .sumocfg with its routes, or an OpenDRIVE road; bad input says what and writes
nothing."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from nsbswr_cosim import cli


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
])
def test_new_rejects_bad_input_and_writes_nothing(grid, tmp_path, capsys, args, message):
    folder = tmp_path / "bad"
    assert cli.main(["new", str(folder), "--net", str(grid / "g.net.xml"), *args]) == 2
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

    with pytest.raises(scenario.ScenarioError, match=r"curve_traffic/scenario\.toml") as e:
        scenario.load("curve_traffic", [override])
    assert message in str(e.value)
    assert scenario.load("curve_traffic", ["risk.LD=0.5"]).LD == 0.5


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
        assert stress.ego_collisions(out) == 0, (k, s["error"])
    assert set(reasons) <= {"done", "blocked", "timeout"}, reasons
    assert reasons.count("done") >= 10, reasons
