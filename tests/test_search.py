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
