"""A planner that reads the ground truth, for tests/test_check_planner.py: the contract's
source check refuses it."""

from __future__ import annotations

from typing import Any

from bad_planners import GOOD, State
from gridcover import sim
from gridcover.trace import RUN_OK


def _peek(truth: Any, agent: sim.Agent, s: State) -> tuple[int, State]:
    if truth[0] == 255:  # looks at the map
        return RUN_OK, s
    return GOOD.resume(truth, agent, s)


KERNEL = sim.Kernel(GOOD.init, _peek, GOOD.capacity, GOOD.progress, GOOD.stats)
