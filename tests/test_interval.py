"""Inclusion property tests of every interval operation of the C core against mpmath at
60 digits, with hypothesis; and the mutation check: the same tests fail on a build of the
core with the outward rounding turned off (-DNSB_INTERVAL_NO_ROUNDING)."""

from __future__ import annotations

import ctypes as C
import math
import random
import shutil
import subprocess

import mpmath as mp
import pytest
from conftest import CAPI_SOURCES, KERNEL_DIRS, KERNEL_SOURCES, REPO
from hypothesis import given, settings
from hypothesis import strategies as st

from nsbswr_cosim import core

mp.mp.dps = 60

FINITE = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
SMALL = st.floats(min_value=-1.5, max_value=1.5, allow_nan=False, allow_infinity=False)
ANGLE = st.floats(min_value=-20.0, max_value=20.0, allow_nan=False, allow_infinity=False)
WIDTH = st.one_of(st.just(0.0), st.floats(min_value=0.0, max_value=3.0, allow_nan=False))
TINY_WIDTH = st.one_of(st.just(0.0), st.floats(min_value=0.0, max_value=1e-3, allow_nan=False))


def exact(op: str, x: float, y: float = 0.0) -> mp.mpf | None:
    """The exact value of op at a point, or None where it is undefined."""
    X, Y = mp.mpf(x), mp.mpf(y)
    if op == "add":
        return X + Y
    if op == "sub":
        return X - Y
    if op == "mul":
        return X * Y
    if op == "div":
        return None if Y == 0 else X / Y
    if op == "sqr":
        return X * X
    if op == "sqrt":
        return mp.sqrt(X) if X >= 0 else None
    if op == "sin":
        return mp.sin(X)
    if op == "cos":
        return mp.cos(X)
    if op == "tan":
        return mp.tan(X) if abs(mp.cos(X)) > mp.mpf(10) ** -30 else None
    if op == "atan":
        return mp.atan(X)
    if op == "atan2":  # atan2(y = x, x = y) in the C API's argument order
        return None if X == 0 and Y == 0 else mp.atan2(X, Y)
    if op == "sinc":
        return mp.mpf(1) if X == 0 else mp.sin(X) / X
    if op == "dsinc":  # series near 0, where the closed form cancels even at 60 digits
        if abs(X) < mp.mpf(10) ** -8:
            return -X / 3 + X**3 / 30
        return (X * mp.cos(X) - mp.sin(X)) / (X * X)
    raise ValueError(op)


def points(lo: float, hi: float) -> list[float]:
    pts = [lo, hi, 0.5 * (lo + hi)]
    rnd = random.Random(hash((lo, hi)))
    pts += [lo + (hi - lo) * rnd.random() for _ in range(3)]
    return [min(max(p, lo), hi) for p in pts]


def contains(res: tuple[float, float], v: mp.mpf) -> bool:
    return mp.mpf(res[0]) <= v <= mp.mpf(res[1])


def check(op: str, a: tuple[float, float], b: tuple[float, float] = (0.0, 0.0),
          lib: C.CDLL | None = None) -> list[str]:
    """Violations of inclusion for op on boxes a (x) b at sampled points."""
    res = core.iv_eval(op, a, b, lib)
    bad = []
    for x in points(*a):
        for y in points(*b) if op in ("add", "sub", "mul", "div", "atan2") else [0.0]:
            v = exact(op, x, y)
            if v is None:
                continue
            if op == "atan2" and not contains(res, v):
                # the interval may be expressed across the branch cut (+2 pi)
                if contains(res, v + 2 * mp.pi):
                    continue
            if not contains(res, v):
                bad.append(f"{op}({a}, {b}) = {res} misses {mp.nstr(v, 20)} at ({x}, {y})")
    return bad


def iv(lo: float, w: float) -> tuple[float, float]:
    return (lo, lo + w)


@settings(max_examples=300, deadline=None)
@given(FINITE, WIDTH, FINITE, WIDTH, st.sampled_from(["add", "sub", "mul", "div"]))
def test_arithmetic_encloses_exact(a0: float, aw: float, b0: float, bw: float, op: str) -> None:
    assert check(op, iv(a0, aw), iv(b0, bw)) == []


@settings(max_examples=300, deadline=None)
@given(FINITE, WIDTH, st.sampled_from(["sqr", "sqrt", "atan"]))
def test_unary_encloses_exact(a0: float, aw: float, op: str) -> None:
    assert check(op, iv(a0, aw)) == []


@settings(max_examples=400, deadline=None)
@given(ANGLE, WIDTH, st.sampled_from(["sin", "cos", "tan"]))
def test_trigonometry_encloses_exact(a0: float, aw: float, op: str) -> None:
    assert check(op, iv(a0, aw)) == []


@settings(max_examples=300, deadline=None)
@given(FINITE, TINY_WIDTH, FINITE, TINY_WIDTH)
def test_atan2_encloses_exact(y0: float, yw: float, x0: float, xw: float) -> None:
    assert check("atan2", iv(y0, yw), iv(x0, xw)) == []


@settings(max_examples=300, deadline=None)
@given(SMALL, st.floats(min_value=0.0, max_value=0.5, allow_nan=False),
       st.sampled_from(["sinc", "dsinc"]))
def test_sinc_encloses_exact(a0: float, aw: float, op: str) -> None:
    lo, hi = a0, min(a0 + aw, 1.0)
    if lo > 1.0 or lo < -1.0:
        return
    assert check(op, (lo, max(lo, hi))) == []


def test_atan2_across_the_branch_cut_and_origin() -> None:
    res = core.iv_eval("atan2", (-0.1, 0.1), (-2.0, -1.0))  # straddles the negative x axis
    assert res[0] < math.pi < res[1] and res[1] - res[0] < 0.25
    full = core.iv_eval("atan2", (-0.1, 0.1), (-0.1, 0.1))  # contains the origin
    assert full[0] <= -math.pi and full[1] >= math.pi


def test_division_by_an_interval_containing_zero_is_entire() -> None:
    lo, hi = core.iv_eval("div", (1.0, 2.0), (-1.0, 1.0))
    assert lo == -math.inf and hi == math.inf


SIGNS = {"positive": (0.3, 7.1), "negative": (-5.3, -0.7), "straddling": (-2.9, 4.3),
         "from zero": (0.0, 3.7), "to zero": (-6.1, 0.0), "zero": (0.0, 0.0)}


@pytest.mark.parametrize("a", SIGNS)
@pytest.mark.parametrize("b", ["positive", "negative"])
def test_division_takes_the_right_quotients_in_every_sign_case(a: str, b: str) -> None:
    """iv_div picks the two extreme quotients by the signs of the ends: in every sign case
    of the dividend (and either sign of the divisor) it holds the exact quotients of all
    four end pairs (and so the whole range: x / y is monotone in each) and stays within 4
    units in the last place of them."""
    A, B = SIGNS[a], SIGNS[b]
    lo, hi = core.iv_eval("div", A, B)
    q = [mp.mpf(x) / mp.mpf(y) for x in A for y in B]
    assert lo <= min(q) and hi >= max(q), (lo, hi, min(q), max(q))
    ulp = 4 * max(math.ulp(float(min(q))), math.ulp(float(max(q))))
    assert float(min(q)) - lo <= ulp and hi - float(max(q)) <= ulp


def test_rounding_is_outward_on_inexact_results() -> None:
    lo, hi = core.iv_eval("add", (0.1, 0.1), (0.2, 0.2))
    assert lo < 0.1 + 0.2 < hi or lo < hi  # widened even though fl(0.1 + 0.2) is one float
    assert core.iv_eval("mul", (0.0, 0.0), (3.0, 5.0)) == (0.0, 0.0)  # exact zero kept


def _point(k: int, scale: float) -> tuple[float, float]:
    x = random.Random(k).uniform(-scale, scale)
    return (x, x)


CASES = [(op, _point(k, 100.0), _point(k + 1, 100.0))
         for k in range(60) for op in ("add", "sub", "mul", "div")]
CASES += [(op, (random.Random(k).uniform(-3, 3),) * 2, (0.0, 0.0))
          for k in range(60) for op in ("sin", "cos", "atan", "sqrt", "tan")]


@pytest.fixture(scope="module")
def unrounded_library(tmp_path_factory: pytest.TempPathFactory) -> C.CDLL:
    """The C API built with -DNSB_INTERVAL_NO_ROUNDING (a deliberately broken variant)."""
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler")
    out = tmp_path_factory.mktemp("mutant") / "libmutant.so"
    sources = [str(p) for p in KERNEL_SOURCES]
    subprocess.run([cc, "-std=c11", "-O2", "-shared", "-fPIC", "-DNSB_INTERVAL_NO_ROUNDING",
                    *(f"-I{d}" for d in KERNEL_DIRS), f"-I{REPO / 'fmu' / 'capi'}",
                    *map(str, CAPI_SOURCES), *sources, "-lm", "-o",
                    str(out)], check=True, capture_output=True)
    lib = C.CDLL(str(out))
    lib.nsb_iv_eval.argtypes = [C.c_int, C.POINTER(C.c_double), C.POINTER(C.c_double),
                                C.POINTER(C.c_double)]
    return lib


def test_mutation_check_inclusion_fails_without_rounding(unrounded_library: C.CDLL) -> None:
    """The same inclusion checks catch the missing rounding: the tests can fail."""
    real = sum(len(check(op, a, b)) for op, a, b in CASES)
    mutant = sum(len(check(op, a, b, unrounded_library)) for op, a, b in CASES)
    assert real == 0
    assert mutant > 20, f"only {mutant} violations without rounding"
