"""Point-to-point: the shortest passable path between two cells, with the shared tie-break.

:func:`shortest_path` is an A* with the Manhattan heuristic and a two-bucket open list;
:func:`bfs_path` is the plain breadth-first search it must agree with (the reference, and
the fallback). See :mod:`gridcover.planners._search.scratch` for the rules and the scratch.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gridcover._jit import jit_noalloc
from gridcover.motion import TIE_DC, TIE_DR, neighbour_rc
from gridcover.planners._search.scratch import new_base, passable, walk_down

__all__ = [
    "NO_LIMIT",
    "bfs_path",
    "bucket_other_empty",
    "bucket_pop",
    "bucket_push",
    "short_cases",
    "shortest_path",
    "shortest_path_within",
]

#: ``shortest_path_within``'s limit for none
NO_LIMIT = 2147483646


@jit_noalloc
def bfs_path(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    src: int,
    dst: int,
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
) -> int:
    """:func:`shortest_path` by plain breadth-first search (the reference, and the fallback).

    A search backwards from ``dst`` that stops as soon as it labels ``src``, then a walk
    forwards from ``src`` taking the smallest-id neighbour one step closer. Same arguments
    and return value as :func:`shortest_path`.
    """
    if src == dst or not passable(know, dst):
        return 0
    base = new_base(lab, ctr, h * w)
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
        for k in range(4):
            j = neighbour_rc(h, w, i, r, c, k)
            if j < 0 or lab[j] >= base:
                continue
            if j == src:
                lab[j] = v
                found = True
                break
            if passable(know, j):
                lab[j] = v
                queue[tail] = j
                tail += 1
        if found:
            break
    ctr[2] += tail
    ctr[3] = max(ctr[3], v)  # BFS labels never exceed the last level's
    if not found:
        return -tail
    length = int(lab[src] - base)
    walk_down(h, w, src, lab, queue, length)
    return length


@jit_noalloc
def manhattan(i: int, w: int, sr: int, sc: int) -> int:
    r = i // w
    c = i - r * w
    return abs(r - sr) + abs(c - sc)


@jit_noalloc
def route3(
    know: NDArray[np.uint8], queue: NDArray[np.int32], a: int, b: int, c: int, d: int
) -> int:
    if passable(know, a) and passable(know, b) and passable(know, c):
        queue[0] = a
        queue[1] = b
        queue[2] = c
        queue[3] = d
        return 4
    return 0


@jit_noalloc
def short_cases(
    know: NDArray[np.uint8], h: int, w: int, src: int, dst: int, queue: NDArray[np.int32]
) -> int:
    """The shortest paths that need no search: a neighbour; two cells along a row or column
    (straight, or — with the cell between unsafe — the two 4-move bypasses, the one with
    the smaller ids first). Returns the plan length in ``queue``, or 0 to search.

    These are exactly the lexicographically smallest shortest paths: with the straight cell
    blocked, a path of 4 moves must step sideways first and back last, and only the two
    bypasses do.
    """
    sr = src // w
    sc = src - sr * w
    dr = dst // w - sr
    dc = dst - (sr + dr) * w - sc
    if abs(dr) + abs(dc) == 1:
        queue[0] = dst
        return 1
    if dr == 0 and (dc == 2 or dc == -2):
        s = 1 if dc > 0 else -1
        mid = src + s
        if passable(know, mid):
            queue[0] = mid
            queue[1] = dst
            return 2
        if sr > 0:
            m = route3(know, queue, src - w, src - w + s, src - w + 2 * s, dst)
            if m:
                return m
        if sr < h - 1:
            return route3(know, queue, src + w, src + w + s, src + w + 2 * s, dst)
        return 0
    if dc == 0 and (dr == 2 or dr == -2):
        s = w if dr > 0 else -w
        mid = src + s
        if passable(know, mid):
            queue[0] = mid
            queue[1] = dst
            return 2
        if sc > 0:
            m = route3(know, queue, src - 1, src - 1 + s, src - 1 + 2 * s, dst)
            if m:
                return m
        if sc < w - 1:
            return route3(know, queue, src + 1, src + 1 + s, src + 1 + 2 * s, dst)
        return 0
    return 0


@jit_noalloc
def bucket_pop(
    queue: NDArray[np.int32], top0: int, top1: int, cur: int, n_cells: int
) -> tuple[int, int, int]:
    """The two-bucket open list of the A* searches (``shortest_path_within``,
    :func:`~gridcover.planners._search.far.far_frontier_path`): every move changes ``f`` by 0
    or 2, so the open cells are two stacks, the current ``f``'s and the next one's, at the two
    ends of ``queue`` (stack 0 grows up from ``queue[0]``, stack 1 down from
    ``queue[n_cells - 1]``). Pop the current stack ``cur``: ``(cell, top0, top1)``, cell -1
    when that stack is empty."""
    if cur == 0:
        if top0 == 0:
            return -1, top0, top1
        return int(queue[top0 - 1]), top0 - 1, top1
    if top1 == n_cells - 1:
        return -1, top0, top1
    return int(queue[top1 + 1]), top0, top1 + 1


@jit_noalloc
def bucket_push(
    queue: NDArray[np.int32], top0: int, top1: int, cur: int, j: int, same: bool
) -> tuple[int, int]:
    """Push ``j`` on the current stack ``cur`` (``same``: its ``f`` is the current one) or on
    the other (``f`` + 2): ``(top0, top1)`` (:func:`bucket_pop`)."""
    if (cur == 0) == same:
        queue[top0] = j
        return top0 + 1, top1
    queue[top1] = j
    return top0, top1 - 1


@jit_noalloc
def bucket_other_empty(top0: int, top1: int, cur: int, n_cells: int) -> bool:
    """Whether the stack other than ``cur`` is empty too (:func:`bucket_pop`)."""
    return bool(top1 == n_cells - 1) if cur == 0 else bool(top0 == 0)


@jit_noalloc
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
    """Shortest passable path from ``src`` to ``dst`` (flat indices), lexicographic ties:
    :func:`shortest_path_within` with no limit. Returns ``m``: the plan is ``queue[:m]``;
    0 if ``dst`` is ``src`` or not passable; ``-k`` if ``dst`` cannot be reached, with the
    ``k`` cells of its passable region in ``queue[:k]``."""
    return shortest_path_within(know, h, w, src, dst, lab, queue, ctr, NO_LIMIT)


@jit_noalloc
def shortest_path_within(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    src: int,
    dst: int,
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
    limit: int,
) -> int:
    """Shortest passable path from ``src`` to ``dst`` (flat indices), lexicographic ties.

    An A* search backwards from ``dst`` toward ``src`` with the Manhattan distance as its
    (consistent) heuristic. Every move changes ``f = g + h`` by 0 or 2, so the open list is
    two buckets, kept as stacks at the two ends of ``queue``. The search goes on until every
    cell with ``f`` at most the optimum is expanded: then every cell on every shortest path
    carries its exact distance to ``dst``, and the walk forwards from ``src`` (smallest-id
    neighbour one step closer) gives exactly the path :func:`bfs_path` gives, while
    labelling only the cells near the shortest paths instead of a whole disc.

    Returns ``m``. On success the plan — the cells after ``src`` up to and including
    ``dst`` — is ``queue[:m]``. ``m == 0`` means ``dst`` is ``src`` or not passable. If
    ``dst`` cannot be reached ``m`` is ``-k``: the ``k`` cells of ``dst``'s passable region
    are in ``queue[:k]`` (so the caller can mark them unreachable). With a ``limit`` the
    search stops as soon as every path is proved longer (``f`` is a lower bound) and returns
    ``limit + 1``, with no plan: a caller that takes only short paths pays for short
    searches, and gets the same answer for every path it takes.
    """
    if src == dst or not passable(know, dst):
        return 0
    m = short_cases(know, h, w, src, dst, queue)
    if m > 0:
        return m
    n_cells = h * w
    base = new_base(lab, ctr, n_cells)
    sr = src // w
    sc = src - sr * w
    # stack 0 grows up from queue[0], stack 1 grows down from queue[n_cells - 1]
    top0 = 0
    top1 = n_cells - 1
    cur_stack = 0
    f_cur = manhattan(dst, w, sr, sc)
    if f_cur > limit:
        return limit + 1
    lab[dst] = base
    queue[0] = dst
    top0 = 1
    best = 2147483647  # g of src once labelled
    gmax = 0
    labelled = 1
    while True:
        i, top0, top1 = bucket_pop(queue, top0, top1, cur_stack, n_cells)
        if i < 0:
            if bucket_other_empty(top0, top1, cur_stack, n_cells):
                break
            f_cur += 2
            cur_stack = 1 - cur_stack
            if f_cur > best:
                break
            if f_cur > limit:  # every path is longer than the caller takes
                ctr[2] += labelled
                ctr[3] = max(ctr[3], base + max(gmax, best if best < 2147483647 else 0))
                return limit + 1
            continue
        g = lab[i] - base
        r = i // w
        c = i - r * w
        if g + abs(r - sr) + abs(c - sc) != f_cur:
            continue  # stale: relabelled with a smaller g since it was pushed
        ng = g + 1
        for k in range(4):
            j = neighbour_rc(h, w, i, r, c, k)
            if j < 0:
                continue
            hj = abs(r + TIE_DR[k] - sr) + abs(c + TIE_DC[k] - sc)
            if j == src:
                if ng < best:
                    best = ng
                    lab[j] = base + ng
                continue
            if not passable(know, j):
                continue
            lj = lab[j]
            if lj >= base and lj - base <= ng:
                continue
            if lj < base:
                labelled += 1
            lab[j] = base + ng
            if ng > gmax:
                gmax = ng
            if top0 > top1:
                # the two stacks met (only if many cells are relabelled): redo by plain BFS
                ctr[3] = max(ctr[3], base + max(gmax, best if best < 2147483647 else 0))
                return bfs_path(know, h, w, src, dst, lab, queue, ctr)
            top0, top1 = bucket_push(queue, top0, top1, cur_stack, j, ng + hj == f_cur)
    ctr[2] += labelled
    if best == 2147483647:
        ctr[3] = max(ctr[3], base + gmax)
        # collect dst's region (every cell this search labelled) for the caller
        tail = 1
        head = 0
        queue[0] = dst
        lab[dst] = -lab[dst] - 1
        while head < tail:
            i = queue[head]
            head += 1
            r = i // w
            c = i - r * w
            for k in range(4):
                j = neighbour_rc(h, w, i, r, c, k)
                if j >= 0 and lab[j] >= base:
                    lab[j] = -lab[j] - 1
                    queue[tail] = j
                    tail += 1
        return -tail
    ctr[3] = max(ctr[3], base + max(gmax, best))
    walk_down(h, w, src, lab, queue, best)
    return best
