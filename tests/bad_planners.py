"""Planners that each break one rule of the planner contract, for tests/test_check_planner.py.

Each is the greedy frontier planner of docs/adding-a-planner.md with one fault.
"""

from __future__ import annotations

import itertools
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from gridcover import sim
from gridcover.planners._search.nearest import nearest_path
from gridcover.planners._search.scratch import new_scratch
from gridcover.trace import RUN_OK, STEP_DETOUR, STEP_FLOW


class State(NamedTuple):
    lab: NDArray[np.int32]
    queue: NDArray[np.int32]
    ctr: NDArray[np.int64]
    calls: NDArray[np.int64]  # how many times resume was called
    mood: int  # odd or even run


_RUNS = itertools.count()


def init(h: int, w: int, start: int, params: dict[str, Any]) -> State:
    return State(*new_scratch(h * w), np.zeros(2, np.int64), next(_RUNS) % 2)


def _resume(truth: Any, agent: sim.Agent, s: State, fault: str) -> tuple[int, State]:
    s.calls[0] += 1
    while True:
        if sim.walking(agent):
            code = sim.walk(agent, truth, s.queue, -1)
            if code != RUN_OK:
                return code, s
            continue
        if fault == "gives-up" and sim.moves_done(agent) >= 3:
            return RUN_OK, s
        cur = sim.here(agent)
        goal, m = nearest_path(agent.know, None, agent.h, agent.w, cur, s.lab, s.queue, s.ctr)
        if goal < 0:
            return RUN_OK, s
        if fault == "teleport" and m > 3:  # jumps over the first cells of its plan
            n = int(agent.ctl[0])
            agent.path[n] = s.queue[1]
            agent.kinds[n] = STEP_FLOW
            agent.ctl[0] = n + 1
            s.queue[: m - 2] = s.queue[2:m]
            m -= 2
        if fault == "moody" and s.mood and s.calls[1] == 0 and m > 1:  # every other run,
            s.calls[1] = 1  # it first wanders one step along its plan and back
            s.queue[1] = cur
            m = 2
            goal = -1
        if fault == "forgetful" and s.calls[0] > 1 and m > 1:  # a resumed run wanders off
            s.queue[1] = cur
            m = 2
            goal = -1
        sim.plan_walk(agent, m, STEP_DETOUR, goal, False)


def _kernel(fault: str) -> sim.Kernel:
    return sim.Kernel(
        init=init,
        resume=lambda t, a, s: _resume(t, a, s, fault),
        capacity=lambda h, w, s: h * w + 16,
        progress=lambda a, s: (fault, sim.moves_done(a), None),
        stats=lambda s: {},
    )


GOOD = _kernel("")
TELEPORT = _kernel("teleport")
GIVES_UP = _kernel("gives-up")
MOODY = _kernel("moody")
FORGETFUL = _kernel("forgetful")
NOT_A_KERNEL = "not a kernel"
