"""What every command shares: the error for a command line that cannot run as given."""

from __future__ import annotations


class UsageError(Exception):
    """A command line that cannot run as given: one line, exit 2, before anything runs."""
