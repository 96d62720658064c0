"""CCD* — Complete Coverage D*, online.

M. Dakulović, S. Horvatić and I. Petrović (2011), *Complete coverage D\\* algorithm for path
planning of a floor-cleaning mobile robot*, Preprints of the 18th IFAC World Congress,
Milano, 5950-5955. After the *path transform* of A. Zelinsky, R. A. Jarvis, J. C. Byrne and
S. Yuta (1993), *Planning paths of complete coverage of an unstructured environment by a
mobile robot*, ICAR 1993.

Capabilities: online, sensor = the cardinal cross, goal = *visit* every reachable free
cell, complete.

The planner keeps a *path transform* ``PT`` over the agent's map: the cost of the cheapest
path from each cell to a goal cell, where entering a cell costs one step plus ``alpha``
times its *discomfort* — how close it is to a known obstacle (an obstacle transform). Cells
not sensed yet are taken to be free (the optimistic assumption of D*). The agent moves to
its free, unvisited neighbour with the *highest* ``PT``: it covers the cells far from the
goal first and works its way towards the goal, hugging obstacles (which raise ``PT``). When
sensing reveals obstacles, ``PT`` is *repaired incrementally* — a D*-style propagation of
the raised costs from the changed cells (implemented as LPA*/D* Lite's consistency
bookkeeping, ``g`` and ``rhs``, without a heuristic since the whole transform is wanted),
never a full recompute. When no free, unvisited neighbour is left the agent travels by the
shortest path over known-free cells to the nearest unvisited cell and goes on from there.

Exact integer arithmetic: a step costs ``100 + round(100 * alpha) * discomfort``, so ``PT``
is an integer and ties are exact. The discomfort of a cell is ``max(0, radius + 1 - d)``
where ``d`` is its Manhattan distance to the nearest known obstacle, outside cell or the
grid's edge (a border cell has ``d = 1``).

Deviations from the paper
-------------------------
* The paper plans for a robot of several cells on a fine occupancy grid (obstacles grown by
  the robot's radius) with a laser scanner; here the agent is the grid's one-cell agent with
  the cardinal-cross sensor, like every gridcover planner, so no obstacle growing.
* Goal cell: the start cell (the run ends wherever the last unvisited cell is; it does not
  walk back to the goal).
* Discomfort: the paper (like Zelinsky) weighs a cost derived from the obstacle transform;
  its exact form here is the linear ramp above, cut off at ``radius`` cells
  (``--param radius``, default 2), weighted by ``--param alpha`` (default 0.2; 0 gives the
  plain distance transform). ``alpha`` is used to 0.01.
* Repair: the paper's D* repairs the transform when the map changes; here with the
  equivalent ``g``/``rhs`` formulation of LPA*, propagated until every cell is consistent,
  so after each repair ``PT`` equals a full recomputation on the known map exactly (a test
  checks this).
* Tie-breaks: among free, unvisited neighbours of equal ``PT`` the first in the order up,
  left, right, down (smallest id). When stuck, the nearest unvisited cell by path length
  over known-free cells, ties to the smallest id, reached by the lexicographically smallest
  shortest path — the rule all gridcover planners share. Obstacles sensed during a trip
  are repaired into ``PT`` as they are sensed.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit, jit_noalloc
from gridcover.motion import neighbour4, neighbour_rc
from gridcover.planners._search.nearest import nearest_path
from gridcover.planners._search.scratch import new_scratch
from gridcover.sim import Agent, Kernel, here, moves_done, plan_walk, step, walk, walking
from gridcover.trace import RUN_OK, STEP_DETOUR, STEP_FLOW

__all__ = ["KERNEL", "UNIT", "Transform", "alpha_units", "transform_after"]

UNIT = 100  #: the cost of one step; discomfort weighs ``round(UNIT * alpha)`` per unit
_INF = 1 << 60
_FREE = K.FREE
_OBSTACLE = K.OBSTACLE
_OUTSIDE = K.OUTSIDE


def alpha_units(alpha: float) -> int:
    """``alpha`` as the integer weight of one unit of discomfort (a step costs :data:`UNIT`)."""
    return round(float(alpha) * UNIT)


class Transform(NamedTuple):
    """The path transform and its repair queue: CCD*'s whole map state, in one structure.

    ``g``/``rhs`` are LPA*'s two estimates of each cell's cost to the goal (``PT`` = ``g``
    once consistent); ``od`` the capped distance to the nearest known obstacle or edge;
    ``blk`` 1 for cells known unsafe; ``hk``/``hv``/``pos``/``hs`` the indexed binary heap of
    inconsistent cells — keys ``hk[k]``, cells ``hv[k]`` for ``k < hs[0]``, ``pos[cell]`` a
    cell's slot or -1, ordered by (key, cell id) so that the processing order is
    deterministic too.
    """

    g: NDArray[np.int64]
    rhs: NDArray[np.int64]
    od: NDArray[np.int32]
    blk: NDArray[np.uint8]
    hk: NDArray[np.int64]
    hv: NDArray[np.int32]
    pos: NDArray[np.int32]
    hs: NDArray[np.int64]
    h: int
    w: int
    goal: int
    a: int  #: the integer weight of one unit of discomfort (:func:`alpha_units`)
    radius: int


# ---------------------------------------------------------------- indexed binary heap


@jit_noalloc
def _sift(
    hk: NDArray[np.int64], hv: NDArray[np.int32], pos: NDArray[np.int32], n: int, k: int
) -> None:
    """Restore the heap order around slot ``k`` (moving a hole, not swapping)."""
    key = hk[k]
    v = hv[k]
    while k > 0:
        p = (k - 1) >> 1
        kp = hk[p]
        if key < kp or (key == kp and v < hv[p]):
            hk[k] = kp
            hv[k] = hv[p]
            pos[hv[k]] = k
            k = p
        else:
            break
    while True:
        m = 2 * k + 1
        if m >= n:
            break
        b = m + 1
        if b < n and (hk[b] < hk[m] or (hk[b] == hk[m] and hv[b] < hv[m])):
            m = b
        km = hk[m]
        if km < key or (km == key and hv[m] < v):
            hk[k] = km
            hv[k] = hv[m]
            pos[hv[k]] = k
            k = m
        else:
            break
    hk[k] = key
    hv[k] = v
    pos[v] = k


@jit_noalloc
def _heap_set(
    hk: NDArray[np.int64],
    hv: NDArray[np.int32],
    pos: NDArray[np.int32],
    hs: NDArray[np.int64],
    cell: int,
    key: int,
) -> None:
    k = pos[cell]
    if k < 0:
        k = hs[0]
        hs[0] += 1
        hv[k] = cell
        pos[cell] = k
    hk[k] = key
    _sift(hk, hv, pos, hs[0], k)


@jit_noalloc
def _heap_drop(
    hk: NDArray[np.int64],
    hv: NDArray[np.int32],
    pos: NDArray[np.int32],
    hs: NDArray[np.int64],
    cell: int,
) -> None:
    k = pos[cell]
    if k < 0:
        return
    last = hs[0] - 1
    hs[0] = last
    pos[cell] = -1
    if k != last:
        hk[k] = hk[last]
        hv[k] = hv[last]
        pos[hv[k]] = k
        _sift(hk, hv, pos, last, k)


# ---------------------------------------------------------------- the path transform


@jit_noalloc
def _cost(t: Transform, i: int) -> int:
    d = t.radius + 1 - t.od[i]
    return int(UNIT + t.a * d) if d > 0 else UNIT


@jit_noalloc
def _min_g(t: Transform, u: int) -> int:
    """The smallest ``g`` among ``u``'s 4-neighbours (``_INF`` if none is finite)."""
    g = t.g
    w = t.w
    r = u // w
    c = u - r * w
    m = _INF
    for k in range(4):
        n = neighbour_rc(t.h, w, u, r, c, k)
        if n >= 0 and g[n] < m:
            m = g[n]
    return int(m)


@jit_noalloc
def _rhs(t: Transform, u: int) -> int:
    if t.blk[u]:
        return _INF
    if u == t.goal:
        return _cost(t, u)
    m = _min_g(t, u)
    return _INF if m >= _INF else m + _cost(t, u)


@jit_noalloc
def _queue(t: Transform, u: int) -> None:
    """Queue ``u`` if it is inconsistent (``g != rhs``), else take it off the queue."""
    if t.g[u] != t.rhs[u]:
        _heap_set(t.hk, t.hv, t.pos, t.hs, u, min(t.g[u], t.rhs[u]))
    else:
        _heap_drop(t.hk, t.hv, t.pos, t.hs, u)


@jit_noalloc
def _touch(t: Transform, u: int) -> None:
    """Recompute ``rhs[u]`` and queue ``u`` as it stands."""
    t.rhs[u] = _rhs(t, u)
    _queue(t, u)


@jit_noalloc
def _process(t: Transform) -> None:
    """Take the queue's first cell and make it consistent: a LOWER settles it and offers its
    neighbours the new value; a RAISE invalidates it, and the neighbours whose ``rhs`` came
    through it look for another way."""
    g = t.g
    rhs = t.rhs
    u = t.hv[0]
    _heap_drop(t.hk, t.hv, t.pos, t.hs, u)
    w = t.w
    r = u // w
    c = u - r * w
    if g[u] > rhs[u]:
        gu = rhs[u]
        g[u] = gu
        for k in range(4):  # the neighbours' rhs can only fall
            n = neighbour_rc(t.h, w, u, r, c, k)
            if n < 0 or t.blk[n] or n == t.goal:
                continue
            v = gu + _cost(t, n)
            if v < rhs[n]:
                rhs[n] = v
                _queue(t, n)
        return
    old = g[u]
    g[u] = _INF
    if rhs[u] < _INF:  # rhs[u] does not depend on g[u]
        _heap_set(t.hk, t.hv, t.pos, t.hs, u, rhs[u])
    for k in range(4):
        n = neighbour_rc(t.h, w, u, r, c, k)
        if n < 0 or t.blk[n] or n == t.goal:
            continue
        cn = _cost(t, n)
        if rhs[n] != old + cn:
            continue  # its best way did not come through u
        m = _min_g(t, n)
        rhs[n] = _INF if m >= _INF else m + cn
        _queue(t, n)


@jit_noalloc
def _settle(t: Transform, ctr: NDArray[np.int64]) -> None:
    """Propagate until every cell is consistent (``g == rhs``): D*'s LOWER and RAISE waves."""
    while t.hs[0] > 0:
        ctr[0] += 1
        _process(t)


@jit
def _new_transform(h: int, w: int, goal: int, a: int, radius: int) -> Transform:
    """The :class:`Transform` of an all-free map, not yet propagated."""
    n = h * w
    g = np.full(n, _INF, np.int64)
    rhs = np.full(n, _INF, np.int64)
    od = np.empty(n, np.int32)
    cap = radius + 1
    for i in range(n):
        r = i // w
        c = i - r * w
        d = min(r + 1, c + 1, h - r, w - c)
        od[i] = d if d < cap else cap
    t = Transform(
        g,
        rhs,
        od,
        np.zeros(n, np.uint8),
        np.empty(n, np.int64),
        np.empty(n, np.int32),
        np.full(n, -1, np.int32),
        np.zeros(1, np.int64),
        h,
        w,
        goal,
        a,
        radius,
    )
    rhs[goal] = _cost(t, goal)
    _heap_set(t.hk, t.hv, t.pos, t.hs, goal, rhs[goal])
    return t


@jit_noalloc
def _block(t: Transform, x: int) -> None:
    """Cell ``x`` is now known unsafe: it leaves the transform, and the discomfort of the
    cells within ``radius`` of it may rise. Queues what changed (call :func:`_settle`)."""
    t.blk[x] = 1
    _touch(t, x)
    h = t.h
    w = t.w
    radius = t.radius
    od = t.od
    xr = x // w
    xc = x - xr * w
    for dr in range(-radius, radius + 1):
        r = xr + dr
        if r < 0 or r >= h:
            continue
        span = radius - abs(dr)
        for dc in range(-span, span + 1):
            c = xc + dc
            if c < 0 or c >= w:
                continue
            d = abs(dr) + abs(dc)
            y = r * w + c
            if d < od[y]:
                od[y] = d
                if t.blk[y] == 0 and t.a > 0:
                    _touch(t, y)


@jit
def transform_after(
    h: int, w: int, goal: int, a: int, radius: int, cells: NDArray[np.int64], batch: int
) -> tuple[NDArray[np.int64], int]:
    """The path transform after blocking ``cells`` in order, ``batch`` at a time with a
    repair after each batch (for tests and the docs). Returns ``(PT, cells processed)``,
    ``PT`` = ``2**60`` where no path to ``goal`` exists."""
    t = _new_transform(h, w, goal, a, radius)
    ctr = np.zeros(1, np.int64)
    _settle(t, ctr)
    for k in range(cells.shape[0]):
        x = cells[k]
        if t.blk[x] == 0:
            _block(t, x)
        if (k + 1) % batch == 0:
            _settle(t, ctr)
    _settle(t, ctr)
    return t.g, int(ctr[0])


# ---------------------------------------------------------------- the planner


@jit_noalloc
def _absorb(know: NDArray[np.uint8], t: Transform, ctr: NDArray[np.int64], i: int) -> None:
    """After sensing from ``i``: queue the repair of the transform for the unsafe cells just
    sensed (propagated by :func:`_settle` or :func:`_settle_around`)."""
    changed = False
    for k in range(4):
        j = neighbour4(t.h, t.w, i, k)
        if j < 0:
            continue
        kj = know[j]
        if (kj == _OBSTACLE or kj == _OUTSIDE) and t.blk[j] == 0:
            _block(t, j)
            changed = True
    if changed:
        ctr[1] += 1


@jit_noalloc
def _settle_around(
    know: NDArray[np.uint8],
    visited: NDArray[np.uint8],
    t: Transform,
    ctr: NDArray[np.int64],
    i: int,
) -> None:
    """Propagate only as far as the choice at ``i`` needs (D* Lite's focused stop): until
    every free, unvisited neighbour of ``i`` is consistent and the queue's smallest key is
    above theirs. LPA*'s invariant makes their ``PT`` exact then; the rest of the queue waits
    for a later choice that needs it."""
    g = t.g
    rhs = t.rhs
    while t.hs[0] > 0:
        need = -1
        for k in range(4):
            j = neighbour4(t.h, t.w, i, k)
            if j < 0:
                continue
            if know[j] == _FREE and visited[j] == 0:
                if g[j] != rhs[j]:
                    need = _INF
                    break
                if g[j] > need:
                    need = int(g[j])
        if need < 0 or t.hk[0] > need:
            return
        ctr[0] += 1
        _process(t)


@jit_noalloc
def _climb(
    know: NDArray[np.uint8],
    visited: NDArray[np.uint8],
    g: NDArray[np.int64],
    h: int,
    w: int,
    i: int,
) -> int:
    """The free, unvisited neighbour of ``i`` with the highest transform (ties: up, left,
    right, down), or -1."""
    best = -1
    bv = np.int64(-1)
    for k in range(4):
        j = neighbour4(h, w, i, k)
        if j < 0:
            continue
        if know[j] == _FREE and visited[j] == 0 and g[j] > bv:
            best = j
            bv = g[j]
    return best


class CcdState(NamedTuple):
    """CCD*'s state: the transform, the search scratch, the counters."""

    t: Transform
    lab: NDArray[np.int32]
    queue: NDArray[np.int32]
    ctr: NDArray[np.int64]  #: the searches' counters
    dctr: NDArray[np.int64]  #: [cells processed by the repairs, repairs]
    ctl: NDArray[np.int64]  #: [started, path length when the pending walk began]
    lazy: bool


@jit
def _resume(truth: NDArray[np.uint8], ag: Agent, s: CcdState) -> tuple[int, CcdState]:
    t = s.t
    know = ag.know
    visited = ag.visited
    h = ag.h
    w = ag.w
    queue = s.queue
    if s.ctl[0] == 0:  # the first call: what the start sensed goes into the transform
        _absorb(know, t, s.dctr, here(ag))
        s.ctl[0] = 1
    status = RUN_OK
    while True:
        if walking(ag):  # a trip to the nearest unvisited cell
            status = walk(ag, truth, queue, -1)
            for q in range(s.ctl[1], ag.ctl[0]):  # what the trip sensed goes into the transform
                _absorb(know, t, s.dctr, ag.path[q])
            if status != RUN_OK:
                break
            continue
        cur = here(ag)
        if t.hs[0] > 0:
            if s.lazy:
                _settle_around(know, visited, t, s.dctr, cur)
            else:
                _settle(t, s.dctr)
        nxt = _climb(know, visited, t.g, h, w, cur)
        if nxt >= 0:
            r = step(ag, truth, nxt, STEP_FLOW)
            if r < 0:
                status = -r
                break
            _absorb(know, t, s.dctr, nxt)
            continue
        # a local maximum: travel to the nearest unvisited cell
        tgt, m = nearest_path(know, visited, h, w, cur, s.lab, queue, s.ctr)
        if tgt < 0:
            break
        s.ctl[1] = ag.ctl[0]
        plan_walk(ag, m, STEP_DETOUR, -1, False)
    return status, s


def _init(h: int, w: int, start: int, params: dict[str, Any]) -> CcdState:
    a = alpha_units(params.get("alpha", 0.2))
    radius = int(params.get("radius", 2))
    t = _new_transform(h, w, start, a, radius)  # the goal: the start cell
    dctr = np.zeros(2, np.int64)
    _settle(t, dctr)
    lab, queue, ctr = new_scratch(h * w)
    return CcdState(t, lab, queue, ctr, dctr, np.zeros(2, np.int64), True)


#: CCD*: climb the path transform, repaired lazily as obstacles are sensed.
KERNEL = Kernel(
    init=_init,
    resume=_resume,
    capacity=lambda h, w, s: h * w + 16,
    progress=lambda ag, s: ("ccdstar", moves_done(ag), None),
    stats=lambda s: {
        "searches": int(s.ctr[1]),
        "repairs": int(s.dctr[1]),
        "repaired_cells": int(s.dctr[0]),
    },
)
