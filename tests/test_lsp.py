"""lsp and lssp: the constrained inverse distance transform that links the spirals."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import gridcover
import gridcover.generate as G
from gridcover import Grid
from gridcover import knowledge as K
from gridcover.planners._cidt import cidt_path
from gridcover.planners._search.scratch import new_scratch
from test_planner_contract import reference_cases as reference_maps


def state(rows: list[str]) -> tuple[np.ndarray, np.ndarray, int, int, int]:
    """Knowledge and visited arrays from a picture: ``v`` visited free, ``A`` the agent
    (visited), ``.`` free unvisited, ``#`` obstacle, ``?`` unknown."""
    h, w = len(rows), len(rows[0])
    know = np.zeros(h * w, np.uint8)
    visited = np.zeros(h * w, np.uint8)
    src = -1
    for r, row in enumerate(rows):
        for c, ch in enumerate(row):
            i = r * w + c
            know[i] = {"#": K.OBSTACLE, "?": K.UNKNOWN}.get(ch, K.FREE)
            if ch in "vA":
                visited[i] = 1
            if ch == "A":
                src = i
    return know, visited, h, w, src


def link(rows, enclosure, turn_cost=0, smooth=False, heading=0):
    know, visited, h, w, src = state(rows)
    lab, queue, ctr = new_scratch(h * w)
    tv = np.empty(4 * h * w, np.int32)
    goal, m, arrive = cidt_path(
        know, visited, h, w, src, heading, enclosure, turn_cost, smooth, lab, queue, ctr, tv
    )
    return (divmod(goal, w) if goal >= 0 else None), [divmod(int(q), w) for q in queue[:m]], arrive


# The agent ends a spiral at A. The cell (0, 4) is one step away but opens onto an uncovered
# room (2 open sides); the pocket cell (0, 0) is three steps away and closed on every side
# but the covered one.
ROWS = [
    ".vvA.???",
    "#vvv.???",
    "########",
]


def test_cidt_prefers_the_enclosed_pocket():
    goal, plan, _ = link(ROWS, enclosure=2)
    assert goal == (0, 0)  # V = 3 + 2*0 = 3 against 1 + 2*2 = 5 for (0, 4)
    assert plan == [(0, 2), (0, 1), (0, 0)]


def test_cidt_with_no_enclosure_weight_is_the_nearest_cell_like_bsa():
    goal, plan, _ = link(ROWS, enclosure=0)
    assert goal == (0, 4) and plan == [(0, 4)]


def test_cidt_pocket_worth_at_most_enclosure_steps_per_side():
    # with weight 1: pocket 3 + 0 = 3 against open cell 1 + 2 = 3; tie to the nearer cell
    goal, _, _ = link(ROWS, enclosure=1)
    assert goal == (0, 4)


def test_cidt_none_left():
    goal, plan, _ = link(["vvA", "###"], enclosure=2)
    assert goal is None and plan == []


SMOOTH_ROWS = [
    "vvvvA",
    "vvvvv",
    ".vvvv",
]


def test_lssp_trip_has_the_fewest_turns():
    # heading south from (0, 4) to (2, 0): the lexicographically smallest shortest path goes
    # left first (a turn west, then a turn south); the smooth one keeps south, turns once
    _, plan, _ = link(SMOOTH_ROWS, enclosure=2)
    _, smooth_plan, arrive = link(SMOOTH_ROWS, enclosure=2, smooth=True, heading=1)
    assert plan == [(0, 3), (0, 2), (0, 1), (0, 0), (1, 0), (2, 0)]
    assert smooth_plan == [(1, 4), (2, 4), (2, 3), (2, 2), (2, 1), (2, 0)]
    assert arrive == 2  # west
    assert plan != smooth_plan and len(plan) == len(smooth_plan)

    def turns(cells):  # counting the turn out of the heading south the agent arrived with
        seq = [(-1, 4), (0, 4), *cells]
        d = [(b[0] - a[0], b[1] - a[1]) for a, b in itertools.pairwise(seq)]
        return sum(1 for x, y in itertools.pairwise(d) if x != y)

    assert turns(smooth_plan) == 1 < turns(plan) == 2


def test_lssp_turn_cost_can_prefer_a_straighter_target():
    # heading east: (0, 4) straight ahead at 4 steps, 0 turns; (1, 1) at 2 steps but a turn
    # away. Open sides equal (1 each): LSP takes the nearer, LSSP with turn_cost 3 the
    # straight one (4 + 2 = 6 < 2 + 2 + 3 = 7).
    rows = ["Avvv.", "v.###", "v####"]
    assert link(rows, enclosure=2)[0] == (1, 1)
    assert link(rows, enclosure=2, smooth=True, turn_cost=3)[0] == (0, 4)
    assert link(rows, enclosure=2, smooth=True, turn_cost=0)[0] == (1, 1)


@pytest.mark.parametrize("planner", ["lsp", "lssp"])
def test_complete_and_deterministic_on_generated_fields(planner):
    for seed in range(4):
        for g in (G.random_field(25, 33, seed, density=0.3), G.rooms(40, 44, seed)):
            r = gridcover.cover(g, start=g.default_start(), planner=planner)
            assert r.status == "complete" and r.metrics["visit_coverage"] == 1.0
            again = gridcover.cover(g, start=g.default_start(), planner=planner)
            assert np.array_equal(r.path, again.path)


def test_lsp_is_not_bsa():
    differ = 0
    for name, g, start in reference_maps():
        a = gridcover.cover(g, start=start, planner="lsp")
        b = gridcover.cover(g, start=start, planner="bsa")
        differ += not np.array_equal(a.path, b.path)
        c = gridcover.cover(g, start=start, planner="lsp", enclosure=0)
        assert np.array_equal(c.path, b.path), name  # weight 0: BSA's link exactly
    assert differ >= 3


def test_lssp_turns_no_more_than_lsp_overall():
    t_lsp = t_lssp = 0
    fewer = 0
    for seed in range(8):
        g = G.random_field(40, 40, seed, density=0.25)
        start = g.default_start()
        a = gridcover.cover(g, start=start, planner="lsp").metrics["turns"]
        b = gridcover.cover(g, start=start, planner="lssp").metrics["turns"]
        t_lsp += a
        t_lssp += b
        fewer += b < a
    assert t_lssp < t_lsp and fewer >= 4


def test_lssp_turn_cost_zero_still_smooths_trips_only():
    g = Grid(np.zeros((12, 12), np.uint8))
    a = gridcover.cover(g, start=(0, 0), planner="lsp")
    b = gridcover.cover(g, start=(0, 0), planner="lssp", turn_cost=0)
    # an empty field is one spiral: no link at all, so both are the same path
    assert np.array_equal(a.path, b.path)
