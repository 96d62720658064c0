"""TRACC+'s far links: the frontier cell nearest as the crow flies, and an A* to it.

The two searches of ``planners/_search/far.py`` against brute force on random knowledge,
and the planner that uses them on fields big enough for far links: complete, verified,
deterministic, and the same as before on small fields (where it never takes one).
"""

from __future__ import annotations

import itertools
from collections import deque

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gridcover
import gridcover.generate as G
from gridcover import knowledge as K
from gridcover.planners import tracc_plus
from gridcover.planners._search.far import far_frontier_path, nearest_frontier_manhattan
from gridcover.planners._search.scratch import new_scratch


def _know(h: int, w: int, seed: int, p_free: float, p_unknown: float) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = rng.random(h * w)
    know = np.full(h * w, K.OBSTACLE, np.uint8)
    know[x < p_free] = K.FREE
    know[(x >= p_free) & (x < p_free + p_unknown)] = K.UNKNOWN
    return know


def _frontier(know: np.ndarray, h: int, w: int) -> list[int]:
    out = []
    for i in range(h * w):
        if know[i] != K.UNKNOWN:
            continue
        r, c = divmod(i, w)
        nb = [(r - 1, c), (r, c - 1), (r, c + 1), (r + 1, c)]
        if any(0 <= a < h and 0 <= b < w and know[a * w + b] == K.FREE for a, b in nb):
            out.append(i)
    return out


def _bfs(know: np.ndarray, h: int, w: int, src: int, goal: int) -> int | None:
    """Moves from src to goal through known-free cells (goal itself unknown)."""
    dist = {src: 0}
    q = deque([src])
    while q:
        i = q.popleft()
        r, c = divmod(i, w)
        for a, b in ((r - 1, c), (r, c - 1), (r, c + 1), (r + 1, c)):
            if not (0 <= a < h and 0 <= b < w):
                continue
            j = a * w + b
            if j == goal:
                return dist[i] + 1
            if j not in dist and know[j] == K.FREE:
                dist[j] = dist[i] + 1
                q.append(j)
    return None


@settings(max_examples=120, deadline=None)
@given(st.integers(1, 24), st.integers(1, 24), st.integers(0, 2**31 - 1), st.floats(0.1, 0.8))
def test_the_ring_search_finds_the_manhattan_nearest_frontier_cell(h, w, seed, p_free):
    know = _know(h, w, seed, p_free, (1 - p_free) / 2)
    free = np.flatnonzero(know == K.FREE)
    if len(free) == 0:
        return
    src = int(free[seed % len(free)])
    sr, sc = divmod(src, w)
    got, rho, looked, unknown = nearest_frontier_manhattan(know, h, w, src, 1, h + w)
    cands = sorted((abs(i // w - sr) + abs(i % w - sc), i) for i in _frontier(know, h, w))
    if not cands:
        assert got == -1
        rho = h + w  # every ring was looked at
    else:
        assert (rho, got) == cands[0]
    # it looked at the rings up to rho, the found cell's part of the last one included
    ring = [(i // w, i % w) for i in range(h * w) if 1 <= abs(i // w - sr) + abs(i % w - sc) <= rho]
    assert looked <= len(ring)
    assert unknown <= looked
    inner = [(r, c) for r, c in ring if abs(r - sr) + abs(c - sc) < rho]
    assert looked >= len(inner)
    assert unknown >= sum(know[r * w + c] == K.UNKNOWN for r, c in inner)


@settings(max_examples=120, deadline=None)
@given(st.integers(2, 24), st.integers(2, 24), st.integers(0, 2**31 - 1), st.floats(0.4, 0.9))
def test_the_a_star_finds_a_shortest_known_free_way_or_says_it_is_too_long(h, w, seed, p_free):
    know = _know(h, w, seed, p_free, (1 - p_free) / 2)
    free = np.flatnonzero(know == K.FREE)
    front = _frontier(know, h, w)
    if len(free) == 0 or not front:
        return
    src = int(free[seed % len(free)])
    goal = front[seed % len(front)]
    lab, queue, ctr = new_scratch(h * w)
    m = far_frontier_path(know, h, w, src, goal, lab, queue, ctr, 5, 4)
    d = _bfs(know, h, w, src, goal)
    manh = abs(goal // w - src // w) + abs(goal % w - src % w)
    cap = manh * 5 // 4 + 4
    if d is None or d > cap:
        assert m == -1
        return
    assert m == d
    path = [src, *queue[:m].tolist()]
    assert path[-1] == goal
    assert all(know[i] == K.FREE for i in path[:-1])
    for a, b in itertools.pairwise(path):
        assert abs(a // w - b // w) + abs(a % w - b % w) == 1


@pytest.mark.parametrize(("depth", "found"), [(1, True), (2, True), (3, False)])
def test_the_way_may_be_5_4_of_the_distance_plus_4_and_no_longer(depth, found):
    """A wall of ``depth`` cells between the agent (0, 0) and the goal (0, 2): the way is
    2 + 2 * depth moves against a Manhattan distance of 2 (the cap: 2 * 5 // 4 + 4 = 6)."""
    h, w = 5, 3
    know = np.full(h * w, K.FREE, np.uint8)
    know[2] = K.UNKNOWN
    for r in range(depth):
        know[r * w + 1] = K.OBSTACLE
    lab, queue, ctr = new_scratch(h * w)
    m = far_frontier_path(know, h, w, 0, 2, lab, queue, ctr, 5, 4)
    assert m == (2 + 2 * depth if found else -1)


@pytest.mark.parametrize(
    "grid",
    [G.random_field(300, 320, 1), G.rooms(300, 300, 2), G.random_field(260, 260, 3, density=0.1)],
    ids=["random", "rooms", "random10"],
)
def test_big_fields_take_far_links_and_stay_complete_and_verified(grid):
    s = grid.default_start()
    r = gridcover.cover(grid, start=s, planner="tracc-plus")
    assert r.stats["far_links"] > 0
    assert r.status == "complete"
    v = gridcover.verify(grid, r)
    assert v.ok, v.reasons
    again = gridcover.cover(grid, start=s, planner="tracc-plus")
    assert np.array_equal(again.path, r.path)
    cut = gridcover.cover(grid, start=s, planner="tracc-plus", budget=r.metrics["moves"] // 2)
    assert np.array_equal(cut.path, r.path[: len(cut.path)])


def test_motion_8_takes_far_links_too():
    grid = G.random_field(300, 300, 4)
    r = gridcover.cover(grid, start=grid.default_start(), planner="tracc-plus", motion=8)
    assert r.stats["far_links"] > 0 and r.status == "complete"
    assert gridcover.verify(grid, r).ok


def test_small_fields_and_wide_sensors_take_none():
    small = G.random_field(200, 300, 5)  # 60,000 cells: under FAR_FIELD
    assert small.size < tracc_plus.FAR_FIELD
    assert gridcover.cover(small, planner="tracc-plus").stats["far_links"] == 0
    big = G.random_field(300, 300, 6)
    assert gridcover.cover(big, planner="tracc-plus", sensor="disc:2").stats["far_links"] == 0
    assert gridcover.cover(big, planner="tracc-plus", enclosure=2).stats["far_links"] == 0


def test_far_links_stop_where_walls_make_them_a_poor_guess():
    """A maze: the nearest cell as the crow flies is nearly always behind a wall, so after
    the trial far links the run goes back to the exact search alone."""
    grid = G.maze(301, 301, 7)
    r = gridcover.cover(grid, start=grid.default_start(), planner="tracc-plus")
    assert r.stats["far_links"] == tracc_plus.FAR_TRIAL
    assert 3 * r.stats["far_exact"] > 2 * r.stats["far_links"]
    assert r.status == "complete" and gridcover.verify(grid, r).ok


@pytest.mark.parametrize(("beyond", "exact"), [(K.OBSTACLE, 0), (K.UNKNOWN, 1)])
def test_rings_go_on_only_where_the_map_around_is_explored(beyond, exact):
    """A known-free room walled in, and a corridor from it to the one frontier cell, 151
    moves east. Beyond the walls the map is either known obstacle (explored: the rings go on
    and find it) or unknown rock (the rings stop after FAR_RING, and the exact search
    decides). Either way the link goes to that cell along the corridor."""
    h, w = 300, 400
    know = np.full((h, w), beyond, np.uint8)
    know[140:161, 140:161] = K.OBSTACLE
    know[141:160, 141:160] = K.FREE  # the room
    know[149:152, 160:302] = K.OBSTACLE
    know[150, 141:301] = K.FREE  # the corridor
    know[150, 301] = K.UNKNOWN  # the frontier cell
    know = know.reshape(-1)
    cur = 150 * w + 150
    s = tracc_plus._init(h, w, cur, {})
    goal, m = tracc_plus._far_link(know, h, w, cur, s)
    assert (goal, m) == (150 * w + 301, 151)
    assert s.ctl[8] == exact
