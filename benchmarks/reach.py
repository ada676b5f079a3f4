"""Speed of the reachability monitor, side by side in one run:

* paper mode (Algorithm 2) in C,
* enhanced mode (mean-value zonotope, the default) in C,
* a pure-Python interval implementation of the paper mode (the baseline a user of
  INTLAB-style tools would write: an interval class with outward rounding by nextafter,
  the law evaluated on boxes, Picard a priori box, Taylor order 2),

on the Section 3.2 segment (V_T = 1 m/s; each mode until its analysis stops), on the
twelve segments of two_bends (Table 3 bounds) and on 200 random segments, with the
enhanced mode's set split into pieces (the default) and in one piece. Prints time per
step, per segment and the ratios. Targets (issue): enhanced <= 10 us per step and a
750-step segment <= 10 ms.
Usage: ``python benchmarks/reach.py [--repeat N]`` after ``pip install .``.
"""

from __future__ import annotations

import argparse
import math
import platform
from pathlib import Path

from _timing import best_with_result

from nsbswr_cosim import core, loader, scenario
from nsbswr_cosim.sweep import random_segments, scenario_segments

REPO = Path(__file__).resolve().parent.parent
DEG = math.pi / 180.0
STEP_ROW = "1 piece, first 500 steps (no guard step)"
G = core.CGains(0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05, 0)


# ---------------------------------------------------------------- pure-Python baseline
class Iv:
    """A closed interval with outward rounding (one nextafter per bound)."""

    __slots__ = ("lo", "hi")

    def __init__(self, lo: float, hi: float | None = None):
        self.lo, self.hi = lo, lo if hi is None else hi

    @staticmethod
    def out(lo: float, hi: float) -> Iv:
        return Iv(math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf))

    def __add__(self, o):
        o = o if isinstance(o, Iv) else Iv(o)
        return Iv.out(self.lo + o.lo, self.hi + o.hi)

    __radd__ = __add__

    def __sub__(self, o):
        o = o if isinstance(o, Iv) else Iv(o)
        return Iv.out(self.lo - o.hi, self.hi - o.lo)

    def __rsub__(self, o):
        return Iv(o) - self

    def __neg__(self):
        return Iv(-self.hi, -self.lo)

    def __mul__(self, o):
        o = o if isinstance(o, Iv) else Iv(o)
        p = (self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi)
        return Iv.out(min(p), max(p))

    __rmul__ = __mul__

    def __truediv__(self, o):
        o = o if isinstance(o, Iv) else Iv(o)
        if o.lo <= 0.0 <= o.hi:
            return Iv(-math.inf, math.inf)
        p = (self.lo / o.lo, self.lo / o.hi, self.hi / o.lo, self.hi / o.hi)
        return Iv.out(min(p), max(p))

    def sqr(self):
        a, b = self.lo * self.lo, self.hi * self.hi
        if self.lo <= 0.0 <= self.hi:
            return Iv(0.0, math.nextafter(max(a, b), math.inf))
        return Iv.out(min(a, b), max(a, b))

    def width(self):
        return self.hi - self.lo


def _mono(f, a: Iv) -> Iv:
    return Iv.out(f(a.lo), f(a.hi))


def isin(a: Iv) -> Iv:
    lo, hi = min(math.sin(a.lo), math.sin(a.hi)), max(math.sin(a.lo), math.sin(a.hi))
    k = math.ceil((a.lo - math.pi / 2) / (2 * math.pi))
    if math.pi / 2 + 2 * k * math.pi <= a.hi:
        hi = 1.0
    k = math.ceil((a.lo + math.pi / 2) / (2 * math.pi))
    if -math.pi / 2 + 2 * k * math.pi <= a.hi:
        lo = -1.0
    return Iv.out(lo, hi)


def icos(a: Iv) -> Iv:
    return isin(a + math.pi / 2)


def iclip(a: Iv, lo: float, hi: float) -> Iv:
    return Iv(min(max(a.lo, lo), hi), min(max(a.hi, lo), hi))


def law(box: list[Iv], t: tuple[float, ...], lim: core.CLimits) -> tuple[Iv, Iv]:
    """Eqs. 5-8 on a box (natural extension, the textbook form of the formulas)."""
    x, y, th = box
    xt, yt, tt, vt = t
    dx, dy = xt - x, yt - y
    d = (dx.sqr() + dy.sqr())
    d = Iv(math.sqrt(max(d.lo, 0.0)), math.sqrt(d.hi))
    cth, sth = icos(th), isin(th)
    evt_c = (math.cos(tt) * dx + math.sin(tt) * dy) / d  # cos e_VT
    evt_s = (math.sin(tt) * dx - math.cos(tt) * dy) / d  # sin e_VT
    eth = tt - th
    s, co = isin(eth), icos(eth)
    e_y = cth * dy - sth * dx
    gs = s / (s.sqr() + 0.05**2)
    c_c = (0.19 * s / co + (0.1 * e_y - 1.8 * d * evt_s * co) / (60.0 * co)
           + 0.01 * evt_s.sqr() * gs / co)
    B = (0.1 * d * evt_c + 60.0 * 0.19 * s.sqr() + 60.0 * 0.01 * evt_s.sqr() * (s * gs)) / co
    V = iclip(vt * co + 0.4 * B, 0.0, lim.V_max)
    cmax = math.tan(lim.gamma_max) / lim.l_b
    return V, lim.l_b * iclip(c_c, -cmax, cmax)  # V and tan(gamma)


def paper_step(box: list[Iv], t, lim, w, h=0.02) -> list[Iv]:
    V, tg = law(box, t, lim)
    om = V * tg / lim.l_b + Iv(-w[2], w[2])
    W1, W2 = Iv(-w[0], w[0]), Iv(-w[1], w[1])

    def f(b):
        return [V * icos(b[2]) + W1, V * isin(b[2]) + W2, om]

    T = Iv(0.0, h)
    fb = f(box)
    xh = [box[i] + T * fb[i] for i in range(3)]
    for _ in range(30):
        fh = f(xh)
        xn = [box[i] + T * fh[i] for i in range(3)]
        if all(xh[i].lo <= xn[i].lo and xn[i].hi <= xh[i].hi for i in range(3)):
            break
        xh = [Iv(min(a.lo, b.lo) - 0.05 * a.width(), max(a.hi, b.hi) + 0.05 * a.width())
              for a, b in zip(xh, xn)]
    fr = f(xh)
    # order 2: x + h f(x) + h^2 f2(x^), f2_x = -V om sin(th)/2, f2_y = V om cos(th)/2
    return [box[0] + h * fb[0] + (h * h) * (-0.5) * V * om * isin(xh[2]),
            box[1] + h * fb[1] + (h * h) * 0.5 * V * om * icos(xh[2]),
            box[2] + h * fr[2]]


def python_paper(x0, t, lim, w, steps: int) -> int:
    box = [Iv(*x0[i]) for i in range(3)]
    for k in range(steps):
        box = paper_step(box, t, lim, w)
        if box[2].width() > math.pi / 2 or not all(math.isfinite(b.lo + b.hi) for b in box):
            return k
    return steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    lim32 = core.CLimits(2.5, 20 * DEG, 3.0)
    t32 = core.CWaypoint(18.0, 3.0, 15 * DEG, 1.0, 0.0, 1.0, 15 * DEG)
    half = (0.05, 0.05, 0.5 * DEG)
    x0 = [[-h, h] for h in half]
    rows = []
    for mode in ("paper", "enhanced"):
        spec = core.reach_spec(G, lim32, mode=mode, w_bound=half, horizon=750)
        r, t = best_with_result(lambda spec=spec: core.reach(spec, t32, x0), args.repeat)
        rows.append((f"C {mode}" + (f" ({scenario.DEFAULT_GENERATORS} generators, up to "
                                    f"{scenario.DEFAULT_PIECES} pieces, default)"
                                    if mode == "enhanced" else ""), r.steps, t, r.status))
    for name, kw in (("1 piece", dict(pieces=1)), ("20 generators, 1 piece",
                                                   dict(generators=20, pieces=1)),
                     (STEP_ROW, dict(pieces=1, horizon=500))):
        kw = {"horizon": 750, **kw}
        spec = core.reach_spec(G, lim32, mode="enhanced", w_bound=half, **kw)
        r, t = best_with_result(lambda spec=spec: core.reach(spec, t32, x0), args.repeat)
        rows.append((f"C enhanced, {name}", r.steps, t, r.status))
    n_py, t_py = best_with_result(
        lambda: python_paper(x0, (18.0, 3.0, 15 * DEG, 1.0), lim32, half, 750),
        max(1, args.repeat // 2))
    rows.append(("Python paper (baseline)", n_py, t_py, "-"))

    scn = loader.load(str(REPO / "sumo_nets" / "two_bends"))
    lim = core.limits_struct(scn.vehicle)
    segs = [(c.target, c.box, c.w) for c in scenario_segments(scn)]
    tb = {}
    for name, mode, pieces in (("paper", "paper", 1), ("enhanced (default)", "enhanced",
                                                      scenario.DEFAULT_PIECES),
                               ("enhanced, 1 piece", "enhanced", 1)):
        def all_segments(mode=mode, pieces=pieces):
            out = []
            for t, box, u in segs:
                out.append(core.reach(core.reach_spec(G, lim, mode=mode, w_bound=u, horizon=400,
                                                      pieces=pieces), t, box))
            return out
        rs, t = best_with_result(all_segments, args.repeat)
        tb[name] = (sum(r.steps for r in rs), t, sum(r.verified for r in rs))

    rand = random_segments()
    rnd = {}
    for pieces in (scenario.DEFAULT_PIECES, 1):
        def all_random(pieces=pieces):
            return [core.reach(core.reach_spec(G, c.limits, w_bound=c.w, horizon=400,
                                               pieces=pieces), c.target, c.box) for c in rand]
        rs, t = best_with_result(all_random, max(1, args.repeat // 3))
        rnd[pieces] = (sum(r.steps for r in rs), t, sum(r.verified for r in rs))

    print(f"Reachability speed; {platform.machine()}, Python {platform.python_version()}, "
          f"best of {args.repeat}")
    print("\nSection 3.2 segment (each mode until it stops):")
    print("| implementation | steps | per segment [ms] | per step [us] | status | "
          "per step vs C enhanced |")
    print("|---|---:|---:|---:|---|---:|")
    enh = rows[1][2] / rows[1][1]
    step = next(t / n for name, n, t, _ in rows if name.endswith(STEP_ROW))
    for name, n, t, st in rows:
        print(f"| {name} | {n} | {t * 1e3:.2f} | {t / n * 1e6:.1f} | {st} | "
              f"{t / n / enh:.2f}x |")
    print(f"\nenhanced step (one piece, no guard step): {step * 1e6:.1f} us (target 10 us); a "
          f"750-step segment at this rate {step * 750 * 1e3:.1f} ms (target 10 ms). The "
          "segment's guard steps (from ~545, where the set holds the target: 3 x 3 cells "
          "times up to 4 heading slices each) cost more per step")
    print("\ntwo_bends, 12 segments with the Table 3 bounds:")
    print("| mode | steps | total [ms] | per step [us] | verified |")
    print("|---|---:|---:|---:|---:|")
    for mode, (n, t, v) in tb.items():
        print(f"| C {mode} | {n} | {t * 1e3:.2f} | {t / n * 1e6:.1f} | {v}/12 |")
    print(f"\n{len(rand)} random segments (random_segments()), enhanced mode:")
    print("| pieces | steps | total [ms] | per step [us] | verified |")
    print("|---|---:|---:|---:|---:|")
    for pieces, (n, t, v) in rnd.items():
        print(f"| {pieces} | {n} | {t * 1e3:.1f} | {t / n * 1e6:.1f} | {v}/{len(rand)} |")


if __name__ == "__main__":
    main()
