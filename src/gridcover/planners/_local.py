"""The shared kernel of planners that move by a local rule and backtrack to open cells.

A *local rule* picks the next cell from the agent's neighbourhood (boustrophedon rows, a
spiral with a reference side, …). When the rule finds no free, unvisited neighbour, the
agent travels by the lexicographically smallest shortest path through known-free cells to
the nearest open (free, unvisited) cell and goes on from there. Goal: visit every
reachable free cell. Each planner module picks its rule by number, and its *link* — how
the next open cell is chosen when the rule is stuck — by number too: the nearest open cell
(:data:`LINK_NEAREST`), or the constrained inverse distance transform of LSP
(:data:`LINK_CIDT`) or of LSSP, which also counts turns (:data:`LINK_CIDT_SMOOTH`); see
:func:`gridcover.planners._cidt.cidt_path`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit, jit_noalloc
from gridcover.motion import EAST, NORTH, SOUTH, WEST, heading_of, neighbour
from gridcover.planners._cidt import cidt_path
from gridcover.planners._search.nearest import nearest_path
from gridcover.planners._search.scratch import new_scratch
from gridcover.sim import Agent, Kernel, here, moves_done, plan_walk, step, walk, walking
from gridcover.trace import RUN_OK, STEP_DETOUR, STEP_FLOW

__all__ = [
    "LINK_CIDT",
    "LINK_CIDT_SMOOTH",
    "LINK_NEAREST",
    "RULE_BOUSTROPHEDON",
    "RULE_SPIRAL_LEFT",
    "LocalState",
    "local_kernel",
]

RULE_BOUSTROPHEDON = 0
RULE_SPIRAL_LEFT = 1

LINK_NEAREST = 0
LINK_CIDT = 1
LINK_CIDT_SMOOTH = 2

_FREE = K.FREE


class LocalState(NamedTuple):
    """The local kernel's state: the search scratch, LSSP's turn table, the heading."""

    lab: NDArray[np.int32]
    queue: NDArray[np.int32]
    ctr: NDArray[np.int64]
    tv: NDArray[np.int32]  #: LSSP: fewest turns per cell and arrival heading
    ctl: NDArray[np.int64]  #: [heading]
    rule: int
    link: int
    enclosure: int
    turn_cost: int


@jit_noalloc
def _open(know: NDArray[np.uint8], visited: NDArray[np.uint8], i: int) -> bool:
    return bool(i >= 0 and know[i] == _FREE and visited[i] == 0)


@jit_noalloc
def _rule(
    rule: int,
    know: NDArray[np.uint8],
    visited: NDArray[np.uint8],
    h: int,
    w: int,
    cur: int,
    heading: int,
) -> tuple[int, int]:
    """``(next cell or -1, new heading)`` by the local rule."""
    if rule == RULE_BOUSTROPHEDON:
        # along the row (heading east or west); else one row down, else up, and reverse
        j = neighbour(h, w, cur, heading)
        if _open(know, visited, j):
            return j, heading
        back = WEST if heading == EAST else EAST
        for vert in (SOUTH, NORTH):
            j = neighbour(h, w, cur, vert)
            if _open(know, visited, j):
                return j, back
        return -1, heading
    # spiral with the reference side on the left: left, else ahead, else right
    for turn in (3, 0, 1):
        hd = (heading + turn) % 4
        j = neighbour(h, w, cur, hd)
        if _open(know, visited, j):
            return j, hd
    return -1, heading


@jit
def _resume(truth: NDArray[np.uint8], ag: Agent, s: LocalState) -> tuple[int, LocalState]:
    h = ag.h
    w = ag.w
    know = ag.know
    visited = ag.visited
    queue = s.queue
    smooth = s.link == LINK_CIDT_SMOOTH
    heading = s.ctl[0]
    status = RUN_OK
    while True:
        if walking(ag):  # a trip to an open cell
            status = walk(ag, truth, queue, -1)
            if status != RUN_OK:
                break
            if s.rule == RULE_SPIRAL_LEFT:  # a new spiral starts along the trip's last move
                cur = here(ag)
                prev = ag.path[ag.ctl[0] - 2]
                if cur != prev:
                    heading = heading_of(w, prev, cur)
            continue
        cur = here(ag)
        nxt, turned = _rule(s.rule, know, visited, h, w, cur, heading)
        if nxt >= 0:
            r = step(ag, truth, nxt, STEP_FLOW)
            if r < 0:
                status = -r
                break
            heading = turned  # only once the move is made: a resumed run decides again
            continue
        heading = turned
        # stuck: travel to the nearest open cell
        if s.link == LINK_NEAREST:
            goal, m = nearest_path(know, visited, h, w, cur, s.lab, queue, s.ctr)
        else:
            goal, m, _ = cidt_path(
                know, visited, h, w, cur, heading, s.enclosure, s.turn_cost, smooth,
                s.lab, queue, s.ctr, s.tv,
            )  # fmt: skip
        if goal < 0:
            break
        plan_walk(ag, m, STEP_DETOUR, -1, False)
    s.ctl[0] = heading
    return status, s


def local_kernel(
    name: str,
    rule: int,
    link: int = LINK_NEAREST,
    params: Callable[[dict[str, Any]], tuple[int, int]] = lambda p: (0, 0),
) -> Kernel:
    """The :class:`~gridcover.sim.Kernel` of a local-rule planner: ``rule`` and ``link``, and
    ``params(values) -> (enclosure, turn_cost)`` for the CIDT links. Progress shows as
    ``name``."""

    def init(h: int, w: int, start: int, values: dict[str, Any]) -> LocalState:
        enclosure, turn_cost = params(values)
        lab, queue, ctr = new_scratch(h * w)
        tv = np.empty(4 * h * w if link == LINK_CIDT_SMOOTH else 4, np.int32)
        return LocalState(
            lab, queue, ctr, tv, np.zeros(1, np.int64), rule, link, int(enclosure), int(turn_cost)
        )

    return Kernel(
        init=init,
        resume=_resume,
        capacity=lambda h, w, s: h * w + 16,
        progress=lambda ag, s: (name, moves_done(ag), None),
        stats=lambda s: {"searches": int(s.ctr[1])},
    )
