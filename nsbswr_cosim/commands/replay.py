"""``nsbswr-cosim replay RUN``: a finished run played back, as an animated GIF, and in
sumo-gui from SUMO's fcd output of the run."""

from __future__ import annotations

import argparse
import shlex
import subprocess
from pathlib import Path

from .common import UsageError, has_display


def _cmd_replay(args: argparse.Namespace) -> int:
    from ..report import replay

    run = Path(args.run)
    if args.every <= 0 or args.fps <= 0 or args.window <= 0:
        raise UsageError("--every, --fps and --window must be positive")
    try:
        if args.sumo_gui:
            if not has_display():
                raise UsageError("--sumo-gui needs a display (DISPLAY is not set); without "
                                 "it, replay writes the GIF and prints the sumo-gui command")
            return subprocess.call(replay.sumo_gui(run))
        out = replay.gif(run, Path(args.out) if args.out else None, every=args.every,
                         fps=args.fps, window=args.window, progress=not args.no_progress)
        print(f"replay: {out}")
        try:
            print("in sumo-gui: " + shlex.join(replay.sumo_gui(run)))
        except replay.ReplayError as exc:
            print(f"no sumo-gui replay: {exc}")
    except replay.ReplayError as exc:
        raise UsageError(str(exc)) from None
    return 0


def add_replay(sub: argparse._SubParsersAction) -> None:
    r = sub.add_parser("replay", help="play a finished run back: an animated GIF, or "
                       "sumo-gui from SUMO's fcd output",
                       description="Play a finished run back: RUN/replay.gif shows the ego, "
                       "the traffic as logged, the reachable-space hull in force, the road "
                       "with its LD lines and the waypoints, with time, mode and speed; the "
                       "sumo-gui command that replays the run's fcd.xml.gz is printed (or "
                       "run, with --sumo-gui).")
    r.add_argument("run", help="a run folder (the one run printed, e.g. runs/two_bends/sumo/1)")
    r.add_argument("--out", help="the GIF to write (default: RUN/replay.gif)")
    r.add_argument("--every", type=float, default=0.1,
                   help="simulated seconds between frames (default 0.1; a long run gets "
                   "at most 600 frames)")
    r.add_argument("--fps", type=int, default=10, help="frames a second (default 10: "
                   "real time at --every 0.1)")
    r.add_argument("--window", type=float, default=50.0,
                   help="width of the view that follows the ego [m] (default 50)")
    r.add_argument("--sumo-gui", action="store_true",
                   help="open the run's fcd replay in sumo-gui instead (needs a display)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.set_defaults(func=_cmd_replay)
