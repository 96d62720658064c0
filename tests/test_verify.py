"""The verifier catches every kind of wrong run, and passes right ones."""

from __future__ import annotations

import numpy as np
import pytest

import gridcover
from gridcover import OBSTACLE, Grid


@pytest.fixture
def fig3():
    g = gridcover.get_scenario("paper-fig3").grid()
    return g, gridcover.cover(g).to_dict()


def test_a_true_run_passes(fig3):
    g, d = fig3
    v = gridcover.verify(g, d, require_complete=True)
    assert v.ok, str(v)
    assert v.moves == 72 and v.coverage == 1.0 and v.obstacles_found == 1


def test_a_teleport_is_caught(fig3):
    g, d = fig3
    d["path"] = d["path"][:3] + d["path"][5:]
    d["metrics"]["moves"] = len(d["path"]) - 1
    v = gridcover.verify(g, d)
    assert not v.ok and any("4-neighbour" in r for r in v.reasons)


def test_entering_an_obstacle_is_caught(fig3):
    g, d = fig3
    d["path"] = [[0, 0], [0, 1], [0, 2], [0, 3], [0, 4], [0, 5]]
    v = gridcover.verify(g, d)
    assert not v.ok and any("obstacle" in r and "(0, 4)" in r for r in v.reasons)


def test_a_path_not_beginning_at_the_claimed_start_is_refused():
    g = Grid(np.zeros((3, 3), np.uint8))
    # path[0] is the claimed start, or no start is claimed: accepted
    assert gridcover.verify(g, {"start": [0, 0], "path": [[0, 0], [0, 1]]}).ok
    assert gridcover.verify(g, {"path": [[2, 2], [2, 1], [1, 1]]}).ok
    # claims start (0, 0) but walks from (2, 2): refused for that reason alone
    v = gridcover.verify(g, {"start": [0, 0], "path": [[2, 2], [2, 1]]})
    assert not v.ok
    assert v.reasons == ["path[0] (2, 2) is not the start (0, 0)"]


def test_off_grid_is_caught():
    g = Grid(np.zeros((3, 3), np.uint8))
    v = gridcover.verify(g, {"path": [[0, 0], [-1, 0]]})
    assert not v.ok and "off the 3x3 grid" in v.reasons[0]


def test_false_claims_are_caught(fig3):
    g, d = fig3
    bad = dict(
        d, obstacles_found=[], unsensed=[[5, 5]], metrics=dict(d["metrics"], moves=1, coverage=0.5)
    )
    reasons = " | ".join(gridcover.verify(g, bad).reasons)
    for word in ("metrics.moves", "metrics.coverage", "obstacles_found", "unsensed"):
        assert word in reasons


def test_incomplete_run_claiming_complete_is_caught():
    g = Grid(np.zeros((5, 5), np.uint8))
    d = {"path": [[0, 0], [0, 1]], "status": "complete"}
    v = gridcover.verify(g, d)
    assert not v.ok and "status is complete" in v.reasons[0]
    assert not gridcover.verify(g, {"path": [[0, 0]]}, require_complete=True).ok


def test_verifier_agrees_with_metrics_on_random_maps():
    rng = np.random.default_rng(3)
    for _ in range(20):
        cells = np.where(rng.random((17, 23)) < 0.3, OBSTACLE, 0).astype(np.uint8)
        cells[0, 0] = 0
        g = Grid(cells)
        r = gridcover.cover(g, start=(0, 0))
        v = gridcover.verify(g, r)
        assert v.ok, str(v)
        assert v.sensed == r.metrics["sensed"] and v.sensable == r.metrics["sensable"]


def test_a_teleport_enters_an_unsensed_cell():
    g = Grid(np.zeros((4, 4), np.uint8))
    v = gridcover.verify(g, {"path": [[0, 0], [2, 2], [2, 3]]})
    assert not v.ok
    assert any("(2, 2) entered at step 1 before it was sensed" in r for r in v.reasons)
    assert any("4-neighbour" in r for r in v.reasons)


def test_entering_a_cell_before_it_was_sensed_is_caught_at_a_later_step():
    """Only a jump can enter an unsensed cell (a 4-neighbour step always enters a cell the
    previous cell sensed); the verifier names the cell and the step, after a revisit too."""
    g = Grid(np.zeros((4, 4), np.uint8))
    v = gridcover.verify(g, {"path": [[0, 0], [0, 1], [0, 0], [3, 3], [3, 2]]})
    assert v.reasons == [
        "1 steps are not to a 4-neighbour, first at step 3: (0, 0) -> (3, 3)",
        "cell (3, 3) entered at step 3 before it was sensed",
    ]


def test_a_jump_into_a_sensed_cell_is_only_a_bad_step():
    """(1, 1) was sensed from (0, 1): jumping there breaks the 4-neighbour rule, not the
    sensed-before-entered one."""
    g = Grid(np.zeros((4, 4), np.uint8))
    v = gridcover.verify(g, {"path": [[0, 0], [0, 1], [0, 2], [1, 1]]})
    assert v.reasons == ["1 steps are not to a 4-neighbour, first at step 3: (0, 2) -> (1, 1)"]


def test_duplicate_and_off_grid_claims_are_caught(fig3):
    g, d = fig3
    v = gridcover.verify(g, dict(d, obstacles_found=[[0, 4], [0, 4]]))
    assert any("listed twice" in r for r in v.reasons)
    v = gridcover.verify(g, dict(d, unsensed=[[99, 0]]))
    assert any("off the grid" in r for r in v.reasons)
