"""Moving with the frontier index kept up to date (TRACC's final sweep, TRACC+'s links).

The *frontier* is the set of unknown cells next to a known-free cell
(:mod:`gridcover.planners._search.frontier`). A planner that answers "the nearest unknown
cell" through the index must add to it, as it moves, the unknown neighbours of every cell it
newly senses free. :func:`step_indexed` and :func:`walk_indexed` are the simulator's
``step`` and ``walk`` with that bookkeeping; :class:`Frontier` holds the index, and
:func:`reserve` grows it between moves (outside the hot loops: growing reassigns arrays).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit, jit_noalloc
from gridcover.planners._search.frontier import (
    frontier_add,
    frontier_new,
    frontier_reserve,
    nearest_frontier_path,
)
from gridcover.sim import Agent, step, upcoming, walk, walking
from gridcover.trace import RUN_OK

__all__ = [
    "Frontier",
    "nearest",
    "new_frontier",
    "placeholder",
    "reserve",
    "room",
    "step_indexed",
    "walk_indexed",
]

_FREE = K.FREE
_UNKNOWN = K.UNKNOWN

#: New index entries one step can make, at most: four newly free cells, three unknown
#: neighbours each.
PER_STEP = 12


class Frontier(NamedTuple):
    """A frontier index (see :func:`gridcover.planners._search.frontier.frontier_new`) and
    the scratch its nearest-cell search aims with."""

    head: NDArray[np.int32]
    nxt: NDArray[np.int32]
    cell: NDArray[np.int32]
    meta: NDArray[np.int64]
    goals: NDArray[np.int32]


@jit_noalloc
def _next_to_free(know: NDArray[np.uint8], h: int, w: int, i: int) -> bool:
    r = i // w
    c = i - r * w
    return bool(
        (r > 0 and know[i - w] == _FREE)
        or (c > 0 and know[i - 1] == _FREE)
        or (c < w - 1 and know[i + 1] == _FREE)
        or (r < h - 1 and know[i + w] == _FREE)
    )


@jit
def new_frontier(know: NDArray[np.uint8], h: int, w: int) -> Frontier:
    """The index of the frontier of ``know`` as it is (a full scan), with room to grow."""
    count = 0
    for i in range(h * w):
        if know[i] == _UNKNOWN and _next_to_free(know, h, w, i):
            count += 1
    head, nxt, cell, meta = frontier_new(h, w, count + 1024)
    for i in range(h * w):
        if know[i] == _UNKNOWN and _next_to_free(know, h, w, i):
            frontier_add(head, nxt, cell, meta, w, i)
    return Frontier(head, nxt, cell, meta, np.empty(64, np.int32))


@jit
def placeholder() -> Frontier:
    """An empty index of a 1x1 field, for a state that builds its index later."""
    head, nxt, cell, meta = frontier_new(1, 1, 16)
    return Frontier(head, nxt, cell, meta, np.empty(64, np.int32))


@jit_noalloc
def room(fr: Frontier, steps: int) -> bool:
    """Whether the index has room for ``steps`` more steps' entries."""
    return bool(fr.meta[0] + PER_STEP * steps <= fr.nxt.shape[0])


@jit
def reserve(fr: Frontier, steps: int) -> Frontier:
    """The index with room for ``steps`` more steps' entries (grown x2 when needed)."""
    nxt, cell = frontier_reserve(fr.nxt, fr.cell, fr.meta, PER_STEP * steps)
    return Frontier(fr.head, nxt, cell, fr.meta, fr.goals)


@jit_noalloc
def _index_around(know: NDArray[np.uint8], h: int, w: int, i: int, fr: Frontier) -> None:
    """``i`` has just been sensed free: its unknown neighbours join the frontier."""
    r = i // w
    c = i - r * w
    if r > 0 and know[i - w] == _UNKNOWN:
        frontier_add(fr.head, fr.nxt, fr.cell, fr.meta, w, i - w)
    if c > 0 and know[i - 1] == _UNKNOWN:
        frontier_add(fr.head, fr.nxt, fr.cell, fr.meta, w, i - 1)
    if c < w - 1 and know[i + 1] == _UNKNOWN:
        frontier_add(fr.head, fr.nxt, fr.cell, fr.meta, w, i + 1)
    if r < h - 1 and know[i + w] == _UNKNOWN:
        frontier_add(fr.head, fr.nxt, fr.cell, fr.meta, w, i + w)


@jit_noalloc
def _unknown_around(know: NDArray[np.uint8], h: int, w: int, nx: int) -> int:
    """Which of ``nx``'s neighbours are unknown, as bits (1 up, 2 left, 4 right, 8 down)."""
    r = nx // w
    c = nx - r * w
    bits = 0
    if r > 0 and know[nx - w] == _UNKNOWN:
        bits |= 1
    if c > 0 and know[nx - 1] == _UNKNOWN:
        bits |= 2
    if c < w - 1 and know[nx + 1] == _UNKNOWN:
        bits |= 4
    if r < h - 1 and know[nx + w] == _UNKNOWN:
        bits |= 8
    return bits


@jit_noalloc
def _index_sensed(
    know: NDArray[np.uint8], h: int, w: int, nx: int, bits: int, fr: Frontier
) -> None:
    """After sensing from ``nx``: the neighbours that were unknown (``bits``) and are free
    now widen the frontier."""
    if bits & 1 and know[nx - w] == _FREE:
        _index_around(know, h, w, nx - w, fr)
    if bits & 2 and know[nx - 1] == _FREE:
        _index_around(know, h, w, nx - 1, fr)
    if bits & 4 and know[nx + 1] == _FREE:
        _index_around(know, h, w, nx + 1, fr)
    if bits & 8 and know[nx + w] == _FREE:
        _index_around(know, h, w, nx + w, fr)


@jit_noalloc
def step_indexed(ag: Agent, truth: NDArray[np.uint8], nx: int, kind: int, fr: Frontier) -> int:
    """:func:`gridcover.sim.step`, indexing the frontier around what it senses free. The
    index must have room for one step (:func:`room`)."""
    bits = _unknown_around(ag.know, ag.h, ag.w, nx)
    res = step(ag, truth, nx, kind)
    if res >= 0:
        _index_sensed(ag.know, ag.h, ag.w, nx, bits, fr)
    return res


@jit_noalloc
def walk_indexed(ag: Agent, truth: NDArray[np.uint8], plan: NDArray[np.int32], fr: Frontier) -> int:
    """:func:`gridcover.sim.walk` to the pending walk's end, a step at a time, indexing the
    frontier on the way. The index must have room for the rest of the walk."""
    while walking(ag):
        nx = upcoming(ag, plan)
        bits = _unknown_around(ag.know, ag.h, ag.w, nx)
        status = walk(ag, truth, plan, 1)
        if status != RUN_OK:
            return status
        _index_sensed(ag.know, ag.h, ag.w, nx, bits, fr)
    return RUN_OK


@jit
def nearest(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    src: int,
    fr: Frontier,
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
) -> tuple[int, int]:
    """The nearest unknown cell and the way there, through the index
    (:func:`~gridcover.planners._search.frontier.nearest_frontier_path`)."""
    return nearest_frontier_path(
        know, h, w, src, fr.head, fr.nxt, fr.cell, fr.meta, fr.goals, lab, queue, ctr
    )
