"""``report.html``: one self-contained page per run folder (figures inlined, no network),
to open after a run: the verdict and its reasons first, then what acted (predictions,
gain changes, the fail-safe), the summary, the trajectory, the run over time, and the
events. Built from the files the run wrote (``summary.json``, ``reach.json``,
``events.json``, the step log, ``plots/``)."""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path
from typing import Any

FIRST = ("stop_reason", "sim_time", "finish_time", "waypoints", "switches", "wall_time")
FIGURES = (("trajectory.png", "The trajectory", "road, LD lines, obstacles, waypoints, "
            "footprints and the reachable space of each analysis"),
           ("timeline.png", "The run over time", "speeds, acceleration, mode, K_theta and "
            "the predicted intersections (filled: mitigated)"),
           ("errors.png", "Lyapunov function and errors", "V_L, distance and heading errors"),
           ("avoidance.png", "The detour", "the limit-cycle avoidance round an obstacle"))

STYLE = """body{font-family:sans-serif;max-width:1100px;margin:1em auto;color:#222}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:2px 8px;
font-size:13px;text-align:left}th{background:#f3f3f3}.pass{color:#176417}.fail{color:#b00}
img{max-width:100%;border:1px solid #ddd}figure{margin:1em 0}figcaption{font-size:13px}"""


def _esc(v: Any) -> str:
    """A cell: text as it is, a float to 6 significant digits, anything else as JSON."""
    if isinstance(v, float):
        return html.escape(f"{v:.6g}")
    return html.escape(v if isinstance(v, str) else json.dumps(v))


def _table(rows: list[tuple[Any, ...]], head: tuple[str, ...]) -> str:
    th = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td>{_esc(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><tr>{th}</tr>{body}</table>"


def _figure(path: Path, title: str, caption: str) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return (f'<figure data-figure="{html.escape(path.stem)}"><h3>{html.escape(title)}</h3>'
            f'<img alt="{html.escape(title)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def _acted(analyses: list[dict]) -> str:
    rows = [(a["t"], a["target"], a["status"], a.get("risk_kind") or "",
             a.get("risk_obstacle") or "", round(a.get("risk_depth") or 0.0, 3),
             a.get("tried", 0), bool(a.get("mitigated")), a.get("K_theta"))
            for a in analyses if a.get("predicted") or a.get("risk")]
    if not rows:
        return "<p>No analysis predicted an intersection.</p>"
    return ("<p>Each analysis that predicted an intersection; what remains after the risk "
            "management (empty when it was cleared).</p>"
            + _table(rows, ("t [s]", "target", "status", "still with", "obstacle",
                            "depth [m]", "K_theta tried", "mitigated", "K_theta used")))


def write(out: Path, title: str, summary: dict, analyses: list[dict]) -> Path:
    """Write ``out/report.html`` from the run folder ``out`` (its summary and analyses as
    read by the caller, its events, its figures in ``plots/``; figures that the run did not
    make are left out)."""
    events = json.loads((out / "events.json").read_text())
    extra = summary.get("extra", {})
    verdict = extra.get("verdict", "fail")
    reasons = extra.get("verdict_reasons", [])
    why = ": " + html.escape("; ".join(reasons)) if reasons else ""
    parts = [f"<h1>{html.escape(title)}</h1>",
             f'<p id="verdict" class="{html.escape(verdict)}"><b>verdict: '
             f"{html.escape(verdict)}</b>{why}</p>"]
    if summary.get("error"):
        parts.append(f"<p>stopped by: {html.escape(summary['error'])}</p>")
    for w in extra.get("warnings", []):
        parts.append(f"<p>warning: {html.escape(str(w))}</p>")
    parts.append("<h2>What acted</h2>")
    parts.append(_acted(analyses))
    parts.append("<h2>Summary</h2>")
    rows = [(k, summary.get(k)) for k in FIRST]
    rows += [(k, v) for k, v in extra.items() if k not in ("verdict", "verdict_reasons",
                                                             "warnings")]
    parts.append(_table(rows, ("figure", "value")))
    parts.append("<h2>Figures</h2>")
    for name, t, cap in FIGURES:
        p = out / "plots" / name
        if p.exists():
            parts.append(_figure(p, t, cap))
    parts.append("<h2>Events</h2>")
    parts.append(_table([(e.get("t"), e.get("event"),
                          {k: v for k, v in e.items() if k not in ("t", "step", "event")})
                         for e in events], ("t [s]", "event", "details"))
                 if events else "<p>No events (contacts, collisions, teleports, stops).</p>")
    page = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}"
            f"</title><style>{STYLE}</style></head><body>{''.join(parts)}</body></html>")
    path = out / "report.html"
    path.write_text(page)
    return path
