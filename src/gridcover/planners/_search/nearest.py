"""The nearest goal: one breadth-first search for the nearest cell of a kind, and the way there.

:func:`nearest_path` serves two goals, chosen at compile time by the type of its
``visited`` argument (numba compiles one version for ``None`` and one for an array, and drops
the other's branches):

* ``visited=None`` — the nearest **unknown** cell, through known-free cells (a planner whose
  goal is to *sense*: TRACC's final sweep, when its frontier index cannot answer);
* ``visited`` an array — the nearest known-free cell **not yet visited**, through visited
  known-free cells (planners whose goal is to *visit*: the local kernel, CCD*, Spiral-STC).

Nearest by path length, ties to the smallest id; the plan is the lexicographically smallest
shortest path (the shared tie-break, :mod:`gridcover.planners._search.scratch`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit_noalloc
from gridcover.motion import neighbour4
from gridcover.planners._search.scratch import dag_walk, new_base

__all__ = ["nearest_path"]

_UNKNOWN = K.UNKNOWN
_FREE = K.FREE


@jit_noalloc
def nearest_path(
    know: NDArray[np.uint8],
    visited: NDArray[np.uint8] | None,
    h: int,
    w: int,
    src: int,
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
) -> tuple[int, int]:
    """Path from ``src`` to the nearest goal cell: unknown (``visited`` is ``None``) or
    known free and not visited (``visited`` given), through known-free cells (visited ones
    only, in the second case).

    Returns ``(goal, m)`` with the plan in ``queue[:m]`` (its last cell is ``goal``), or
    ``(-1, 0)`` when no goal cell can be reached. The search marks the cells lying on some
    shortest path (walking back from the goal over the labels) and walks forward among them,
    so the plan is the one :func:`~gridcover.planners._search.point.shortest_path` would give.
    """
    base = new_base(lab, ctr, h * w)
    head = 0
    tail = 1
    queue[0] = src
    lab[src] = base
    best = -1
    best_v = 2147483647
    v = base
    while head < tail:
        i = queue[head]
        head += 1
        v = lab[i] + 1
        if v > best_v:
            break
        for k in range(4):
            j = neighbour4(h, w, i, k)
            if j < 0 or lab[j] >= base:
                continue
            kj = know[j]
            if visited is None:
                if kj == _FREE:
                    lab[j] = v
                    queue[tail] = j
                    tail += 1
                elif kj == _UNKNOWN:
                    lab[j] = v
                    if v < best_v or (v == best_v and j < best):
                        best = j
                        best_v = v
            else:
                if kj != _FREE:
                    continue
                lab[j] = v
                if visited[j] == 0:
                    if v < best_v or (v == best_v and j < best):
                        best = j
                        best_v = v
                else:
                    queue[tail] = j
                    tail += 1
    ctr[2] += tail
    ctr[3] = max(ctr[3], v)  # BFS labels never exceed the last level's
    if best < 0:
        return -1, 0
    length = best_v - base
    dag_walk(h, w, src, best, length, base, lab, queue)
    return best, length
