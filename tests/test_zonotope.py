"""Order reduction of the enhanced mode's zonotopes (fmu/src/numerics/zonotope.c): the reduced
zonotope must contain the original (checked by support functions, h(d) = c.d + sum |g.d|,
in many directions: for convex sets containment is domination of h in every direction),
and on generators that drift slowly in direction (what the noise of neighbouring samples
becomes) merging beats Girard's boxing."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nsbswr_cosim import core

DIRS = np.vstack([np.eye(3), -np.eye(3),
                  np.random.default_rng(3).normal(size=(2000, 3))])


def support(c: np.ndarray, g: np.ndarray, d: np.ndarray) -> np.ndarray:
    return d @ c + np.abs(d @ g.T).sum(axis=1)


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(5, 78), st.integers(4, 30),
       st.sampled_from([1e-3, 1.0, 1e3]))
def test_reduced_zonotope_contains_the_original(seed: int, m: int, max_gen: int,
                                                scale: float) -> None:
    rng = np.random.default_rng(seed)
    c = rng.normal(size=3) * scale
    g = rng.normal(size=(m, 3)) * scale * rng.choice([1e-6, 1e-2, 1.0], size=(m, 1))
    if seed % 3 == 0:  # nearly parallel families, the case merging is made for
        base = rng.normal(size=(4, 3))
        g = base[rng.integers(0, 4, m)] * rng.uniform(0.5, 2, (m, 1)) + 1e-3 * g
    r = core.zono_reduce(c, g, max_gen)
    assert len(r) <= max(max_gen, m if m <= max_gen else 0) and len(r) <= max(m, max_gen)
    hz, hr = support(c, g, DIRS), support(c, r, DIRS)
    tol = 1e-12 * (np.abs(c).sum() + np.abs(g).sum())
    assert np.all(hr >= hz - tol)


def test_reduction_takes_as_many_generators_as_a_step_holds() -> None:
    """The C API reduces up to the zonotope's room (NSB_MAX_GEN + 14 = 78 generators: the
    kept ones and one step's fresh ones) and refuses more with a range error."""
    g = np.random.default_rng(9).normal(size=(79, 3))
    r = core.zono_reduce((0.0, 0.0, 0.0), g[:78], 20)
    assert len(r) <= 20
    assert np.all(support(np.zeros(3), r, DIRS) >= support(np.zeros(3), g[:78], DIRS) - 1e-9)
    with pytest.raises(core.CoreError, match="out of range"):
        core.zono_reduce((0.0, 0.0, 0.0), g, 20)


def girard(g: np.ndarray, max_gen: int) -> np.ndarray:
    """Independent oracle: Girard's reduction (box the smallest |g|_1 - |g|_inf)."""
    score = np.abs(g).sum(axis=1) - np.abs(g).max(axis=1)
    keep = np.argsort(-score)[: max_gen - 3]
    rest = np.delete(g, keep, axis=0)
    return np.vstack([g[keep], np.diag(np.abs(rest).sum(axis=0))])


def test_merging_drifting_generators_is_tighter_than_boxing() -> None:
    """Forty generators turning slowly (0.3 to 0.8 rad) reduced to ten: the axis hull is the
    same either way (boxing keeps each axis' sum), but across the generators' mean direction
    boxing inflates the set and merging much less; so after the next rotation of the set
    (the next samples' maps) merging is the tighter."""
    ang = np.linspace(0.3, 0.8, 40)
    g = np.column_stack([np.cos(ang), np.sin(ang), 0.01 * np.ones_like(ang)]) * 0.01
    c = np.zeros(3)
    ours, box = core.zono_reduce(c, g, 10), girard(g, 10)
    across = np.array([[-np.sin(0.55), np.cos(0.55), 0.0]])
    exact = support(c, g, across)[0]
    assert support(c, ours, across)[0] - exact < 0.5 * (support(c, box, across)[0] - exact)
    assert support(c, ours, DIRS).mean() < support(c, box, DIRS).mean()
    assert np.all(support(c, ours, DIRS) >= support(c, g, DIRS) - 1e-15)
