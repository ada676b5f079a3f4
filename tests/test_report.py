"""The run report: ``run`` leaves ``report.html`` with the verdict and every figure inlined
(no network), and the page shows them in a real browser (Debian's chromium, driven headless
by Playwright; skipped with the reason where none is installed)."""

from __future__ import annotations

import base64
import re
import shutil
from pathlib import Path

import pytest

from nsbswr_cosim import cli

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    """two_bends run to its end (pass), and cut at 3 s (a timeout: fail, stopped)."""
    base = tmp_path_factory.mktemp("report")
    assert cli.main(["run", "two_bends", "--out", str(base / "done"), "--no-progress"]) == 0
    assert cli.main(["run", "two_bends", "--out", str(base / "cut"), "--no-progress",
                     "--set", "scenario.duration=3.0"]) == 1
    return {"done": base / "done", "cut": base / "cut"}


def test_report_inlines_every_figure_and_needs_no_network(runs) -> None:
    page = (runs["done"] / "report.html").read_text()
    figs = re.findall(r'data-figure="(\w+)"', page)
    assert figs == ["trajectory", "timeline", "errors"]  # two_bends never avoids
    assert not re.search(r'(src|href)="(https?:)?//', page)  # nothing fetched
    for data in re.findall(r'src="data:image/png;base64,([^"]+)"', page):
        assert base64.b64decode(data)[:8] == b"\x89PNG\r\n\x1a\n"
    assert 'id="verdict" class="pass"' in page
    assert "parked0" in page  # the predictions that acted name their obstacle by SUMO id
    assert "instantaneous speed model" in page  # the paper's model is said, not hidden


def test_a_cut_run_reports_its_failure_and_where_it_stopped(runs) -> None:
    page = (runs["cut"] / "report.html").read_text()
    assert 'id="verdict" class="fail"' in page and "timeout" in page
    assert (runs["cut"] / "plots" / "timeline.png").stat().st_size > 10_000


@pytest.mark.skipif(CHROMIUM is None, reason="no chromium installed (apt-get install "
                    "chromium): the page is not opened in a browser")
def test_report_opens_in_a_real_browser(runs) -> None:
    sync = pytest.importorskip("playwright.sync_api", reason="playwright not installed")
    with sync.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        try:
            tab = browser.new_page(viewport={"width": 1200, "height": 900})
            tab.goto((runs["done"] / "report.html").as_uri())
            assert tab.inner_text("#verdict").startswith("verdict: pass")
            shown = tab.eval_on_selector_all(
                "figure[data-figure] img",
                "imgs => imgs.map(i => [i.closest('figure').dataset.figure, i.naturalWidth])")
            assert [f for f, _ in shown] == ["trajectory", "timeline", "errors"]
            assert all(w > 500 for _, w in shown), shown  # each decoded as a real picture
            tab.goto((runs["cut"] / "report.html").as_uri())
            assert tab.inner_text("#verdict").startswith("verdict: fail")
        finally:
            browser.close()


def test_replay_gif_has_a_frame_every_tenth_of_a_second(runs, tmp_path) -> None:
    from PIL import Image

    out = tmp_path / "r.gif"
    assert cli.main(["replay", str(runs["done"]), "--out", str(out), "--no-progress"]) == 0
    with Image.open(out) as im:
        assert im.size == (512, 384) and im.n_frames == 127  # 12.60 s at 0.1 s, and the end


def test_sumo_replays_the_runs_fcd_output_where_it_was(runs, tmp_path) -> None:
    """The sumo-gui command, run headless with sumo: every vehicle of the run's fcd output is
    replayed at the positions logged (the ego's type, the tool's own, comes with it)."""
    import gzip
    import subprocess
    import xml.etree.ElementTree as ET

    from nsbswr_cosim.report import replay

    again = tmp_path / "again.xml"
    cmd = replay.sumo_gui(runs["done"], gui="sumo") + ["--fcd-output", str(again)]
    subprocess.run(cmd, check=True, capture_output=True)

    def at(root, t: str) -> dict[str, tuple[str, str]]:
        step = root.find(f"./timestep[@time='{t}']")
        return {v.get("id"): (v.get("x"), v.get("y")) for v in step.iter("vehicle")}

    with gzip.open(runs["done"] / "fcd.xml.gz") as f:
        first = ET.parse(f).getroot()
    second = ET.parse(again).getroot()
    for t in ("2.00", "6.00", "12.00"):
        assert set(at(first, t)) == {"ego", "parked0"}
        assert at(second, t) == at(first, t)


def test_replay_of_a_folder_that_is_no_run_is_a_usage_error(tmp_path, capsys) -> None:
    assert cli.main(["replay", str(tmp_path)]) == 2
    assert "no summary.json" in capsys.readouterr().err
