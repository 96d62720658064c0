"""A far frontier link: the unknown cell nearest as the crow flies (Manhattan), and an A* to it.

When the nearest unknown cell is far, a breadth-first search for it labels a whole disc of
known-free cells around the agent (≈ 2 d² cells for a link of d moves; on a 20 % random
1000² field the links past 1 024 cells were 1 % of TRACC+'s links and over half of the cells
its searches labelled). Here the goal is instead the *frontier* cell (unknown, next to a
known-free cell) nearest by Manhattan distance — found by looking at the rings of cells
around the agent, five reads a cell, no queue — and the way there is an A* over known-free
cells towards it, which labels the cells near one shortest path instead of a disc.

The goal is not always the one nearest by path: behind a long wall a cell near as the crow
flies may be far to walk. :func:`far_frontier_path` therefore gives up (and the caller asks
the exact search) when the way is more than ``stretch_num / stretch_den`` times the
Manhattan distance, plus 4.

Every known-free cell must be connected to the agent through known-free cells (true with the
cross sensor: it senses only the neighbours of the cells stood on), so that every frontier
cell can be reached; the caller uses this only then.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit_noalloc
from gridcover.motion import TIE_DC, TIE_DR, neighbour_rc
from gridcover.planners._search.point import bucket_other_empty, bucket_pop, bucket_push
from gridcover.planners._search.scratch import new_base, walk_down

__all__ = ["any_frontier", "far_frontier_path", "nearest_frontier_manhattan"]

_UNKNOWN = K.UNKNOWN
_FREE = K.FREE


@jit_noalloc
def _next_to_free(know: NDArray[np.uint8], h: int, w: int, i: int, r: int, c: int) -> bool:
    """Whether cell ``i`` (at ``r``, ``c``) has a known-free 4-neighbour."""
    return bool(
        (r > 0 and know[i - w] == _FREE)
        or (c > 0 and know[i - 1] == _FREE)
        or (c < w - 1 and know[i + 1] == _FREE)
        or (r < h - 1 and know[i + w] == _FREE)
    )


@jit_noalloc
def any_frontier(know: NDArray[np.uint8], h: int, w: int) -> bool:
    """Whether some unknown cell lies next to a known-free cell (one pass over the grid)."""
    for r in range(h):
        for c in range(w):
            i = r * w + c
            if know[i] == _UNKNOWN and _next_to_free(know, h, w, i, r, c):
                return True
    return False


@jit_noalloc
def nearest_frontier_manhattan(
    know: NDArray[np.uint8], h: int, w: int, src: int, rho0: int, rho1: int
) -> tuple[int, int, int, int]:
    """The frontier cell nearest to ``src`` by Manhattan distance, ties to the smallest id,
    looking at the rings of distance ``rho0`` to ``rho1``: ``(cell, distance, looked,
    unknown)`` — with how many cells it looked at and how many of those were unknown —
    or ``(-1, rho1 + 1, looked, unknown)`` when there is none that near."""
    sr = src // w
    sc = src - sr * w
    looked = 0
    unknown = 0
    for rho in range(max(rho0, 1), rho1 + 1):
        if (
            rho > sr + sc
            and rho > sr + (w - 1 - sc)
            and rho > (h - 1 - sr) + sc
            and (rho > (h - 1 - sr) + (w - 1 - sc))
        ):
            break  # the ring lies off the grid: so do all further ones
        for dr in range(-rho, rho + 1):
            r = sr + dr
            if r < 0:
                continue
            if r >= h:
                break
            dc = rho - abs(dr)
            for k in range(2 if dc > 0 else 1):  # the west cell first: the smaller id
                c = sc - dc if k == 0 else sc + dc
                if c < 0 or c >= w:
                    continue
                looked += 1
                i = r * w + c
                if know[i] == _UNKNOWN:
                    unknown += 1
                    if _next_to_free(know, h, w, i, r, c):
                        return i, rho, looked, unknown
    return -1, rho1 + 1, looked, unknown


@jit_noalloc
def far_frontier_path(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    src: int,
    goal: int,
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
    stretch_num: int,
    stretch_den: int,
) -> int:
    """A shortest way from ``src`` through known-free cells to ``goal`` (a frontier cell),
    into ``queue[:m]`` (its last cell ``goal``); returns ``m``, or ``-1`` when the way is
    longer than ``stretch_num / stretch_den`` times the Manhattan distance (plus 4) or none
    is found.

    An A* backwards from ``goal`` towards ``src`` with the Manhattan distance as its
    consistent heuristic: every move changes ``f = g + h`` by 0 or 2, so the open list is two
    buckets kept as stacks at the two ends of ``queue``
    (:func:`~gridcover.planners._search.point.bucket_pop`, shared with
    :func:`~gridcover.planners._search.point.shortest_path_within`). It stops the first time
    ``src`` is reached — with ``f`` expanded in order that way is a shortest one — and the
    walk from ``src`` to the neighbour labelled one lower, smallest id first, reads it off
    (every label is one more than that of the expanded cell that set it).
    """
    n_cells = h * w
    base = new_base(lab, ctr, n_cells)
    sr = src // w
    sc = src - sr * w
    gr = goal // w
    gc = goal - gr * w
    f_cur = abs(gr - sr) + abs(gc - sc)
    cap = (f_cur * stretch_num) // stretch_den + 4  # the longest way taken
    top0 = 0
    top1 = n_cells - 1
    cur_stack = 0
    lab[goal] = base
    queue[0] = goal
    top0 = 1
    best = -1
    gmax = 0
    labelled = 1
    while best < 0:
        i, top0, top1 = bucket_pop(queue, top0, top1, cur_stack, n_cells)
        if i < 0:
            if bucket_other_empty(top0, top1, cur_stack, n_cells):
                break
            f_cur += 2
            cur_stack = 1 - cur_stack
            if f_cur > cap:
                break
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
            if j == src:
                lab[j] = base + ng
                best = ng
                break
            if know[j] != _FREE:
                continue
            lj = lab[j]
            if lj >= base and lj - base <= ng:
                continue
            if lj < base:
                labelled += 1
            lab[j] = base + ng
            if ng > gmax:
                gmax = ng
            if top0 > top1:  # the two stacks met (only if many cells are relabelled)
                ctr[2] += labelled
                ctr[3] = max(ctr[3], base + gmax + 1)
                return -1
            hj = abs(r + TIE_DR[k] - sr) + abs(c + TIE_DC[k] - sc)
            top0, top1 = bucket_push(queue, top0, top1, cur_stack, j, ng + hj == f_cur)
    ctr[2] += labelled
    ctr[3] = max(ctr[3], base + max(gmax, best) + 1)
    if best < 0:
        return -1
    walk_down(h, w, src, lab, queue, best)
    return best
