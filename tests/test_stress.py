"""Generated scenarios as the judge (a smoke of ``nsbswr-cosim stress``; the full run is in
benchmarks/stress.py): netgenerate networks the project never saw, a random route, random
traffic, the ego inserted by the tool; SUMO's own collision output says whether the ego hit
anything, and it never does."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from nsbswr_cosim import loader, stress
from nsbswr_cosim.sumo import collisions
from nsbswr_cosim.sumo.network import NetworkError, read_net, route_geometry
from nsbswr_cosim.sumo.session import routes_define

SEEDS = (3, 5, 7)  # a grid, a random network and a spider web; parked, slow, oncoming cars


@pytest.fixture(scope="module")
def generated(tmp_path_factory) -> list[Path]:
    root = tmp_path_factory.mktemp("stress")
    return [stress.generate(root / f"g{k}", stress.draw(f"g{k}", k)) for k in SEEDS]


def test_generated_scenarios_load_and_insert_their_ego(generated) -> None:
    kinds = set()
    for folder in generated:
        scn = loader.load(str(folder))
        spec = stress.draw(folder.name, int(folder.name[1:]))
        kinds.add(spec.kind)
        assert not routes_define(scn.sumo.config, scn.sumo.ego), "the tool inserts the ego"
        assert len(scn.waypoints) >= 10 and len(scn.sumo.route) >= 2
        net = read_net(scn.sumo.net)
        length = sum(net.getEdge(e).getLength() for e in scn.sumo.route)
        assert 150.0 <= length <= 400.0
        geom = route_geometry(scn.sumo.net, list(scn.sumo.route), 1.0)
        assert len(geom.left) > 4 and len(geom.right) > 4
    assert kinds == {"grid", "spider", "rand"}


def test_generated_runs_never_collide(generated, tmp_path) -> None:
    """Every scenario with avoidance off and on: no ego collision in SUMO's collision output,
    braking never harder than b_max (no emergency was needed), and each run ends done or
    blocked by a named obstacle or border."""
    rows, summary = stress.run_folders(generated, [1], tmp_path, workers=2)
    assert len(rows) == 2 * len(SEEDS)
    assert summary["sumo_collisions"] == 0, summary
    assert summary["max_braking"] <= 4.5 + 1e-9 and summary["runs_with_emergency"] == 0
    for r in rows:
        assert r.stop_reason in ("done", "blocked"), (r.scenario, r.label, r.failure)
        assert Path(r.out_dir, "collisions.xml").is_file()
        if r.stop_reason == "blocked":
            s = json.loads(Path(r.out_dir, "summary.json").read_text())
            assert "no verified way on past" in s["error"]
    assert sum(r.stop_reason == "done" for r in rows) >= 3, summary
    assert json.loads((tmp_path / "stress.json").read_text())["runs"] == len(rows)


def test_route_edges_must_be_connected(generated, tmp_path) -> None:
    scn = loader.load(str(generated[0]))
    edges = list(scn.sumo.route)
    with pytest.raises(NetworkError, match=r"are not connected"):
        route_geometry(scn.sumo.net, [edges[0], edges[0]], 1.0)


def test_sumo_collision_output_is_read_as_the_judge(tmp_path) -> None:
    (tmp_path / "collisions.xml").write_text(
        '<collisions>\n  <collision time="3.2" type="collision" lane="a_0" pos="1" '
        'collider="ego" victim="parked0"/>\n  <collision time="4" collider="x" victim="y"/>\n'
        '  <collision time="5" collider="car3" victim="ego"')  # cut short by a kill
    assert collisions.ego_collisions(tmp_path) == 2
    assert collisions.ego_collisions(tmp_path / "nothing") == 0


def test_exact_overlaps_tell_sumos_lane_model_from_contact(tmp_path) -> None:
    """SUMO judges a vehicle on a lane by the lane's direction; the exact rotated footprints
    say whether the ego really touched: a car 6 m ahead did not, one 3 m ahead did."""
    import pandas as pd

    for x, touched in ((10.0, 0), (5.0, 1)):
        d = tmp_path / f"x{x:g}"
        d.mkdir()
        (d / "collisions.xml").write_text(
            '<collisions><collision time="1.04" collider="ego" victim="car"/></collisions>')
        pd.DataFrame({"t": [1.0], "x": [0.0], "y": [0.0], "theta": [0.0]}).to_parquet(
            d / "steps.parquet")
        pd.DataFrame({"step": [50], "t": [1.0], "id": ["car"], "x": [x], "y": [0.0],
                      "theta": [0.0], "length": [4.5], "width": [1.8], "speed": [0.0]}
                     ).to_csv(d / "obstacles.csv", index=False)
        assert collisions.ego_collisions(d) == 1
        assert collisions.exact_overlaps(d) == touched


@pytest.mark.parametrize("k, seed", [(199, 1), (358, 2)])
def test_sumo_judges_the_ego_where_its_footprint_is(k: int, seed: int, tmp_path) -> None:
    """Two generated scenarios where SUMO once judged a contact the exact footprints did not
    have (the session gave SUMO the front bumper, and SUMO draws a strip along the lane
    behind it): 199, the ego turning back into its lane 10 degrees off it beside a parked
    car, and 358, the ego standing across a junction's internal lane as a car crosses. With
    the strip centred on the footprint SUMO's collision output holds no ego collision."""
    name = f"stress_{k:04d}"
    folder = stress.generate(tmp_path / name, stress.draw(name, k))
    rows, summary = stress.run_folders([folder], [seed], tmp_path / "out", ("on",), workers=1)
    assert len(rows) == 1 and summary["sumo_collisions"] == 0, rows[0].failure
    assert rows[0].stop_reason in ("done", "blocked"), rows[0].failure
