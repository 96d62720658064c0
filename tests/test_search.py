"""The compiled searches: A* gives exactly the plain BFS's paths, and failures mark regions."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from gridcover import knowledge as K
from gridcover.planners._search.nearest import nearest_path
from gridcover.planners._search.point import bfs_path, shortest_path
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
