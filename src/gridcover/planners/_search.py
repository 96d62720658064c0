"""Compiled grid searches shared by the planners: bounded BFS with a stated tie-break.

Every search works on the agent's knowledge array only (never the truth). A cell is
*passable* for planning when it is not known unsafe and not proved unreachable: known-free
and unknown cells both are, since every step is sensed before it is taken.

Tie-break (all planners): among the shortest paths, the one whose sequence of cells is
lexicographically smallest by paper id — at every step the neighbour with the smallest id
that is still on a shortest path, i.e. the order up, left, right, down.

The scratch arrays (``mark``, ``dist``, ``queue``) are allocated once per run and reused: a
search labels only what it touches, stamped with a fresh search number in ``ctr[0]``, so
its cost is the size of the area it explores, not the size of the grid.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from gridcover import knowledge as K

__all__ = ["Scratch", "mark_unreachable", "nearest_unknown", "new_scratch", "shortest_path"]

_UNKNOWN = K.UNKNOWN
_FREE = K.FREE
_UNREACHABLE = K.UNREACHABLE

Scratch = tuple[NDArray[np.int32], NDArray[np.int32], NDArray[np.int32], NDArray[np.int64]]


@njit(cache=True)
def new_scratch(
    n: int,
) -> tuple[NDArray[np.int32], NDArray[np.int32], NDArray[np.int32], NDArray[np.int64]]:
    """``(mark, dist, queue, ctr)`` for a grid of ``n`` cells."""
    ctr = np.zeros(4, np.int64)  # stamp, searches, cells labelled, -
    return np.zeros(n, np.int32), np.empty(n, np.int32), np.empty(n, np.int32), ctr


@njit(cache=True, inline="always")
def _passable(know: NDArray[np.uint8], i: int) -> bool:
    k = know[i]
    return bool(k == _FREE or k == _UNKNOWN)


@njit(cache=True)
def _next_stamp(mark: NDArray[np.int32], ctr: NDArray[np.int64]) -> int:
    ctr[0] += 1
    if ctr[0] >= 2147483647:
        mark[:] = 0
        ctr[0] = 1
    ctr[1] += 1  # searches run, for statistics
    return int(ctr[0])


@njit(cache=True)
def shortest_path(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    src: int,
    dst: int,
    mark: NDArray[np.int32],
    dist: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
) -> tuple[NDArray[np.int32], int]:
    """Shortest passable path from ``src`` to ``dst`` (both flat indices).

    A breadth-first search backwards from ``dst`` that stops as soon as it labels ``src``,
    then a walk forwards from ``src`` taking the smallest-id neighbour one step closer.

    Returns ``(plan, count)``. On success ``plan`` holds the cells after ``src`` up to and
    including ``dst`` and ``count`` is its length. If ``dst`` cannot be reached, ``plan`` is
    empty and ``count`` is ``-k``: the ``k`` cells of ``dst``'s passable region are in
    ``queue[:k]`` (so the caller can mark them unreachable).
    """
    if src == dst:
        return np.empty(0, np.int32), 0
    if not _passable(know, dst):
        return np.empty(0, np.int32), 0
    stamp = _next_stamp(mark, ctr)
    head = 0
    tail = 1
    queue[0] = dst
    mark[dst] = stamp
    dist[dst] = 0
    found = False
    while head < tail and not found:
        i = queue[head]
        head += 1
        d = dist[i] + 1
        r = i // w
        c = i - r * w
        for k in range(4):
            if k == 0:
                if r == 0:
                    continue
                j = i - w
            elif k == 1:
                if c == 0:
                    continue
                j = i - 1
            elif k == 2:
                if c == w - 1:
                    continue
                j = i + 1
            else:
                if r == h - 1:
                    continue
                j = i + w
            if mark[j] == stamp:
                continue
            if j == src:
                mark[j] = stamp
                dist[j] = d
                found = True
                break
            if _passable(know, j):
                mark[j] = stamp
                dist[j] = d
                queue[tail] = j
                tail += 1
    ctr[2] += tail
    if not found:
        return np.empty(0, np.int32), -tail
    length = dist[src]
    plan = np.empty(length, np.int32)
    cur = src
    for s in range(length):
        want = dist[cur] - 1
        r = cur // w
        c = cur - r * w
        nxt = -1
        if r > 0 and mark[cur - w] == stamp and dist[cur - w] == want:
            nxt = cur - w
        elif c > 0 and mark[cur - 1] == stamp and dist[cur - 1] == want:
            nxt = cur - 1
        elif c < w - 1 and mark[cur + 1] == stamp and dist[cur + 1] == want:
            nxt = cur + 1
        else:
            nxt = cur + w
        plan[s] = nxt
        cur = nxt
    return plan, length


@njit(cache=True)
def mark_unreachable(know: NDArray[np.uint8], queue: NDArray[np.int32], k: int) -> None:
    """Mark the unknown cells among ``queue[:k]`` (a failed search's region) unreachable."""
    for q in range(k):
        i = queue[q]
        if know[i] == _UNKNOWN:
            know[i] = _UNREACHABLE


@njit(cache=True)
def nearest_unknown(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    src: int,
    mark: NDArray[np.int32],
    dist: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
) -> int:
    """The unknown cell nearest to ``src`` through known-free cells, or ``-1``.

    Nearest by path length; among equally near ones, the smallest id. The search expands
    known-free cells only, so the first unknown cells it meets bound the trip.
    """
    stamp = _next_stamp(mark, ctr)
    head = 0
    tail = 1
    queue[0] = src
    mark[src] = stamp
    dist[src] = 0
    best = -1
    best_d = 2147483647
    while head < tail:
        i = queue[head]
        head += 1
        d = dist[i] + 1
        if d > best_d:
            break
        r = i // w
        c = i - r * w
        for k in range(4):
            if k == 0:
                if r == 0:
                    continue
                j = i - w
            elif k == 1:
                if c == 0:
                    continue
                j = i - 1
            elif k == 2:
                if c == w - 1:
                    continue
                j = i + 1
            else:
                if r == h - 1:
                    continue
                j = i + w
            if mark[j] == stamp:
                continue
            kj = know[j]
            if kj == _UNKNOWN:
                mark[j] = stamp
                dist[j] = d
                if d < best_d or (d == best_d and j < best):
                    best = j
                    best_d = d
            elif kj == _FREE:
                mark[j] = stamp
                dist[j] = d
                queue[tail] = j
                tail += 1
    ctr[2] += tail
    return best
