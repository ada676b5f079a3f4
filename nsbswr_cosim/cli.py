"""``nsbswr-cosim``: run scenarios, export the FMUs, show what is installed. The parser is
assembled from each command's module (:mod:`nsbswr_cosim.commands`); an error a user can
mend ends in one line and exit 2."""

from __future__ import annotations

import argparse
import sys

from . import __version__
from .commands import PARSERS
from .commands.common import UsageError


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="nsbswr-cosim",
        description="NSbSWR waypoint navigation (FMI 2.0 and 3.0 FMUs) co-simulated from "
        "Python.")
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    for add in PARSERS:
        add(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    from .scenario import ScenarioError

    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except ScenarioError as exc:
        print(f"nsbswr-cosim: {exc}", file=sys.stderr)
        return 2
    except UsageError as exc:
        print(f"nsbswr-cosim {args.command}: {exc}", file=sys.stderr)
        return 2
    except ImportError as exc:  # the C core or an FMU does not match this package
        from .core import CoreMismatch

        if not isinstance(exc, CoreMismatch):
            raise
        print(f"nsbswr-cosim {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
