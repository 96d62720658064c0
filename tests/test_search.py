"""The compiled searches: A* gives exactly the plain BFS's paths, and failures mark regions."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from gridcover import knowledge as K
from gridcover.planners._search import _bfs_path, new_scratch, shortest_path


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
    m2 = _bfs_path(know, h, w, src, dst, lab2, q2, c2)
    if m1 > 0:
        assert m1 == m2
        assert np.array_equal(q1[:m1], q2[:m2])
    elif m1 < 0:
        assert m2 < 0
        assert set(q1[:-m1].tolist()) == set(q2[:-m2].tolist())
    else:
        assert m2 == 0


def _frontier_index(know, h, w):
    from gridcover.planners._search import frontier_add, frontier_new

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
    from gridcover.planners._search import nearest_frontier_path, nearest_unknown_path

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
        g2, m2 = nearest_unknown_path(know, h, w, int(src), lab2, q2, c2)
        assert (g1, m1) == (g2, m2)
        assert np.array_equal(plan1, q2[:m2])
