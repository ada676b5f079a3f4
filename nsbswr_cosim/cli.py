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


# Options whose value may start with "-": netconvert names an OpenDRIVE road's edges "-4.0.00"
# and the like, which argparse takes for an option unless written --from=-4.0.00.
DASHED_VALUES = ("--from", "--to", "--via", "--route")


def _join_dashed(argv: list[str]) -> list[str]:
    """``--from -4.0.00`` as ``--from=-4.0.00`` (for the options in DASHED_VALUES)."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in DASHED_VALUES and i + 1 < len(argv) and argv[i + 1].startswith("-") \
                and not argv[i + 1].startswith("--"):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    from .scenario import ScenarioError

    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(_join_dashed(argv) if argv[:1] == ["new"] else argv)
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
