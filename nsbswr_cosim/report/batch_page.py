"""``report.html`` of a batch folder: how many runs passed, and the results table (a row a
run: verdict, stop, waypoints, time, contacts, SUMO's driver beside it when it drove, and
why a run failed, its baseline comparison included), each run linked to its folder."""

from __future__ import annotations

import html
import math
import os
from pathlib import Path
from typing import Any

from .page import STYLE, _esc

COLUMNS = (("scenario", "scenario"), ("label", "label"), ("seed", "seed"),
           ("stop_reason", "stop"), ("switches", "waypoints"), ("finish_time", "finish [s]"),
           ("contacts", "contacts"), ("sumo_collisions", "SUMO collisions"),
           ("versus", "against SUMO's driver"), ("time_ratio", "time ratio"),
           ("failure", "why it failed"))


def _cell(row: dict[str, Any], key: str) -> str:
    v = row.get(key)
    if key == "switches":
        return f"{row['switches']}/{row['waypoints']}"
    if isinstance(v, float) and math.isnan(v):
        return ""
    return _esc(v if v is not None else "")


def write(rows: list[dict[str, Any]], out_root: Path, baseline: bool) -> Path:
    """Write ``out_root/report.html`` from the batch's rows (its results table)."""
    out_root = Path(out_root)
    failed = [r for r in rows if not r["passed"]]
    head = "".join(f"<th>{html.escape(h)}</th>" for _, h in COLUMNS)
    body = []
    for r in rows:
        run = Path(r["out_dir"])
        target = run / "report.html" if (run / "report.html").is_file() else run
        link = os.path.relpath(target, out_root) if run.is_absolute() else str(target)
        cells = "".join(f"<td>{_cell(r, k)}</td>" for k, _ in COLUMNS)
        verdict = "pass" if r["passed"] else "fail"
        body.append(f'<tr class="{verdict}"><td><a href="{html.escape(link)}">{verdict}</a>'
                    f"</td>{cells}</tr>")
    summary = (f"{len(rows) - len(failed)} of {len(rows)} runs passed"
               + (", judged against a baseline as well" if baseline else ""))
    page = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>batch {out_root.name}"
            f"</title><style>{STYLE}</style></head><body><h1>Batch {html.escape(out_root.name)}"
            f'</h1><p id="verdict" class="{"fail" if failed else "pass"}"><b>'
            f"{html.escape(summary)}</b></p><table><tr><th>verdict</th>{head}</tr>"
            f"{''.join(body)}</table></body></html>")
    path = out_root / "report.html"
    path.write_text(page)
    return path
