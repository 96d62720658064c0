"""Every registered planner passes the planner contract (gridcover.planners.check) on the
reference maps and three real maps, under the same simulator, sensor and verifier."""

from __future__ import annotations

import pytest

import gridcover
from conftest import DATA
from gridcover.io import load_map
from gridcover.planners import PLANNERS, check_planner
from gridcover.planners.check import CHECKS, reference_maps


def reference_cases():
    """The contract's built-in maps plus three real ones from tests/data."""
    maps = reference_maps()
    for real in ("arena.map", "lak105d.map", "TenByTen.yaml"):  # MovingAI, MovingAI, ROS
        g = load_map(DATA / real)
        maps.append((real, g, g.default_start()))
    return maps


CASES = [(p, m) for p in PLANNERS for m in reference_cases()]


@pytest.mark.parametrize(("planner", "case"), CASES, ids=[f"{p}-{m[0]}" for p, m in CASES])
def test_contract(planner, case):
    report = check_planner(planner, [case])  # raises, listing every broken check
    assert report.ok and report.checks == list(CHECKS) and report.runs >= 3


def test_every_planner_declares_itself():
    for spec in PLANNERS.values():
        assert spec.goal in ("sense", "visit") and spec.sensor and spec.citation
        assert spec.online, "an offline planner would need its own contract"


def test_the_papers_171():
    g = gridcover.get_scenario("paper-fig2").grid()
    t = gridcover.cover(g, planner="tracc").metrics["moves"]
    b = gridcover.cover(g, planner="boustrophedon").metrics["moves"]
    assert (t, b) == (70, 120)
    assert round(b / t, 2) == 1.71


def test_basic_spiral_stc_is_incomplete_and_says_so():
    """The contract's status check is not empty for an incomplete planner: on a maze basic
    Spiral-STC misses cells, and its status and verdict say so."""
    maze = next(m for m in reference_cases() if m[0] == "maze")
    r = gridcover.cover(maze[1], start=maze[2], planner="spiral-stc")
    v = gridcover.verify(maze[1], r)
    assert v.ok and r.status == "incomplete" and r.metrics["coverage"] < 0.5
    assert len(r.unsensed) == v.unsensed >= v.sensable - v.sensed > 0
