"""What every command shares: the error for a command line that cannot run as given."""

from __future__ import annotations


def has_display() -> bool:
    """Whether a window can open here (sumo-gui needs one)."""
    import os

    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class UsageError(Exception):
    """A command line that cannot run as given: one line, exit 2, before anything runs."""
