"""Metrics: closed forms on simple paths, and agreement with plain recomputation."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gridcover import OUTSIDE
from gridcover.metrics import sensable_mask, summarise


def compute_metrics(truth, start, path, seconds):
    return summarise(truth, start, path, seconds).metrics


def flat(cells, w):
    return np.array([r * w + c for r, c in cells], np.int32)


def test_straight_line():
    truth = np.zeros((3, 5), np.uint8)
    m = compute_metrics(truth, (1, 0), flat([(1, c) for c in range(5)], 5), 0.0)
    assert m["moves"] == 4 and m["turns"] == 0 and m["visited"] == 5 and m["revisits"] == 0
    assert m["sensed"] == 15 and m["coverage"] == 1.0
    assert m["flow_redundancy"] == 0.0  # one lane only


def test_turns_and_revisits():
    truth = np.zeros((3, 3), np.uint8)
    cells = [(0, 0), (0, 1), (1, 1), (1, 0), (1, 1), (0, 1)]
    m = compute_metrics(truth, (0, 0), flat(cells, 3), 0.0)
    assert m["moves"] == 5 and m["turns"] == 4 and m["visited"] == 4 and m["revisits"] == 2


def test_boustrophedon_on_every_row_is_fully_redundant():
    truth = np.zeros((4, 4), np.uint8)
    cells = [(r, c if r % 2 == 0 else 3 - c) for r in range(4) for c in range(4)]
    m = compute_metrics(truth, (0, 0), flat(cells, 4), 0.0)
    assert m["flow_redundancy"] == 1.0


def test_outside_cells_are_not_counted():
    truth = np.zeros((2, 3), np.uint8)
    truth[:, 2] = OUTSIDE
    m = compute_metrics(truth, (0, 0), flat([(0, 0)], 3), 0.0)
    assert m["sensed"] == 3  # (0,0), (0,1), (1,0); (0,2) is outside and not in the footprint
    assert m["sensable"] == 4 and m["coverage"] == 0.75
    assert sensable_mask(truth, (0, 0)).sum() == 4


def plain_metrics(truth, path):
    """The same metrics by plain Python (slow), for the property test below."""
    h, w = truth.shape
    cells = [(int(r), int(c)) for r, c in path]

    def fp(r, c):
        out = {(r, c)}
        for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            if 0 <= r + dr < h and 0 <= c + dc < w:
                out.add((r + dr, c + dc))
        return out

    sensed = set().union(*(fp(r, c) for r, c in cells))
    sensed = {x for x in sensed if truth[x] != OUTSIDE}
    moves = [(b[0] - a[0], b[1] - a[1]) for a, b in itertools.pairwise(cells)]
    turns = sum(1 for a, b in itertools.pairwise(moves) if a != b)
    lanes, q = [], 0
    while q < len(moves):
        if moves[q][0] != 0:
            q += 1
            continue
        e = q
        while e + 1 < len(moves) and moves[e + 1] == moves[q]:
            e += 1
        lanes.append(cells[q : e + 2])
        q = e + 1
    count: dict = {}
    for lane in lanes:
        for x in set().union(*(fp(r, c) for r, c in lane)):
            count[x] = count.get(x, 0) + 1
    redundant = sum(1 for x, k in count.items() if k >= 2 and truth[x] != OUTSIDE)
    return {
        "turns": turns,
        "visited": len(set(cells)),
        "sensed": len(sensed),
        "flow_redundancy": redundant / len(sensed) if sensed else 0.0,
    }


@settings(max_examples=300, deadline=None)
@given(st.integers(1, 9), st.integers(1, 9), st.integers(0, 2**32 - 1), st.integers(1, 60))
def test_metrics_agree_with_plain_python_on_random_walks(h, w, seed, n):
    rng = np.random.default_rng(seed)
    truth = np.where(rng.random((h, w)) < 0.15, OUTSIDE, 0).astype(np.uint8)
    r, c = int(rng.integers(h)), int(rng.integers(w))
    cells = [(r, c)]
    for _ in range(n):
        dr, dc = ((-1, 0), (1, 0), (0, -1), (0, 1))[int(rng.integers(4))]
        if 0 <= r + dr < h and 0 <= c + dc < w:
            r, c = r + dr, c + dc
            cells.append((r, c))
    truth[cells[0]] = 0
    m = compute_metrics(truth, cells[0], flat(cells, w), 0.0)
    want = plain_metrics(truth, cells)
    for k, v in want.items():
        assert m[k] == pytest.approx(v), k
