"""The link of LSP and LSSP: the constrained inverse distance transform (CIDT).

Kept next to the planners that use it (``lsp``, ``lssp``, through the local kernel of
:mod:`gridcover.planners._local`); see :func:`cidt_path`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit_noalloc
from gridcover.motion import EAST, NORTH, SOUTH, TIE_ORDER, WEST, heading_of, offset
from gridcover.planners._search.scratch import dag_walk, new_base

__all__ = ["cidt_path", "open_sides"]

_UNKNOWN = K.UNKNOWN
_FREE = K.FREE


@jit_noalloc
def open_sides(know: NDArray[np.uint8], visited: NDArray[np.uint8], h: int, w: int, i: int) -> int:
    """How many 4-neighbours of ``i`` are free or unknown and not visited (open sides)."""
    r = i // w
    c = i - r * w
    k = 0
    if r > 0 and visited[i - w] == 0 and (know[i - w] == _FREE or know[i - w] == _UNKNOWN):
        k += 1
    if c > 0 and visited[i - 1] == 0 and (know[i - 1] == _FREE or know[i - 1] == _UNKNOWN):
        k += 1
    if c < w - 1 and visited[i + 1] == 0 and (know[i + 1] == _FREE or know[i + 1] == _UNKNOWN):
        k += 1
    if r < h - 1 and visited[i + w] == 0 and (know[i + w] == _FREE or know[i + w] == _UNKNOWN):
        k += 1
    return k


@jit_noalloc
def cidt_path(
    know: NDArray[np.uint8],
    visited: NDArray[np.uint8],
    h: int,
    w: int,
    src: int,
    heading: int,
    enclosure: int,
    turn_cost: int,
    smooth: bool,
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
    tv: NDArray[np.int32],
) -> tuple[int, int, int]:
    """The link of LSP/LSSP: a *constrained inverse distance transform* from ``src``.

    Distances are propagated from the agent (hence *inverse*: from the agent, not to a goal)
    through visited known-free cells only (the *constraint*: the covered region); every
    free, unvisited cell reached is a candidate and is not expanded. A candidate ``c`` at
    distance ``d`` has the value ``V = d + enclosure * open(c)`` (open sides: free or unknown,
    unvisited 4-neighbours), so a nearly enclosed uncovered cell is preferred to a slightly
    nearer open one — it would otherwise be left as an isolated remnant. The candidate with
    the smallest ``V`` wins, ties to the smaller ``d``, then the smallest id; the plan is the
    lexicographically smallest shortest path (as :func:`nearest_unvisited_path`).

    With ``smooth`` (LSSP) the search also counts, per cell and arrival heading, the fewest
    turns of a shortest path from ``src`` leaving along ``heading`` (in ``tv``, 4 per cell);
    ``V`` gains ``turn_cost * turns``; ties go to fewer turns, then the smaller ``d``, then the
    smallest id; the plan is the shortest path with the fewest turns (ties: keep straight,
    then up, left, right, down walking back from the target).

    Returns ``(goal, m, arrival heading)`` with the plan in ``queue[:m]``, or ``(-1, 0, h)``
    when every reachable free cell has been visited. The search stops at the first distance
    beyond the best ``V`` (``V >= d``), so it costs what a nearest-cell search costs plus at
    most ``3 * enclosure + turn_cost * turns`` more rings.
    """
    big = 1 << 29
    base = new_base(lab, ctr, h * w)
    head = 0
    tail = 1
    queue[0] = src
    lab[src] = base
    if smooth:
        for k in range(4):
            tv[4 * src + k] = 0 if k == heading else 1
    best = -1
    best_v = 2147483647
    best_t = 2147483647
    best_d = 2147483647
    while head < tail:
        i = queue[head]
        head += 1
        d = lab[i] - base
        if d > best_v:
            break
        if i != src and visited[i] == 0:  # a candidate: value it, do not expand
            t = 0
            if smooth:
                t = min(tv[4 * i], tv[4 * i + 1], tv[4 * i + 2], tv[4 * i + 3])
            v = d + enclosure * open_sides(know, visited, h, w, i) + turn_cost * t
            if v < best_v or (
                v == best_v
                and (t < best_t or (t == best_t and (d < best_d or (d == best_d and i < best))))
            ):
                best = i
                best_v = v
                best_t = t
                best_d = d
            continue
        tmin = 0
        if smooth:
            tmin = min(tv[4 * i], tv[4 * i + 1], tv[4 * i + 2], tv[4 * i + 3])
        r = i // w
        c = i - r * w
        nv = base + d + 1
        for k in range(4):  # up, left, right, down
            if k == 0:
                if r == 0:
                    continue
                j = i - w
                hd = NORTH
            elif k == 1:
                if c == 0:
                    continue
                j = i - 1
                hd = WEST
            elif k == 2:
                if c == w - 1:
                    continue
                j = i + 1
                hd = EAST
            else:
                if r == h - 1:
                    continue
                j = i + w
                hd = SOUTH
            if know[j] != _FREE:
                continue
            if lab[j] < base:
                lab[j] = nv
                queue[tail] = j
                tail += 1
                if smooth:
                    for q in range(4):
                        tv[4 * j + q] = big
            elif lab[j] != nv:
                continue
            if smooth:
                val = min(tv[4 * i + hd], tmin + 1)
                if val < tv[4 * j + hd]:
                    tv[4 * j + hd] = val
    ctr[2] += tail
    ctr[3] = max(ctr[3], lab[queue[tail - 1]])  # BFS order: the last label is the highest
    if best < 0:
        return -1, 0, heading
    if not smooth:
        dag_walk(h, w, src, best, best_d, base, lab, queue)
        last = queue[best_d - 2] if best_d >= 2 else src
        return best, best_d, heading_of(w, last, best)
    # smooth: walk back from the target over (cell, heading) states
    arrive = -1
    tb = big
    for hd in TIE_ORDER:
        if tv[4 * best + hd] < tb:
            tb = tv[4 * best + hd]
            arrive = hd
    x = best
    hd = arrive
    for s in range(best_d - 1, -1, -1):
        queue[s] = x
        want = tv[4 * x + hd]
        x -= offset(w, hd)
        if s == 0:
            break
        if tv[4 * x + hd] == want:  # straight on
            continue
        for hp in TIE_ORDER:
            if hp != hd and tv[4 * x + hp] + 1 == want:
                hd = hp
                break
    return best, best_d, arrive
