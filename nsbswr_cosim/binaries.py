"""Where the built C products are: NSbSWR.fmu, Vehicle.fmu and libnsbswr_core.so.

They are compiled by ``pip install .`` into the package's ``_bin/`` folder. The
environment variable ``NSBSWR_BIN_DIR`` points elsewhere (a CMake build folder) for
development.
"""

from __future__ import annotations

import os
from importlib import metadata, resources
from pathlib import Path


class BinaryNotFoundError(FileNotFoundError):
    """A built product is missing: the package was not installed with its C core."""


def bin_dir() -> Path:
    """The folder of the built products.

    Order: ``NSBSWR_BIN_DIR``; ``_bin/`` beside the imported package; the ``_bin/`` of the
    installed distribution (so that code imported from a source checkout, e.g. by
    ``python -m pytest`` in the repository, still finds what ``pip install .`` built)."""
    env = os.environ.get("NSBSWR_BIN_DIR")
    if env:
        return Path(env)
    here = Path(str(resources.files("nsbswr_cosim") / "_bin"))
    if here.is_dir():
        return here
    try:
        installed = Path(str(metadata.distribution("nsbswr-cosim").locate_file(
            "nsbswr_cosim/_bin")))
    except metadata.PackageNotFoundError:
        return here
    return installed if installed.is_dir() else here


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
