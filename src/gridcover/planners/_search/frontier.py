"""The frontier index, and the nearest unknown cell found through it (TRACC's final sweep).

The *frontier* is the set of unknown cells next to a known-free cell: exactly the unknown
cells the agent can reach next. :func:`frontier_new` makes a bucket index of them that a
planner keeps up to date as it senses; :func:`nearest_frontier_path` answers "the nearest
unknown cell by path, and the way there" — what
:func:`~gridcover.planners._search.nearest.nearest_path` answers — by an A* towards the
Manhattan-nearest frontier cells, exploring the cells near the shortest path instead of a
whole disc.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit, jit_noalloc
from gridcover.planners._search.nearest import nearest_path
from gridcover.planners._search.scratch import dag_walk, new_base

__all__ = [
    "FRONTIER_BUCKET",
    "frontier_add",
    "frontier_new",
    "frontier_reserve",
    "frontier_within",
    "nearest_frontier_path",
    "nearest_goal_astar",
]

_UNKNOWN = K.UNKNOWN
_FREE = K.FREE

FRONTIER_BUCKET = 16  # cells per side of a bucket of the frontier index


@jit
def frontier_new(
    h: int, w: int, capacity: int
) -> tuple[NDArray[np.int32], NDArray[np.int32], NDArray[np.int32], NDArray[np.int64]]:
    """An empty index of frontier cells: ``(head, nxt, cell, meta)``.

    Buckets of ``FRONTIER_BUCKET``² cells, each a linked list (``head`` per bucket, ``nxt``
    and ``cell`` per entry). ``meta`` = ``[entries used, bucket rows, bucket cols]``.
    Entries whose cell has been sensed are unlinked lazily, when a query meets them.
    """
    b = FRONTIER_BUCKET
    nbr = (h + b - 1) // b
    nbc = (w + b - 1) // b
    meta = np.zeros(3, np.int64)
    meta[1] = nbr
    meta[2] = nbc
    head = np.full(nbr * nbc, -1, np.int32)
    cap = max(16, capacity)
    return head, np.empty(cap, np.int32), np.empty(cap, np.int32), meta


@jit_noalloc
def frontier_add(
    head: NDArray[np.int32],
    nxt: NDArray[np.int32],
    cell: NDArray[np.int32],
    meta: NDArray[np.int64],
    w: int,
    i: int,
) -> None:
    """Add cell ``i``. The caller keeps room for it (:func:`frontier_reserve`)."""
    k = meta[0]
    r = i // w
    c = i - r * w
    bkt = (r // FRONTIER_BUCKET) * meta[2] + c // FRONTIER_BUCKET
    cell[k] = i
    nxt[k] = head[bkt]
    head[bkt] = k
    meta[0] = k + 1


@jit
def frontier_reserve(
    nxt: NDArray[np.int32], cell: NDArray[np.int32], meta: NDArray[np.int64], extra: int
) -> tuple[NDArray[np.int32], NDArray[np.int32]]:
    """Entry arrays with room for ``extra`` more entries (grown ×2 when needed).

    Kept apart from :func:`frontier_add`: reassigning arrays inside a hot compiled loop
    costs reference counting on every iteration, so growth happens between trips.
    """
    k = meta[0]
    if k + extra <= nxt.shape[0]:
        return nxt, cell
    cap = max(2 * nxt.shape[0], k + extra)
    n2 = np.empty(cap, np.int32)
    c2 = np.empty(cap, np.int32)
    for q in range(k):
        n2[q] = nxt[q]
        c2[q] = cell[q]
    return n2, c2


@jit_noalloc
def frontier_within(
    know: NDArray[np.uint8],
    head: NDArray[np.int32],
    nxt: NDArray[np.int32],
    cell: NDArray[np.int32],
    meta: NDArray[np.int64],
    w: int,
    src: int,
    radius: int,
    out: NDArray[np.int32],
) -> tuple[int, int]:
    """Unknown frontier cells within Manhattan ``radius`` of ``src``, into ``out``.

    With ``radius < 0``, finds the Manhattan-nearest one instead. Returns ``(count,
    nearest Manhattan distance)``; ``count`` is ``-1`` if ``out`` is too small, and the
    distance is -1 if the index holds no unknown cell at all. Sensed entries met on the way
    are unlinked.
    """
    b = FRONTIER_BUCKET
    nbr = meta[1]
    nbc = meta[2]
    sr = src // w
    sc = src - sr * w
    br = sr // b
    bc = sc // b
    best = 2147483647
    count = 0
    ring = 0
    max_ring = max(nbr, nbc)
    while ring <= max_ring:
        # the cells of ring `ring` are at least (ring - 1) * b + 1 away
        lower = (ring - 1) * b + 1 if ring > 0 else 0
        if radius < 0 and lower > best:
            break
        if radius >= 0 and lower > radius:
            break
        for rr in range(br - ring, br + ring + 1):
            if rr < 0 or rr >= nbr:
                continue
            step = 1 if (rr == br - ring or rr == br + ring) else 2 * ring
            cc = bc - ring
            while cc <= bc + ring:
                if 0 <= cc < nbc:
                    bkt = rr * nbc + cc
                    prev = -1
                    e = head[bkt]
                    while e >= 0:
                        i = cell[e]
                        nx = nxt[e]
                        if know[i] != _UNKNOWN:  # sensed (or unreachable): unlink
                            if prev < 0:
                                head[bkt] = nx
                            else:
                                nxt[prev] = nx
                        else:
                            r = i // w
                            d = abs(r - sr) + abs(i - r * w - sc)
                            if d < best:
                                best = d
                            if radius >= 0 and d <= radius:
                                if count < out.shape[0]:
                                    out[count] = i
                                count += 1
                            prev = e
                        e = nx
                cc += step if step > 0 else 1
        ring += 1
    if best == 2147483647:
        return 0, -1
    if count > out.shape[0]:
        return -1, best
    return count, best


@jit_noalloc
def _box_h(box: NDArray[np.int64], r: int, c: int) -> int:
    best = 2147483647
    for b in range(4):
        if box[b, 1] < 0:
            continue
        dr = max(0, box[b, 0] - r, r - box[b, 1])
        dc = max(0, box[b, 2] - c, c - box[b, 3])
        if dr + dc < best:
            best = dr + dc
    return best


@jit
def nearest_goal_astar(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    src: int,
    goals: NDArray[np.int32],
    k_goals: int,
    radius: int,
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
) -> tuple[int, int]:
    """The unknown cell nearest to ``src`` through known-free cells, among ``goals[:k]``.

    A* forwards from ``src`` over known-free cells, with ``h`` = the L1 distance to the
    nearest of four boxes bounding the goals quadrant by quadrant (a consistent lower bound
    on the distance to the nearest goal), until every cell with ``f`` at most the optimum
    is expanded; ties to the smallest id. Then the plan is the lexicographically smallest
    shortest path, as :func:`~gridcover.planners._search.nearest.nearest_path` gives it, in
    ``queue[:m]``.

    The open list is three buckets (``f`` grows by 0, 1 or 2 a move, so open cells have ``f``
    in ``F..F+2``), kept as stacks in three thirds of ``queue``.

    Returns ``(goal, m)``; ``goal`` is -1 if no goal can be reached, -2 if a bucket
    outgrew its third of ``queue`` (the caller then uses the breadth-first search). The caller must
    check the answer's distance ``m`` against ``radius`` (the goals must be every frontier
    cell within that Manhattan radius): ``m <= radius`` proves it is the global nearest.
    """
    base = new_base(lab, ctr, h * w)
    sr = src // w
    sc = src - sr * w
    # h = L1 distance to the nearest of four boxes, each bounding the goals of one quadrant
    # around src: a lower bound on the distance to every goal, 1-Lipschitz (consistent),
    # and O(1) to evaluate
    box = np.empty((4, 4), np.int64)  # rmin, rmax, cmin, cmax
    box[:, 0] = 2147483647
    box[:, 1] = -1
    box[:, 2] = 2147483647
    box[:, 3] = -1
    for q in range(k_goals):
        r = goals[q] // w
        c = goals[q] - r * w
        b = (2 if r < sr else 0) + (1 if c < sc else 0)
        box[b, 0] = min(box[b, 0], r)
        box[b, 1] = max(box[b, 1], r)
        box[b, 2] = min(box[b, 2], c)
        box[b, 3] = max(box[b, 3], c)
    h0 = _box_h(box, sr, sc)
    lab[src] = base
    third = (h * w) // 3
    if third < 4:
        return -2, 0
    t0 = 0  # the tops of the three stacks: bucket b holds the cells with f % 3 == b
    t1 = 0
    t2 = 0
    f_cur = h0
    b0 = f_cur % 3
    queue[b0 * third] = src
    if b0 == 0:
        t0 = 1
    elif b0 == 1:
        t1 = 1
    else:
        t2 = 1
    best = -1
    best_g = 2147483647
    gmax = 0
    labelled = 1
    while True:
        b = f_cur % 3
        top = t0 if b == 0 else (t1 if b == 1 else t2)
        if top == 0:
            if t0 == 0 and t1 == 0 and t2 == 0:
                break
            f_cur += 1
            if f_cur > best_g:
                break
            continue
        top -= 1
        i = queue[b * third + top]
        if b == 0:
            t0 = top
        elif b == 1:
            t1 = top
        else:
            t2 = top
        g = lab[i] - base
        r = i // w
        c = i - r * w
        if g + _box_h(box, r, c) != f_cur:
            continue  # stale entry
        ng = g + 1
        for k in range(4):
            if k == 0:
                if r == 0:
                    continue
                j = i - w
                rj = r - 1
                cj = c
            elif k == 1:
                if c == 0:
                    continue
                j = i - 1
                rj = r
                cj = c - 1
            elif k == 2:
                if c == w - 1:
                    continue
                j = i + 1
                rj = r
                cj = c + 1
            else:
                if r == h - 1:
                    continue
                j = i + w
                rj = r + 1
                cj = c
            kj = know[j]
            lj = lab[j]
            if lj >= base and lj - base <= ng:
                continue
            if kj == _UNKNOWN:
                if abs(rj - sr) + abs(cj - sc) > radius:
                    continue  # not one of the goals (those are all within the radius)
                if lj < base:
                    labelled += 1
                lab[j] = base + ng
                if ng > gmax:
                    gmax = ng
                if ng < best_g or (ng == best_g and j < best):
                    best = j
                    best_g = ng
            elif kj == _FREE:
                if lj < base:
                    labelled += 1
                lab[j] = base + ng
                if ng > gmax:
                    gmax = ng
                bj = (ng + _box_h(box, rj, cj)) % 3
                if bj == 0:
                    if t0 == third:
                        ctr[3] = max(ctr[3], base + gmax)
                        return -2, 0
                    queue[t0] = j
                    t0 += 1
                elif bj == 1:
                    if t1 == third:
                        ctr[3] = max(ctr[3], base + gmax)
                        return -2, 0
                    queue[third + t1] = j
                    t1 += 1
                else:
                    if t2 == third:
                        ctr[3] = max(ctr[3], base + gmax)
                        return -2, 0
                    queue[2 * third + t2] = j
                    t2 += 1
    ctr[2] += labelled
    ctr[3] = max(ctr[3], base + gmax)  # every label written is at most base + gmax
    if best < 0:
        return -1, 0
    dag_walk(h, w, src, best, best_g, base, lab, queue)
    return best, best_g


@jit
def nearest_frontier_path(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    src: int,
    head: NDArray[np.int32],
    nxt: NDArray[np.int32],
    cell: NDArray[np.int32],
    meta: NDArray[np.int64],
    goals: NDArray[np.int32],
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
) -> tuple[int, int]:
    """What :func:`~gridcover.planners._search.nearest.nearest_path` returns, found through
    the frontier index.

    The index must hold every unknown cell next to a known-free cell. The Manhattan-nearest
    frontier cell sets a first radius; :func:`nearest_goal_astar` towards every frontier
    cell within it finds the nearest by path; if that is farther than the radius, the
    radius grows to it and the search is repeated, so the answer is exact. With too many
    candidates in the radius it falls back to the breadth-first search.

    Returns ``(goal, m)`` with the plan in ``queue[:m]``; ``goal`` is -1 when no unknown
    cell can be reached.
    """
    k, near = frontier_within(know, head, nxt, cell, meta, w, src, -1, goals)
    if near < 0:
        return nearest_path(know, None, h, w, src, lab, queue, ctr)
    radius = near + near // 4 + 2
    while True:
        k, near = frontier_within(know, head, nxt, cell, meta, w, src, radius, goals)
        if k < 0:  # too many candidates: plain breadth-first search
            return nearest_path(know, None, h, w, src, lab, queue, ctr)
        goal, m = nearest_goal_astar(know, h, w, src, goals, k, radius, lab, queue, ctr)
        if goal < 0:  # -2: a bucket outgrew its room; -1: cannot happen with a true index
            return nearest_path(know, None, h, w, src, lab, queue, ctr)
        if m <= radius:
            return goal, m
        radius = m
