"""Metrics: closed forms on simple paths, and agreement with plain recomputation."""

from __future__ import annotations

import numpy as np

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
