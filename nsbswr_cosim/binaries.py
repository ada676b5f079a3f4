"""Where the built C products are: NSbSWR.fmu, Vehicle.fmu and libnsbswr_core.so.

They are compiled by ``pip install .`` into the package's ``_bin/`` folder. The
environment variable ``NSBSWR_BIN_DIR`` points elsewhere (a CMake build folder) for
development.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path


class BinaryNotFoundError(FileNotFoundError):
    """A built product is missing: the package was not installed with its C core."""


def bin_dir() -> Path:
    env = os.environ.get("NSBSWR_BIN_DIR")
    if env:
        return Path(env)
    return Path(str(resources.files("nsbswr_cosim") / "_bin"))


def _find(name: str) -> Path:
    p = bin_dir() / name
    if not p.is_file():
        raise BinaryNotFoundError(
            f"{p}: not found. Install the package with `pip install .` (it compiles the C "
            "core), or set NSBSWR_BIN_DIR to a CMake build folder of fmu/.")
    return p


def fmu_path(model: str) -> Path:
    """Path of ``<model>.fmu`` (``NSbSWR`` or ``Vehicle``)."""
    return _find(f"{model}.fmu")


def core_library() -> Path:
    """Path of the C API shared library."""
    return _find("libnsbswr_core.so")
