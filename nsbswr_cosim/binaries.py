"""Where the built C products are: NSbSWR.fmu, Vehicle.fmu (FMI 2.0), NSbSWR-fmi3.fmu,
Vehicle-fmi3.fmu (FMI 3.0) and libnsbswr_core.so.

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


def fmu_path(model: str, fmi: int = 2) -> Path:
    """Path of ``<model>.fmu`` (``NSbSWR`` or ``Vehicle``; FMI 2.0) or, with ``fmi=3``,
    of ``<model>-fmi3.fmu`` (the same model as FMI 3.0)."""
    if fmi not in (2, 3):
        raise ValueError(f"fmi must be 2 or 3, not {fmi!r}")
    return _find(f"{model}.fmu" if fmi == 2 else f"{model}-fmi3.fmu")


def core_library() -> Path:
    """Path of the C API shared library."""
    return _find("libnsbswr_core.so")
