"""The compiled searches: A* gives exactly the plain BFS's paths, and failures mark regions."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from gridcover import knowledge as K
from gridcover.planners._search.nearest import nearest_path
from gridcover.planners._search.point import bfs_path, shortest_path, shortest_path_within
from gridcover.planners._search.scratch import new_scratch


@st.composite
def knowledge(draw):
    h = draw(st.integers(1, 16))
    w = draw(st.integers(1, 16))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    p = draw(st.sampled_from([0.0, 0.2, 0.35, 0.5]))
    know = rng.choice(
        np.array([K.UNKNOWN, K.FREE, K.OBSTACLE, K.OUTSIDE], np.uint8),
        size=h * w,
        p=[0.4 * (1 - p), 0.6 * (1 - p), p * 0.8, p * 0.2],
    )
    src = draw(st.integers(0, h * w - 1))
    dst = draw(st.integers(0, h * w - 1))
    know[src] = K.FREE
    return know, h, w, src, dst


@settings(max_examples=400, deadline=None)
@given(knowledge())
def test_astar_equals_bfs(case):
    know, h, w, src, dst = case
    lab1, q1, c1 = new_scratch(h * w)
    lab2, q2, c2 = new_scratch(h * w)
    # reuse the scratch for two searches to exercise stale labels
    if know[dst] == K.FREE:
        shortest_path(know, h, w, dst, src, lab1, q1, c1)
    m1 = shortest_path(know, h, w, src, dst, lab1, q1, c1)
    m2 = bfs_path(know, h, w, src, dst, lab2, q2, c2)
    if m1 > 0:
        assert m1 == m2
        assert np.array_equal(q1[:m1], q2[:m2])
    elif m1 < 0:
        assert m2 < 0
        assert set(q1[:-m1].tolist()) == set(q2[:-m2].tolist())
    else:
        assert m2 == 0


@settings(max_examples=400, deadline=None)
@given(knowledge(), st.integers(0, 40))
def test_a_limited_search_gives_every_path_within_its_limit_and_proves_the_rest_longer(case, limit):
    know, h, w, src, dst = case
    lab1, q1, c1 = new_scratch(h * w)
    lab2, q2, c2 = new_scratch(h * w)
    m_full = shortest_path(know, h, w, src, dst, lab1, q1, c1)
    m = shortest_path_within(know, h, w, src, dst, lab2, q2, c2, limit)
    if m_full == 0:
        assert m == 0
    elif 0 < m_full <= limit:  # a path it takes: the same one
        assert m == m_full
        assert np.array_equal(q1[:m], q2[:m])
    elif m_full > limit:  # longer than it takes: said so, or (if short-cased) the path
        assert m == limit + 1 or m == m_full
    else:  # unreachable: proved so, or proved longer than the limit
        assert m == limit + 1 or (m < 0 and set(q1[:-m_full].tolist()) == set(q2[:-m].tolist()))


def _frontier_index(know, h, w):
    from gridcover.planners._search.frontier import frontier_add, frontier_new

    head, nxt, cell, meta = frontier_new(h, w, h * w)
    k2 = know.reshape(h, w)
    free = k2 == K.FREE
    nb = np.zeros_like(free)
    nb[1:] |= free[:-1]
    nb[:-1] |= free[1:]
    nb[:, 1:] |= free[:, :-1]
    nb[:, :-1] |= free[:, 1:]
    for i in np.flatnonzero((k2 == K.UNKNOWN) & nb):
        frontier_add(head, nxt, cell, meta, w, int(i))
    return head, nxt, cell, meta


@settings(max_examples=60, deadline=None)
@given(
    st.integers(20, 90),
    st.integers(20, 90),
    st.integers(0, 2**32 - 1),
    st.sampled_from([0.005, 0.02, 0.1]),
)
def test_frontier_astar_equals_bfs_with_a_reused_scratch(h, w, seed, p_unknown):
    """Many searches on one scratch (stale labels), grids wider than an index bucket."""
    from gridcover.planners._search.frontier import nearest_frontier_path

    rng = np.random.default_rng(seed)
    know = rng.choice(np.array([K.FREE, K.OBSTACLE], np.uint8), size=h * w, p=[0.78, 0.22])
    know[rng.random(h * w) < p_unknown] = K.UNKNOWN
    head, nxt, cell, meta = _frontier_index(know, h, w)
    lab, queue, ctr = new_scratch(h * w)
    goals = np.empty(64, np.int32)
    frees = np.flatnonzero(know == K.FREE)
    for src in rng.choice(frees, size=min(25, len(frees)), replace=False):
        g1, m1 = nearest_frontier_path(
            know, h, w, int(src), head, nxt, cell, meta, goals, lab, queue, ctr
        )
        plan1 = queue[:m1].copy()
        lab2, q2, c2 = new_scratch(h * w)
        g2, m2 = nearest_path(know, None, h, w, int(src), lab2, q2, c2)
        assert (g1, m1) == (g2, m2)
        assert np.array_equal(plan1, q2[:m2])


def _reference_nearest(know, visited, h, w, src):
    """A plain-Python BFS for the nearest goal and the lexicographically smallest shortest
    path to it (by cell id), written from the docstring of ``nearest_path``."""
    from collections import deque

    def goal(j):
        if visited is None:
            return know[j] == K.UNKNOWN
        return know[j] == K.FREE and visited[j] == 0

    def through(j):
        return know[j] == K.FREE and (visited is None or visited[j] == 1)

    def nbrs(i):
        r, c = divmod(i, w)
        for dr, dc in ((-1, 0), (0, -1), (0, 1), (1, 0)):
            if 0 <= r + dr < h and 0 <= c + dc < w:
                yield (r + dr) * w + c + dc

    dist = {src: 0}
    q = deque([src])
    best = None
    while q:
        i = q.popleft()
        if best is not None and dist[i] + 1 > dist[best]:
            break
        for j in nbrs(i):
            if j in dist:
                continue
            if goal(j):
                dist[j] = dist[i] + 1
                if best is None or (dist[j], j) < (dist[best], best):
                    best = j
            elif through(j):
                dist[j] = dist[i] + 1
                q.append(j)
    if best is None:
        return -1, []
    # the lexicographically smallest shortest path: greedy by id over cells on a shortest path
    frontier = [best]
    on = {best}
    while frontier:
        nxt = []
        for i in frontier:
            for j in nbrs(i):
                if dist.get(j) == dist[i] - 1 and j not in on and (j == src or through(j)):
                    on.add(j)
                    nxt.append(j)
        frontier = nxt
    path, cur = [], src
    for s in range(1, dist[best] + 1):
        cur = min(j for j in nbrs(cur) if j in on and dist.get(j) == s)
        path.append(cur)
    return best, path


@settings(max_examples=300, deadline=None)
@given(knowledge(), st.booleans())
def test_nearest_path_equals_a_plain_bfs_for_both_goals(case, by_visit):
    """The one nearest-goal search, with either goal, against a reference BFS."""
    know, h, w, src, _ = case
    rng = np.random.default_rng(int(know.sum()) + h * 31 + w)
    visited = (rng.random(h * w) < 0.6).astype(np.uint8) if by_visit else None
    if visited is not None:
        visited[src] = 1
    lab, queue, ctr = new_scratch(h * w)
    goal, m = nearest_path(know, visited, h, w, src, lab, queue, ctr)
    ref_goal, ref_path = _reference_nearest(know, visited, h, w, src)
    assert goal == ref_goal
    assert queue[:m].tolist() == ref_path


@settings(max_examples=300, deadline=None)
@given(
    st.integers(2, 24),
    st.integers(2, 24),
    st.integers(0, 2**32 - 1),
    st.sampled_from([0.1, 0.25, 0.4]),
    st.booleans(),
)
def test_d_star_lite_replans_give_the_paths_a_fresh_search_gives(h, w, seed, p, seeded):
    """An agent walks its plan, senses the cross from every cell and replans as soon as a
    sensed obstacle lies ahead: D* Lite (seeded from the first A*, or from nothing) gives the
    path a fresh A* gives, every time, and says when the goal cannot be reached."""
    from gridcover.planners._search.incremental import (
        new_incremental,
        replan_path,
        seed_from_search,
    )

    rng = np.random.default_rng(seed)
    truth = np.where(rng.random(h * w) < p, K.OBSTACLE, K.FREE).astype(np.uint8)
    src, dst = (int(x) for x in rng.integers(0, h * w, 2))
    truth[src] = K.FREE
    know = np.full(h * w, K.UNKNOWN, np.uint8)

    def sense(i: int) -> None:
        know[i] = truth[i]
        r, c = divmod(i, w)
        for j, ok in ((i - w, r > 0), (i - 1, c > 0), (i + 1, c < w - 1), (i + w, r < h - 1)):
            if ok:
                know[j] = truth[j]

    sense(src)
    trace = [src]
    lab, q, ctr = new_scratch(h * w)
    before = int(ctr[1])
    m = shortest_path(know, h, w, src, dst, lab, q, ctr)
    if m <= 0:
        return
    inc = new_incremental(h * w)
    if seeded and ctr[1] == before + 1:
        seed_from_search(inc, h, w, dst, src, m, int(ctr[0]), len(trace), lab, q)
    plan = q[:m].copy()
    for _ in range(4 * h * w):
        for cell in plan:
            if know[cell] not in (K.FREE, K.UNKNOWN):
                break
            trace.append(int(cell))
            sense(int(cell))
            if trace[-1] == dst or any(know[x] not in (K.FREE, K.UNKNOWN) for x in plan):
                break
        cur = trace[-1]
        if cur == dst:
            return
        path = np.array(trace, np.int32)
        m1 = replan_path(know, h, w, cur, dst, path, len(trace), inc, q)
        lab2, q2, c2 = new_scratch(h * w)
        m2 = shortest_path(know, h, w, cur, dst, lab2, q2, c2)
        if m2 <= 0:  # unreachable, or the goal turned out an obstacle
            assert m1 == (-1 if m2 < 0 else 0)
            return
        assert m1 == m2
        assert np.array_equal(q[:m1], q2[:m2])
        plan = q[:m1].copy()
    raise AssertionError("the walk did not end")
