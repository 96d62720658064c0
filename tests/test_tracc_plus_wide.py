"""TRACC+ with a sensor reaching R >= 2 rows: lanes 2R + 1 apart until one detours, then 2R.

The rule is in the module docstring of ``gridcover.planners.tracc_plus`` and in
docs/planners.md (``tracc-plus``); these runs read the lanes off the path.
"""

from __future__ import annotations

import numpy as np
import pytest

import gridcover
from gridcover.trace import STEP_FLOW

REACH = {"disc:2": 2, "disc:3": 3}


def _lane_rows(grid: np.ndarray, sensor: str, **params: object) -> list[int]:
    """The rows of the lanes walked, in order: runs of at least 8 flow steps along a row."""
    r = gridcover.cover(grid, planner="tracc-plus", sensor=sensor, start=(0, 0), **params)
    assert r.metrics["coverage"] == 1.0
    p = np.asarray(r.path)
    k = r.step_kinds
    rows: list[int] = []
    run = 0
    for t in range(1, len(p) + 1):
        if t < len(p) and k[t] == STEP_FLOW and p[t][0] == p[t - 1][0]:
            run += 1
            continue
        if run >= 8:
            rows.append(int(p[t - 1][0]))
        run = 0
    return rows


@pytest.mark.parametrize("sensor", sorted(REACH))
def test_lanes_in_the_open_are_2r_plus_1_apart(sensor: str) -> None:
    R = REACH[sensor]
    rows = _lane_rows(np.zeros((40, 60), bool), sensor)
    assert len(rows) >= 4
    assert rows[0] == R
    assert set(np.diff(rows)) == {2 * R + 1}


@pytest.mark.parametrize("sensor", sorted(REACH))
def test_after_a_detour_lanes_are_2r_apart(sensor: str) -> None:
    R = REACH[sensor]
    g = np.zeros((40, 60), bool)
    g[R, 20] = True  # on the first lane: its walk detours past it
    rows = _lane_rows(g, sensor)
    later = [r for r in rows if r > R]
    assert len(later) >= 3
    assert later[0] - R == 2 * R  # the detouring lane stays one, the next is 2R further
    assert set(np.diff(later)) == {2 * R}


def test_a_given_spacing_is_kept_after_a_detour() -> None:
    g = np.zeros((40, 60), bool)
    g[3, 20] = True
    rows = [r for r in _lane_rows(g, "disc:3", spacing=7) if r > 3]
    assert len(rows) >= 3
    assert set(np.diff(rows)) == {7}


def test_the_cross_keeps_every_third_row() -> None:
    g = np.zeros((40, 60), bool)
    g[1, 20] = True
    rows = _lane_rows(g, "cross")
    assert len(rows) >= 8
    assert all(r % 3 == 1 for r in rows if r != 39)  # 39: the local rule along the edge
    assert rows[:8] == [1, 4, 7, 10, 13, 16, 19, 22]  # no tightening after the obstacle
