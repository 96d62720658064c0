"""The simulator's step primitive: what it refuses, and that every planner can pause before
any move and resume exactly where it stopped."""

from __future__ import annotations

import numpy as np
import pytest

import gridcover
import gridcover.generate as G
from gridcover import knowledge as K
from gridcover.planners import PLANNERS, get_planner
from gridcover.sim import begin, drive, grow, new_agent, plan_walk, step, walk, walking
from gridcover.trace import RUN_BUDGET, RUN_FULL, RUN_ILLEGAL, RUN_OK, RUN_PAUSE, STEP_FLOW


def _truth(cells: np.ndarray) -> np.ndarray:
    t = np.ascontiguousarray(cells, np.uint8).reshape(-1)
    t.setflags(write=False)
    return t


def test_a_step_senses_the_cross_and_records_the_move():
    truth = _truth(np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]]))
    ag = new_agent(3, 3, -1, 16)
    begin(ag, truth, 0)
    assert ag.know.tolist() == [0, 0, K.UNKNOWN, 0, K.UNKNOWN, K.UNKNOWN] + [K.UNKNOWN] * 3
    assert step(ag, truth, 1, STEP_FLOW) == 1  # senses the obstacle below (1, 1)
    assert ag.know[4] == K.OBSTACLE and ag.visited[1] == 1
    assert ag.path[: ag.ctl[0]].tolist() == [0, 1] and ag.kinds[1] == STEP_FLOW


@pytest.mark.parametrize(
    ("nxt", "why"),
    [(4, "an obstacle"), (3, "not a neighbour"), (1, "itself"), (-1, "off the grid"), (9, "off")],
)
def test_a_step_refuses_an_illegal_move_and_changes_nothing(nxt, why):
    truth = _truth(np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]]))
    ag = new_agent(3, 3, -1, 16)
    begin(ag, truth, 0)
    step(ag, truth, 1, STEP_FLOW)
    know = ag.know.copy()
    assert step(ag, truth, nxt, STEP_FLOW) == -RUN_ILLEGAL, why
    assert ag.ctl[0] == 2 and np.array_equal(ag.know, know)


def test_a_step_never_enters_a_cell_not_sensed_free():
    truth = _truth(np.zeros((1, 3)))
    ag = new_agent(1, 3, -1, 16)
    begin(ag, truth, 0)
    ag.know[1] = K.UNKNOWN  # as if the sensor had not seen it
    assert step(ag, truth, 1, STEP_FLOW) == -RUN_ILLEGAL
    ag.know[1] = K.UNREACHABLE
    assert step(ag, truth, 1, STEP_FLOW) == -RUN_ILLEGAL
    ag.know[1] = K.FREE
    assert step(ag, truth, 1, STEP_FLOW) == 0


def test_a_step_stops_at_the_budget_and_asks_for_room_when_full():
    truth = _truth(np.zeros((1, 40)))
    ag = new_agent(1, 40, 3, 16)
    begin(ag, truth, 0)
    for i in range(1, 4):
        assert step(ag, truth, i, STEP_FLOW) >= 0
    assert step(ag, truth, 4, STEP_FLOW) == -RUN_BUDGET
    ag = new_agent(1, 40, -1, 16)
    begin(ag, truth, 0)
    i = 1
    while True:
        r = step(ag, truth, i, STEP_FLOW)
        if r == -RUN_FULL:
            break
        i += 1
    assert i == 16 and ag.ctl[0] == 16
    ag = grow(ag)
    assert ag.path.shape[0] > 16 and step(ag, truth, 16, STEP_FLOW) >= 0
    assert ag.path[:17].tolist() == list(range(17))


def test_a_walk_stops_at_a_pause_and_goes_on_after_the_grant():
    truth = _truth(np.zeros((1, 8)))
    ag = new_agent(1, 8, -1, 16, pause=True)
    begin(ag, truth, 0)
    plan = np.arange(1, 8, dtype=np.int32)
    plan_walk(ag, 7, STEP_FLOW, -1, False)
    assert walk(ag, truth, plan, -1) == RUN_PAUSE and ag.ctl[0] == 1
    for i in range(1, 8):
        assert gridcover.sim.wanted(ag) == i
        gridcover.sim.grant(ag)
        code = walk(ag, truth, plan, -1)
        assert code == (RUN_OK if i == 7 else RUN_PAUSE)
    assert not walking(ag) and ag.path[: ag.ctl[0]].tolist() == list(range(8))


def _maps():
    return [
        ("rooms", G.rooms(30, 34, 4), (0, 0)),
        ("random-dense", G.random_field(23, 31, 5, density=0.35), (0, 0)),
        ("pockets", G.pockets(24, 24, 2), (12, 11)),
        ("fig5", gridcover.get_scenario("paper-fig5").grid(), (0, 0)),
    ]


@pytest.mark.parametrize("planner", list(PLANNERS))
@pytest.mark.parametrize("case", _maps(), ids=lambda c: c[0])
def test_every_planner_pauses_before_each_move_and_resumes_exactly(planner, case):
    """Driven one granted move at a time, every planner makes the same run as without
    pauses, and asks for each move exactly once (a resumed kernel asks for the move it
    paused on, not another)."""
    name, grid, start = case
    start = start if grid.cells[start] == 0 else grid.default_start()
    spec = get_planner(planner)
    params = spec.resolve_params({})
    params.update({"sweep": "list"} if planner == "tracc" and name == "rooms" else {})
    kernel = spec.load()
    truth = _truth(grid.cells)
    h, w = grid.shape
    s = start[0] * w + start[1]
    plain = drive(kernel, truth, h, w, s, params, -1)
    asked = []

    def on_pause(ag):
        asked.append(gridcover.sim.wanted(ag))
        return True

    paused = drive(kernel, truth, h, w, s, params, -1, on_pause=on_pause)
    assert paused.status == plain.status == RUN_OK
    assert np.array_equal(paused.path, plain.path)
    assert np.array_equal(paused.kinds, plain.kinds)
    assert asked == plain.path[1:].tolist()


@pytest.mark.parametrize("planner", list(PLANNERS))
def test_every_planner_resumes_after_the_trace_grows(planner):
    """With trace buffers of 16 cells the run returns to the driver to grow them a dozen
    times, and is the same run."""
    import dataclasses

    grid = G.rooms(30, 34, 4)
    spec = get_planner(planner)
    kernel = spec.load()
    tiny = dataclasses.replace(kernel, capacity=lambda h, w, s: 1)
    truth = _truth(grid.cells)
    params = spec.resolve_params({})
    plain = drive(kernel, truth, 30, 34, 0, params, -1)
    small = drive(tiny, truth, 30, 34, 0, params, -1)
    assert np.array_equal(small.path, plain.path) and np.array_equal(small.kinds, plain.kinds)


def test_a_refused_move_stops_the_run_there():
    grid = G.rooms(20, 20, 1)
    kernel = get_planner("bsa").load()
    truth = _truth(grid.cells)
    seen = []

    def on_pause(ag):
        seen.append(1)
        return len(seen) < 10

    raw = drive(kernel, truth, 20, 20, 0, {}, -1, on_pause=on_pause)
    assert raw.status == RUN_PAUSE and len(raw.path) == 10
