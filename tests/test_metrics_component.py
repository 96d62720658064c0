"""The start's component read off a path (metrics._closed_component) equals the labelling.

The metrics prove the start's free component from the path's own cross footprint when they
can (a path of 4-steps over free cells whose footprint is closed), and label the grid
otherwise. Either way the flags and the size must be the labelling's.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import gridcover
import gridcover.generate as G
from gridcover import metrics as M


def _flags(truth: np.ndarray, path: np.ndarray) -> np.ndarray:
    h, w = truth.shape
    fl = np.zeros(h * w, np.uint8)
    M._path_pass(path, h, w, fl)
    return fl


def _both(truth: np.ndarray, start: int, path: np.ndarray) -> tuple[int, int, bool]:
    """(closed's answer, the labelling's size) and whether the flags agree when closed answers."""
    h, w = truth.shape
    t = np.ascontiguousarray(truth).reshape(-1)
    f1 = _flags(truth, path)
    f2 = f1.copy()
    a = M._closed_component(t, h, w, start, path, f1)
    b = M._component(t, h, w, start, f2)
    if a < 0:
        return a, b, bool((f1 == _flags(truth, path)).all())  # nothing flagged
    return a, b, bool((f1 == f2).all())


def _flat(r: gridcover.CoverageResult, w: int) -> np.ndarray:
    p = np.asarray(r.path)
    return (p[:, 0] * w + p[:, 1]).astype(np.int32)


def test_every_complete_cross_run_is_proved_from_its_path() -> None:
    for g in (G.random_field(40, 50, 1), G.maze(31, 31, 2), G.rooms(45, 40, 3), G.open_field(7, 9)):
        for planner in ("tracc", "tracc-plus", "bsa"):
            r = gridcover.cover(g, start=g.default_start(), planner=planner)
            assert r.status == "complete"
            s = g.default_start()
            a, b, same = _both(g.cells, s[0] * g.width + s[1], _flat(r, g.width))
            assert a == b and a > 0 and same


def test_a_cut_run_or_a_path_that_does_not_start_at_the_start_is_labelled() -> None:
    g = G.random_field(40, 50, 4)
    s = g.default_start()
    r = gridcover.cover(g, start=s, planner="tracc-plus", budget=200)
    a, b, same = _both(g.cells, s[0] * g.width + s[1], _flat(r, g.width))
    assert a == -1 and b > 0 and same
    full = _flat(gridcover.cover(g, start=s, planner="tracc-plus"), g.width)
    other = int(np.flatnonzero(g.cells.reshape(-1) == 0)[-1])
    a, b, same = _both(g.cells, other, full)
    assert a == -1 and same


def test_a_path_through_an_obstacle_is_labelled() -> None:
    truth = np.zeros((3, 5), np.uint8)
    truth[1, :] = 1  # a wall across: the rows above and below are two components
    path = np.array([0, 1, 2, 3, 4, 9, 14, 13, 12, 11, 10], np.int32)  # through the wall
    a, b, same = _both(truth, 0, path)
    assert a == -1 and b == 5 and same


@settings(max_examples=150, deadline=None)
@given(
    st.integers(2, 14),
    st.integers(2, 14),
    st.floats(0.0, 0.5),
    st.integers(0, 2**31 - 1),
    st.integers(0, 400),
)
def test_random_walks_agree_with_the_labelling(
    h: int, w: int, dens: float, seed: int, n: int
) -> None:
    """A random walk of 4-steps over free cells (possibly covering all, possibly not)."""
    rng = np.random.default_rng(seed)
    truth = (rng.random((h, w)) < dens).astype(np.uint8)
    truth[0, 0] = 0
    cur = 0
    path = [cur]
    for _ in range(n):
        r, c = divmod(cur, w)
        nb = [(r + dr) * w + c + dc for dr, dc in ((-1, 0), (0, -1), (0, 1), (1, 0))
              if 0 <= r + dr < h and 0 <= c + dc < w and truth[r + dr, c + dc] == 0]  # fmt: skip
        if not nb:
            break
        cur = int(nb[rng.integers(len(nb))])
        path.append(cur)
    a, b, same = _both(truth, 0, np.asarray(path, np.int32))
    assert same
    assert a in (-1, b)
