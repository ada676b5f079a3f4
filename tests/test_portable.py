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

from nsbswr_cosim.binaries import fmu_path


def _elf(fmu: Path, model: str) -> ELFFile:
    """The FMU's Linux binary (FMI 2.0: binaries/linux64, FMI 3.0: binaries/x86_64-linux)."""
    with zipfile.ZipFile(fmu) as z:
        names = [n for n in z.namelist() if re.fullmatch(
            rf"binaries/(linux64|x86_64-linux)/{model}\.so", n)]
        assert len(names) == 1, z.namelist()
        return ELFFile(io.BytesIO(z.read(names[0])))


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


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("model", ["NSbSWR", "Vehicle"])
def test_binaries_need_glibc_2_17_at_most(model, fmi) -> None:
    elf = _elf(fmu_path(model, fmi), model)
    versions = glibc_needed(elf)
    assert versions, "no GLIBC version needs read: the check would pass on anything"
    assert max(versions) <= (2, 17), sorted(versions)
    assert libraries_needed(elf) <= {"libc.so.6", "libm.so.6"}, libraries_needed(elf)
