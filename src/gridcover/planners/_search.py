"""Compiled grid searches shared by the planners: bounded BFS with a stated tie-break.

Every search works on the agent's knowledge array only (never the truth). A cell is
*passable* for planning when it is not known unsafe and not proved unreachable: known-free
and unknown cells both are, since every step is sensed before it is taken.

Tie-break (all planners): among the shortest paths, the one whose sequence of cells is
lexicographically smallest by paper id — at every step the neighbour with the smallest id
that is still on a shortest path, i.e. the order up, left, right, down.

Scratch (:func:`new_scratch`) is allocated once per run and reused by every search:

* ``lab`` (int32 per cell) holds ``base + distance`` for the cells the current search
  labelled; a search takes a fresh ``base`` above every label written so far, so nothing is
  ever cleared and a search costs what it explores, not the grid's size;
* ``queue`` (int32 per cell) is the BFS queue; after a successful search the plan is written
  into its front, so a plan needs no memory of its own;
* ``ctr`` (int64): ``[base, searches, cells labelled, highest label]``.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from gridcover import knowledge as K

__all__ = ["mark_unreachable", "nearest_unknown_path", "new_scratch", "shortest_path"]

_UNKNOWN = K.UNKNOWN
_FREE = K.FREE
_UNREACHABLE = K.UNREACHABLE
_LABEL_CEILING = 2_000_000_000


@njit(cache=True)
def new_scratch(n: int) -> tuple[NDArray[np.int32], NDArray[np.int32], NDArray[np.int64]]:
    """``(lab, queue, ctr)`` for a grid of ``n`` cells."""
    ctr = np.zeros(4, np.int64)
    ctr[3] = 0
    return np.zeros(n, np.int32), np.empty(n, np.int32), ctr


@njit(cache=True, inline="always")
def _passable(know: NDArray[np.uint8], i: int) -> bool:
    k = know[i]
    return bool(k == _FREE or k == _UNKNOWN)


@njit(cache=True)
def _new_base(lab: NDArray[np.int32], ctr: NDArray[np.int64], n_cells: int) -> int:
    base = ctr[3] + 1
    if base + n_cells + 2 >= _LABEL_CEILING:
        lab[:] = 0
        ctr[3] = 0
        base = 1
    ctr[0] = base
    ctr[1] += 1
    return int(base)


@njit(cache=True)
def _walk_down(
    h: int, w: int, src: int, lab: NDArray[np.int32], queue: NDArray[np.int32], length: int
) -> None:
    """Write into ``queue[:length]`` the walk from ``src`` taking, at each step, the
    smallest-id neighbour whose label is one less (labels = distance to the target)."""
    cur = src
    for s in range(length):
        want = lab[cur] - 1
        r = cur // w
        c = cur - r * w
        if r > 0 and lab[cur - w] == want:
            nxt = cur - w
        elif c > 0 and lab[cur - 1] == want:
            nxt = cur - 1
        elif c < w - 1 and lab[cur + 1] == want:
            nxt = cur + 1
        else:
            nxt = cur + w
        queue[s] = nxt
        cur = nxt


@njit(cache=True)
def shortest_path(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    src: int,
    dst: int,
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
) -> int:
    """Shortest passable path from ``src`` to ``dst`` (flat indices).

    A breadth-first search backwards from ``dst`` that stops as soon as it labels ``src``,
    then a walk forwards from ``src`` taking the smallest-id neighbour one step closer.

    Returns ``m``. On success the plan — the cells after ``src`` up to and including
    ``dst`` — is ``queue[:m]``. ``m == 0`` means ``dst`` is ``src`` or not passable. If
    ``dst`` cannot be reached ``m`` is ``-k``: the ``k`` cells of ``dst``'s passable region
    are in ``queue[:k]`` (so the caller can mark them unreachable).
    """
    if src == dst or not _passable(know, dst):
        return 0
    base = _new_base(lab, ctr, h * w)
    head = 0
    tail = 1
    queue[0] = dst
    lab[dst] = base
    found = False
    v = base
    while head < tail:
        i = queue[head]
        head += 1
        v = lab[i] + 1
        r = i // w
        c = i - r * w
        if r > 0:
            j = i - w
            if lab[j] < base:
                if j == src:
                    lab[j] = v
                    found = True
                    break
                if _passable(know, j):
                    lab[j] = v
                    queue[tail] = j
                    tail += 1
        if c > 0:
            j = i - 1
            if lab[j] < base:
                if j == src:
                    lab[j] = v
                    found = True
                    break
                if _passable(know, j):
                    lab[j] = v
                    queue[tail] = j
                    tail += 1
        if c < w - 1:
            j = i + 1
            if lab[j] < base:
                if j == src:
                    lab[j] = v
                    found = True
                    break
                if _passable(know, j):
                    lab[j] = v
                    queue[tail] = j
                    tail += 1
        if r < h - 1:
            j = i + w
            if lab[j] < base:
                if j == src:
                    lab[j] = v
                    found = True
                    break
                if _passable(know, j):
                    lab[j] = v
                    queue[tail] = j
                    tail += 1
    ctr[2] += tail
    ctr[3] = max(ctr[3], v)  # BFS labels never exceed the last level's
    if not found:
        return -tail
    length = lab[src] - base
    _walk_down(h, w, src, lab, queue, length)
    return length


@njit(cache=True)
def mark_unreachable(know: NDArray[np.uint8], queue: NDArray[np.int32], k: int) -> None:
    """Mark the unknown cells among ``queue[:k]`` (a failed search's region) unreachable."""
    for q in range(k):
        i = queue[q]
        if know[i] == _UNKNOWN:
            know[i] = _UNREACHABLE


@njit(cache=True)
def nearest_unknown_path(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    src: int,
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
) -> tuple[int, int]:
    """Path to the unknown cell nearest to ``src`` through known-free cells.

    Nearest by path length, ties to the smallest id. Returns ``(goal, m)`` with the plan in
    ``queue[:m]`` (its last cell is ``goal``), or ``(-1, 0)`` when no unknown cell can be
    reached. The plan is the same lexicographically smallest shortest path that
    :func:`shortest_path` would give: the search marks the cells lying on some shortest path
    (walking back from the goal over the labels) and walks forward among them.
    """
    base = _new_base(lab, ctr, h * w)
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
        r = i // w
        c = i - r * w
        if r > 0:
            j = i - w
            if lab[j] < base:
                kj = know[j]
                if kj == _FREE:
                    lab[j] = v
                    queue[tail] = j
                    tail += 1
                elif kj == _UNKNOWN:
                    lab[j] = v
                    if v < best_v or (v == best_v and j < best):
                        best = j
                        best_v = v
        if c > 0:
            j = i - 1
            if lab[j] < base:
                kj = know[j]
                if kj == _FREE:
                    lab[j] = v
                    queue[tail] = j
                    tail += 1
                elif kj == _UNKNOWN:
                    lab[j] = v
                    if v < best_v or (v == best_v and j < best):
                        best = j
                        best_v = v
        if c < w - 1:
            j = i + 1
            if lab[j] < base:
                kj = know[j]
                if kj == _FREE:
                    lab[j] = v
                    queue[tail] = j
                    tail += 1
                elif kj == _UNKNOWN:
                    lab[j] = v
                    if v < best_v or (v == best_v and j < best):
                        best = j
                        best_v = v
        if r < h - 1:
            j = i + w
            if lab[j] < base:
                kj = know[j]
                if kj == _FREE:
                    lab[j] = v
                    queue[tail] = j
                    tail += 1
                elif kj == _UNKNOWN:
                    lab[j] = v
                    if v < best_v or (v == best_v and j < best):
                        best = j
                        best_v = v
    ctr[2] += tail
    ctr[3] = max(ctr[3], v)  # BFS labels never exceed the last level's
    if best < 0:
        return -1, 0
    # mark the cells on some shortest src->best path: negate their labels (-label - 1),
    # walking back from the goal to cells one label lower
    length = best_v - base
    lab[best] = -best_v - 1
    queue[0] = best
    head = 0
    tail = 1
    while head < tail:
        i = queue[head]
        head += 1
        want = -lab[i] - 2  # label one lower
        if want <= base:
            continue  # the next cell down is src itself
        r = i // w
        c = i - r * w
        if r > 0 and lab[i - w] == want:
            lab[i - w] = -want - 1
            queue[tail] = i - w
            tail += 1
        if c > 0 and lab[i - 1] == want:
            lab[i - 1] = -want - 1
            queue[tail] = i - 1
            tail += 1
        if c < w - 1 and lab[i + 1] == want:
            lab[i + 1] = -want - 1
            queue[tail] = i + 1
            tail += 1
        if r < h - 1 and lab[i + w] == want:
            lab[i + w] = -want - 1
            queue[tail] = i + w
            tail += 1
    # walk forward from src among the marked cells, smallest id first
    cur = src
    for s in range(length):
        want = -(base + s + 1) - 1
        r = cur // w
        c = cur - r * w
        if r > 0 and lab[cur - w] == want:
            nxt = cur - w
        elif c > 0 and lab[cur - 1] == want:
            nxt = cur - 1
        elif c < w - 1 and lab[cur + 1] == want:
            nxt = cur + 1
        else:
            nxt = cur + w
        queue[s] = nxt
        cur = nxt
    return best, length
