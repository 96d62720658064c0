"""The searches' shared scratch, and the two ways a path is read off a search's labels.

Every search works on the agent's knowledge array only (never the truth). A cell is
*passable* for planning (:func:`passable`) when it is not known unsafe and not proved
unreachable: known-free and unknown cells both are, since every step is sensed before it is
taken.

Tie-break (all planners): among the shortest paths, the one whose sequence of cells is
lexicographically smallest by paper id — at every step the neighbour with the smallest id
that is still on a shortest path, i.e. the order up, left, right, down
(:data:`gridcover.motion.TIE_ORDER`).

Scratch (:func:`new_scratch`) is allocated once per run and reused by every search:

* ``lab`` (int32 per cell) holds ``base + distance`` for the cells the current search
  labelled; a search takes a fresh ``base`` above every label written so far
  (:func:`new_base`), so nothing is ever cleared and a search costs what it explores, not
  the grid's size;
* ``queue`` (int32 per cell) is the BFS queue; after a successful search the plan is written
  into its front, so a plan needs no memory of its own (the simulator walks it from there);
* ``ctr`` (int64): ``[base, searches, cells labelled, highest label]``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit_noalloc
from gridcover.motion import neighbour_rc

__all__ = [
    "LABEL_CEILING",
    "dag_walk",
    "mark_unreachable",
    "new_base",
    "new_scratch",
    "next_labelled",
    "passable",
    "walk_down",
]

_UNKNOWN = K.UNKNOWN
_FREE = K.FREE
_UNREACHABLE = K.UNREACHABLE
LABEL_CEILING = 2_000_000_000


def new_scratch(n: int) -> tuple[NDArray[np.int32], NDArray[np.int32], NDArray[np.int64]]:
    """``(lab, queue, ctr)`` for a grid of ``n`` cells.

    Made by numpy, not in compiled code: numpy's zeros come from ``calloc``, so the pages of
    ``lab`` cost nothing until a search labels cells on them (numba's ``np.zeros`` writes
    them all).
    """
    return np.zeros(n, np.int32), np.empty(n, np.int32), np.zeros(4, np.int64)


@jit_noalloc
def passable(know: NDArray[np.uint8], i: int) -> bool:
    k = know[i]
    return bool(k == _FREE or k == _UNKNOWN)


@jit_noalloc
def new_base(lab: NDArray[np.int32], ctr: NDArray[np.int64], n_cells: int) -> int:
    base = ctr[3] + 1
    if base + n_cells + 2 >= LABEL_CEILING:
        for q in range(lab.shape[0]):
            lab[q] = 0
        ctr[3] = 0
        base = 1
    ctr[0] = base
    ctr[1] += 1
    return int(base)


@jit_noalloc
def next_labelled(lab: NDArray[np.int32], h: int, w: int, cur: int, want: int) -> int:
    """The first 4-neighbour of ``cur`` in the tie-break order (up, left, right, down) whose
    label is ``want``; the caller knows one is (the last is taken without a look)."""
    r = cur // w
    c = cur - r * w
    for k in range(3):
        j = neighbour_rc(h, w, cur, r, c, k)
        if j >= 0 and lab[j] == want:
            return j
    return cur + w


@jit_noalloc
def walk_down(
    h: int, w: int, src: int, lab: NDArray[np.int32], queue: NDArray[np.int32], length: int
) -> None:
    """Write into ``queue[:length]`` the walk from ``src`` taking, at each step, the
    smallest-id neighbour whose label is one less (labels = distance to the target)."""
    cur = src
    for s in range(length):
        cur = next_labelled(lab, h, w, cur, lab[cur] - 1)
        queue[s] = cur


@jit_noalloc
def dag_walk(
    h: int,
    w: int,
    src: int,
    goal: int,
    length: int,
    base: int,
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
) -> None:
    """The lexicographically smallest shortest path from ``src`` to ``goal`` into
    ``queue[:length]``, from a forward search's labels (``base`` + distance from ``src``,
    exact on every shortest path).

    First the cells on some shortest path are marked — walking back from the goal to
    neighbours labelled one lower, negating their labels (``-label - 1``); then the walk goes
    forwards from ``src``, at each step to the smallest-id marked neighbour one further.
    """
    lab[goal] = -(base + length) - 1
    queue[0] = goal
    head = 0
    tail = 1
    while head < tail:
        i = queue[head]
        head += 1
        want = -lab[i] - 2  # the label one lower
        if want <= base:
            continue  # the next cell down is src itself
        r = i // w
        c = i - r * w
        for k in range(4):
            j = neighbour_rc(h, w, i, r, c, k)
            if j >= 0 and lab[j] == want:
                lab[j] = -want - 1
                queue[tail] = j
                tail += 1
    cur = src
    for s in range(length):
        cur = next_labelled(lab, h, w, cur, -(base + s + 1) - 1)
        queue[s] = cur


@jit_noalloc
def mark_unreachable(know: NDArray[np.uint8], queue: NDArray[np.int32], k: int) -> None:
    """Mark the unknown cells among ``queue[:k]`` (a failed search's region) unreachable."""
    for q in range(k):
        i = queue[q]
        if know[i] == _UNKNOWN:
            know[i] = _UNREACHABLE
