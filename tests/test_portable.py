"""The shipped FMU binaries load on any x86-64 Linux with glibc >= 2.17 (RHEL 9, Ubuntu
20.04, Debian 11): read from their dynamic symbol table, no symbol needs a newer glibc
version, and they need no library beyond libc and libm."""

from __future__ import annotations

import io
import re
import zipfile
from pathlib import Path

import pytest
from elftools.elf.dynamic import DynamicSection
from elftools.elf.elffile import ELFFile
from elftools.elf.gnuversions import GNUVerNeedSection


def _elf(fmu: Path, model: str) -> ELFFile:
    with zipfile.ZipFile(fmu) as z:
        return ELFFile(io.BytesIO(z.read(f"binaries/linux64/{model}.so")))


def glibc_needed(elf: ELFFile) -> set[tuple[int, ...]]:
    """The GLIBC_x.y versions the object's symbols require."""
    out = set()
    for sec in elf.iter_sections():
        if isinstance(sec, GNUVerNeedSection):
            for _, auxs in sec.iter_versions():
                for aux in auxs:
                    m = re.fullmatch(r"GLIBC_(\d+(?:\.\d+)*)", aux.name)
                    if m:
                        out.add(tuple(int(x) for x in m.group(1).split(".")))
    return out


def libraries_needed(elf: ELFFile) -> set[str]:
    return {t.needed for sec in elf.iter_sections() if isinstance(sec, DynamicSection)
            for t in sec.iter_tags() if t.entry.d_tag == "DT_NEEDED"}


@pytest.mark.parametrize("model", ["NSbSWR", "Vehicle"])
def test_binaries_need_glibc_2_17_at_most(model, nsbswr_fmu, vehicle_fmu) -> None:
    elf = _elf(nsbswr_fmu if model == "NSbSWR" else vehicle_fmu, model)
    versions = glibc_needed(elf)
    assert versions, "no GLIBC version needs read: the check would pass on anything"
    assert max(versions) <= (2, 17), sorted(versions)
    assert libraries_needed(elf) <= {"libc.so.6", "libm.so.6"}, libraries_needed(elf)
