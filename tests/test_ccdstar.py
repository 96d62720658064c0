"""ccdstar: the path transform, its incremental repair, and the climb that follows it."""

from __future__ import annotations

import dataclasses
import heapq

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gridcover
import gridcover.generate as G
from gridcover import Grid
from gridcover.planners import ccdstar
from gridcover.sim import drive
from gridcover.trace import STEP_FLOW

INF = 1 << 60


def reference_transform(
    h: int, w: int, goal: int, a: int, radius: int, blocked: set[int]
) -> np.ndarray:
    """The path transform recomputed from scratch: plain Dijkstra over the unblocked cells,
    entering a cell costs UNIT + a * max(0, radius + 1 - d), d its Manhattan distance to
    the nearest blocked cell or off the grid."""
    od = np.zeros(h * w, np.int64)
    for i in range(h * w):
        r, c = divmod(i, w)
        d = min(r + 1, c + 1, h - r, w - c)
        for b in blocked:
            br, bc = divmod(b, w)
            d = min(d, abs(r - br) + abs(c - bc))
        od[i] = d

    def cost(i: int) -> int:
        return ccdstar.UNIT + a * max(0, radius + 1 - int(od[i]))

    pt = np.full(h * w, INF, np.int64)
    if goal in blocked:
        return pt
    pt[goal] = cost(goal)
    heap = [(int(pt[goal]), goal)]
    while heap:
        d, u = heapq.heappop(heap)
        if d > pt[u]:
            continue
        r, c = divmod(u, w)
        for rr, cc in ((r - 1, c), (r, c - 1), (r, c + 1), (r + 1, c)):
            if 0 <= rr < h and 0 <= cc < w:
                v = rr * w + cc
                if v in blocked:
                    continue
                nd = d + cost(v)
                if nd < pt[v]:
                    pt[v] = nd
                    heapq.heappush(heap, (nd, v))
    return pt


@settings(max_examples=150, deadline=None)
@given(
    h=st.integers(1, 9),
    w=st.integers(1, 11),
    a=st.integers(0, 150),
    radius=st.integers(1, 4),
    batch=st.integers(1, 6),
    data=st.data(),
)
def test_incremental_repair_equals_full_recompute(h, w, a, radius, batch, data):
    n = h * w
    goal = data.draw(st.integers(0, n - 1))
    cells = data.draw(st.lists(st.integers(0, n - 1), max_size=n))
    cells = [c for c in cells if c != goal]
    pt, _ = ccdstar.transform_after(h, w, goal, a, radius, np.array(cells, np.int64), batch)
    ref = reference_transform(h, w, goal, a, radius, set(cells))
    assert np.array_equal(pt, ref)


def test_repair_is_incremental():
    """One obstacle on a settled 64x64 transform touches far fewer cells than a recompute."""
    h = w = 64
    _, full = ccdstar.transform_after(h, w, 0, 20, 2, np.zeros(0, np.int64), 1)
    _, one = ccdstar.transform_after(h, w, 0, 20, 2, np.array([40 * w + 40], np.int64), 1)
    assert full == h * w
    assert one - full < h * w // 20


def _choices_follow_transform(grid: Grid, start: tuple[int, int], alpha: float) -> int:
    """Every rule move of the run goes to the free unvisited neighbour of highest PT (ties:
    up, left, right, down); returns how many rule moves were checked."""
    h, w = grid.shape
    r = gridcover.cover(grid, start=start, planner="ccdstar", alpha=alpha)
    assert r.status == "complete"
    flat = [int(p[0]) * w + int(p[1]) for p in r.path]
    a = ccdstar.alpha_units(alpha)
    # no obstacles in these fields: the transform never changes
    pt = reference_transform(h, w, flat[0], a, 2, set())
    seen = {flat[0]}
    checked = 0
    for k in range(1, len(flat)):
        cur, nxt = flat[k - 1], flat[k]
        if r.step_kinds[k] == STEP_FLOW:
            rr, cc = divmod(cur, w)
            options = [
                rr2 * w + cc2
                for rr2, cc2 in ((rr - 1, cc), (rr, cc - 1), (rr, cc + 1), (rr + 1, cc))
                if 0 <= rr2 < h and 0 <= cc2 < w and rr2 * w + cc2 not in seen
            ]
            best = max(options, key=lambda j: (pt[j], -options.index(j)))
            assert nxt == best, (k, cur, nxt, best)
            checked += 1
        seen.add(nxt)
    return checked


@pytest.mark.parametrize("alpha", [0.0, 0.2, 1.5])
def test_empty_field_climbs_the_transform(alpha):
    g = Grid(np.zeros((9, 13), np.uint8))
    assert _choices_follow_transform(g, (4, 6), alpha) > 60


def test_empty_field_from_a_corner_covers_far_cells_first():
    g = Grid(np.zeros((8, 8), np.uint8))
    r = gridcover.cover(g, start=(0, 0), planner="ccdstar")
    first = [tuple(map(int, p)) for p in r.path[:15]]
    # it heads for the far corner at once: the transform grows away from the goal
    assert (7, 7) in first
    assert r.metrics["visit_coverage"] == 1.0


def test_lazy_repair_gives_the_same_run_as_the_eager_one():
    """The focused stop (propagate only as far as the next choice needs) changes nothing."""
    for seed in range(6):
        g = G.random_field(30, 37, seed, density=0.3)
        truth = np.ascontiguousarray(g.cells).reshape(-1)
        h, w = g.shape
        start = int(np.flatnonzero(truth == 0)[0])
        for a, radius in ((20, 2), (0, 1), (300, 3)):
            runs = []
            for lazy in (True, False):
                kernel = dataclasses.replace(
                    ccdstar.KERNEL,
                    init=lambda h, w, s, p, lazy=lazy: ccdstar.KERNEL.init(h, w, s, p)._replace(
                        lazy=lazy
                    ),
                )
                raw = drive(kernel, truth, h, w, start, {"alpha": a / 100, "radius": radius}, -1)
                runs.append(raw.path.copy())
            assert np.array_equal(runs[0], runs[1]), (seed, a, radius)


def test_alpha_changes_the_path_and_runs_are_deterministic():
    g = G.rooms(40, 50, 3)
    paths = {}
    for alpha in (0.0, 0.2, 2.0):
        r1 = gridcover.cover(g, start=(0, 0), planner="ccdstar", alpha=alpha)
        r2 = gridcover.cover(g, start=(0, 0), planner="ccdstar", alpha=alpha)
        assert np.array_equal(r1.path, r2.path)
        assert r1.metrics["visit_coverage"] == 1.0
        paths[alpha] = r1.path
    assert not np.array_equal(paths[0.0], paths[2.0])


def test_budget_stops_the_run():
    g = G.random_field(20, 20, 1)
    r = gridcover.cover(g, start=(0, 0), planner="ccdstar", budget=25)
    assert r.status == "budget_exhausted" and r.metrics["moves"] == 25


def test_parameters_are_checked():
    with pytest.raises(gridcover.GridcoverError):
        gridcover.cover(Grid(np.zeros((3, 3), np.uint8)), planner="ccdstar", alpha=-1)
    with pytest.raises(gridcover.GridcoverError):
        gridcover.cover(Grid(np.zeros((3, 3), np.uint8)), planner="ccdstar", radius=0)
