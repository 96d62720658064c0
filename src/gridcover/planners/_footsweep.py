"""The footprint sweep: after a planner is done, what a wider sensor can still see.

Not a planner of its own. Most planners decide where to go by the cardinal cross; with a
wider sensor (:mod:`gridcover.sensors`) a cell may be sensable only from a cell the planner
had no reason to stand on — diagonally beside an enclosed cell, or with a clear line of sight
over a wall. :func:`gridcover.sim.drive` runs :data:`KERNEL` after the planner's kernel (and
before the way to an end point) whenever the sensor is not the cross: it walks to the
nearest known-free cell not yet stood on whose footprint holds a cell not sensed yet that
may be in view (no cell on its ray is known to be an obstacle), by the shortest known-free
path, and again until there is none (a cell's footprint is read about once in the whole
sweep: :func:`_fill_maybe`). Each trip ends on a cell never stood on before, so the
sweep ends; every sensable cell is then sensed (``docs/planners.md``). Its moves are
recorded as :data:`~gridcover.trace.STEP_SWEEP`.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit, jit_noalloc
from gridcover.motion import neighbour_rc
from gridcover.planners._search.scratch import dag_walk, new_base, new_scratch
from gridcover.sim import (
    Agent,
    Kernel,
    footprint_cell,
    footprint_size,
    footprint_unsensed,
    here,
    plan_walk,
    walk,
    walking,
)
from gridcover.trace import RUN_OK, STEP_SWEEP

__all__ = ["KERNEL"]

_FREE = K.FREE
_UNKNOWN = K.UNKNOWN
_UNREACHABLE = K.UNREACHABLE
_OBSTACLE = K.OBSTACLE


class SweepState(NamedTuple):
    lab: NDArray[np.int32]
    queue: NDArray[np.int32]
    ctr: NDArray[np.int64]
    #: 1 for a cell that may still be worth a visit: its footprint held a cell not sensed
    #: when the sweep began, and :func:`_worth` has not found it worthless since
    maybe: NDArray[np.uint8]
    ctl: NDArray[np.int64]  #: [0]: trips made; [1]: 1 once ``maybe`` is filled


def _init(h: int, w: int, start: int, params: dict[str, Any]) -> SweepState:
    lab, queue, ctr = new_scratch(h * w)
    return SweepState(lab, queue, ctr, np.zeros(h * w, np.uint8), np.zeros(2, np.int64))


@jit_noalloc
def _worth(ag: Agent, i: int, r: int, c: int) -> bool:
    """Whether the footprint of cell ``i`` (row ``r``, column ``c``) holds a cell not sensed
    yet that may be in view from it."""
    return footprint_unsensed(ag, r, c, True, True) > 0


@jit_noalloc
def _fill_maybe(ag: Agent, maybe: NDArray[np.uint8]) -> None:
    """Mark every cell whose footprint holds a cell not sensed yet: the cells ``u - o`` for
    each unsensed ``u`` and footprint offset ``o`` (every footprint is symmetric, so these
    are the cells ``u + o``). A cell worth a visit is marked. And a cell once worthless stays
    so for the rest of the sweep — sensing only ever turns an unsensed cell into a sensed
    one, and an unknown cell on a ray into a known obstacle, never the reverse — so
    :func:`_nearest` asks :func:`_worth` only about marked cells and unmarks those it finds
    worthless: each cell's footprint is read about once in the whole sweep, not once a trip
    (1000² random field, tracc-plus, disc:3:los: the sweep 0.30 s before, 0.10 s now)."""
    h = ag.h
    w = ag.w
    know = ag.know
    k = footprint_size(ag)
    for u in range(h * w):
        ku = know[u]
        if ku != _UNKNOWN and ku != _UNREACHABLE:
            continue
        ur = u // w
        uc = u - ur * w
        for q in range(k):
            v = footprint_cell(ag, ur, uc, q)
            if v >= 0:
                maybe[v] = 1


@jit_noalloc
def _nearest(ag: Agent, s: SweepState, src: int) -> tuple[int, int]:
    """The nearest known-free cell not stood on whose footprint is worth a visit (BFS over
    known-free cells, ties by id), its plan in ``queue``: ``(goal, m)``, or ``(-1, 0)``."""
    h = ag.h
    w = ag.w
    know = ag.know
    lab = s.lab
    queue = s.queue
    base = new_base(lab, s.ctr, h * w)
    queue[0] = src
    lab[src] = base
    head = 0
    tail = 1
    goal = -1
    while head < tail:
        i = queue[head]
        head += 1
        r = i // w
        c = i - r * w
        if s.maybe[i] != 0 and i != src and ag.visited[i] == 0:
            if _worth(ag, i, r, c):
                goal = i
                break
            s.maybe[i] = 0
        d = lab[i] - base + 1
        for k in range(4):
            j = neighbour_rc(h, w, i, r, c, k)
            if j >= 0 and lab[j] < base and know[j] == _FREE:
                lab[j] = base + d
                queue[tail] = j
                tail += 1
    s.ctr[2] += tail
    s.ctr[3] = max(s.ctr[3], lab[queue[tail - 1]])  # the highest label written
    if goal < 0:
        return -1, 0
    m = int(lab[goal] - base)
    dag_walk(h, w, src, goal, m, base, lab, queue)
    return goal, m


@jit
def _resume(truth: NDArray[np.uint8], ag: Agent, s: SweepState) -> tuple[int, SweepState]:
    status = RUN_OK
    if s.ctl[1] == 0:
        _fill_maybe(ag, s.maybe)
        s.ctl[1] = 1
    while True:
        if walking(ag):
            status = walk(ag, truth, s.queue, -1)
            if status != RUN_OK:
                break
            continue
        goal, m = _nearest(ag, s, here(ag))
        if goal < 0:
            break
        s.ctl[0] += 1
        plan_walk(ag, m, STEP_SWEEP, -1, True)
    return status, s


KERNEL = Kernel(
    init=_init,
    resume=_resume,
    capacity=lambda h, w, s: 16,
    progress=lambda ag, s: ("footprint sweep: cells sensed", K.sensed_count(ag.know), ag.h * ag.w),
    stats=lambda s: {"footprint_trips": int(s.ctl[0])},
)
