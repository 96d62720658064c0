"""Spiral-STC — Spanning-Tree Coverage on 2×2 mega-cells, online; basic and "full".

Y. Gabriely and E. Rimon (2001), *Spanning-tree based coverage of continuous areas by a
mobile robot*, Annals of Mathematics and Artificial Intelligence 31:77-98 (Spiral-STC);
Y. Gabriely and E. Rimon (2003), *Competitive on-line coverage of grid environments by a
mobile robot*, Computational Geometry 24:197-224 (Full Spiral-STC).

Capabilities: online, sensor = the cardinal cross (see below), goal = *visit* every cell.
``spiral-stc`` is incomplete by design; ``spiral-stc-full`` is complete.

The algorithm
-------------
The grid's cells are the *subcells*; each aligned 2×2 block (rows 2i, 2i+1 × columns 2j,
2j+1) is a *mega-cell*. A mega-cell is *free* when its four subcells are free. From the
start's mega-cell the robot grows a spanning tree of free mega-cells depth first, and
circumnavigates it counter-clockwise on the subcells, tree on its left:

* at mega-cell ``x`` entered from its parent, it scans the other three neighbours in
  counter-clockwise order starting after the parent (east → north → west → south, on the
  screen); for the first *new* free neighbour ``y`` it adds the tree edge ``x → y``,
  walks counter-clockwise inside ``x`` to the subcell beside the edge's right side and
  steps into ``y``;
* when no new free neighbour is left, it walks on counter-clockwise to the subcell beside
  the edge to its parent and steps back into the parent.

Every subcell of every tree mega-cell is visited exactly once by the circumnavigation; the
mega-cells that are not free — partially occupied, or cut by the grid's edge (an odd last
row or column) — are never entered: basic Spiral-STC leaves their free subcells and
everything only reachable through them unvisited. That is the "incomplete by design" the
issue names; the result's ``unsensed`` and ``blocked`` say exactly which cells it missed.

``spiral-stc-full`` finishes what the tree leaves: when a tree is done, the robot travels by
the shortest known-free path to the nearest free cell it has not visited; if that cell's
mega-cell is new and turns out free, a new spanning tree is grown from it, else the robot
goes on to the next nearest unvisited cell. It visits every reachable free cell.

Sensor
------
In the papers the robot "uses its sensors to identify obstacle-free neighbouring 2D-cells"
— it sees the four subcells of each neighbouring mega-cell before it decides. gridcover
gives every planner the same cardinal-cross sensor (so the comparison is fair and the
independent verifier's sensed set is the path's cross footprint), so Spiral-STC here must
*learn* a mega-cell before it trusts it:

* the two near subcells of a neighbour ``y`` are sensed from ``x`` as the robot circles;
* when ``y``'s status is still open (no unsafe subcell known, some subcell unknown) at the
  moment the robot stands beside the edge, it steps into ``y``'s entry subcell (the move
  the tree edge would make anyway), and if the subcell diagonal to it is still unknown it
  steps on counter-clockwise to see it: a *probe*;
* if ``y`` turns out partially occupied the robot steps back the way it came (recorded as
  diverted moves), marks ``y`` blocked and goes on scanning from ``x``.

So the path is the papers' circumnavigation plus probe moves; the tables say "cross" for
its sensor and the probe moves are counted like every other move. With the papers' bigger
sensor the probe moves would vanish.

Deviations and choices
----------------------
* Mega-cells are aligned so that the start is the top-left subcell of its mega-cell (the
  papers' robot starts in a corner of its first 2D-cell); a row or column left over at an
  edge belongs to no mega-cell.
* The start's mega-cell is the root; its scan covers all four neighbours, east first, and
  when it is done the robot walks counter-clockwise through any root subcell it has not
  visited (the papers' robot returns to its start). If the root is not free, basic
  Spiral-STC stops after probing it.
* A probe steps to the entry subcell's counter-clockwise successor in ``y`` (on the
  circumnavigation's own route) — unless ``y``'s first scan direction (the one after its
  parent) leads to a mega-cell that may be free, whose exit is the entry itself; then to
  the predecessor, which is one step back from there. If the chosen subcell is unsafe,
  the other one.
* Step kinds: tree moves are *flow* moves, probe and retreat moves *diverted*, the full
  version's travel between trees *sweep* moves.
* A mega-cell is *old* once it is in a tree or found partially occupied; the papers call a
  mega-cell old as soon as one of its subcells is covered. The two agree for basic
  Spiral-STC (it covers no subcell outside its tree but probe cells, and a probed
  mega-cell is either added or blocked); in the full version the travel between trees may
  cross a new free mega-cell, which can still become part of a later tree.
* The papers' robot ends back at its start cell; here the run ends where the
  circumnavigation of the last tree ends (next to that tree's root), without the return.
* Full Spiral-STC in the 2003 paper covers partially occupied mega-cells by circling them
  on their free subcells with doubled tree edges; here the cells outside the free
  mega-cell trees are reached by nearest-first travel (lexicographically smallest
  shortest path, ties to the smallest id, as every gridcover planner), and a new tree is
  grown from every free mega-cell reached. The result covers the same cells (every
  reachable free cell); the move count differs from the paper's construction.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit, jit_noalloc
from gridcover.motion import DC, DR
from gridcover.planners._search.nearest import nearest_path
from gridcover.planners._search.scratch import new_scratch
from gridcover.sim import Agent, Kernel, here, moves_done, plan_walk, walk, walking
from gridcover.trace import RUN_OK, STEP_DETOUR, STEP_FLOW, STEP_SWEEP

__all__ = ["KERNEL", "KERNEL_FULL", "StcState"]

_FREE = K.FREE
_UNKNOWN = K.UNKNOWN

# subcells of a mega-cell, counter-clockwise on the screen: TL, BL, BR, TR
_DR = np.array([0, 1, 1, 0], np.int64)
_DC = np.array([0, 0, 1, 1], np.int64)
# directions between mega-cells, counter-clockwise: 0 east, 1 north, 2 west, 3 south — the
# headings of gridcover.motion (clockwise from east) read the other way round: d -> (4 - d) % 4
_MR = np.array([DR[(4 - d) % 4] for d in range(4)], np.int64)
_MC = np.array([DC[(4 - d) % 4] for d in range(4)], np.int64)

_NEW = 0
_TREE = 1
_BLOCKED = 2

_M_STATUS_OPEN = 0
_M_STATUS_FREE = 1
_M_STATUS_BLOCKED = 2

_MODE_ROOT = 0  # learning the root mega-cell
_MODE_TREE = 1  # growing / circumnavigating a tree
_MODE_TRAVEL = 2  # between trees (full version only)

_PHASE_SCAN = 0
_PHASE_PROBE = 1


@jit_noalloc
def _sub(mi: int, q: int, w2: int, w: int, r0: int, c0: int) -> int:
    """Flat index of subcell ``q`` of mega-cell ``mi`` (mega-cells start at ``r0, c0``)."""
    mr = mi // w2
    mc = mi - mr * w2
    return int((r0 + 2 * mr + _DR[q]) * w + c0 + 2 * mc + _DC[q])


@jit_noalloc
def _quad(i: int, w: int, r0: int, c0: int) -> int:
    """Which subcell (0..3, counter-clockwise from top-left) flat cell ``i`` is."""
    r = i // w - r0
    c = i % w - c0
    if r & 1:
        return 2 if c & 1 else 1
    return 3 if c & 1 else 0


@jit_noalloc
def _mega(i: int, w: int, h2: int, w2: int, r0: int, c0: int) -> int:
    """The mega-cell holding flat cell ``i``, or -1 if it lies in a cut-off row/column."""
    r = i // w - r0
    c = i % w - c0
    if r < 0 or c < 0 or r >= 2 * h2 or c >= 2 * w2:
        return -1
    return (r // 2) * w2 + c // 2


@jit_noalloc
def _neighbour(mi: int, d: int, h2: int, w2: int) -> int:
    mr = mi // w2 + _MR[d]
    mc = mi % w2 + _MC[d]
    if mr < 0 or mr >= h2 or mc < 0 or mc >= w2:
        return -1
    return int(mr * w2 + mc)


@jit_noalloc
def _status(know: NDArray[np.uint8], mi: int, w2: int, w: int, r0: int, c0: int) -> int:
    """What the robot knows of mega-cell ``mi``: free, blocked, or still open."""
    unknown = False
    for q in range(4):
        k = know[_sub(mi, q, w2, w, r0, c0)]
        if k == _UNKNOWN:
            unknown = True
        elif k != _FREE:
            return _M_STATUS_BLOCKED
    return _M_STATUS_OPEN if unknown else _M_STATUS_FREE


@jit_noalloc
def _ccw_walk(
    cur: int, target_q: int, mi: int, w2: int, w: int, r0: int, c0: int, seg: NDArray[np.int32]
) -> int:
    """Write into ``seg`` (the plan) the counter-clockwise walk inside ``mi`` from ``cur`` to
    its subcell ``target_q``; return its length."""
    q = _quad(cur, w, r0, c0)
    m = 0
    while q != target_q:
        q = (q + 1) % 4
        seg[m] = _sub(mi, q, w2, w, r0, c0)
        m += 1
    return m


class StcState(NamedTuple):
    """Spiral-STC's state: the mega-cells, the tree's stack, the search scratch, the mode."""

    mstate: NDArray[np.uint8]  #: per mega-cell: new, in a tree, or blocked
    stk_m: NDArray[np.int64]  #: the tree's stack: mega-cell,
    stk_p: NDArray[np.int64]  #: the direction to its parent (-1 at the root),
    stk_k: NDArray[np.int64]  #: how many of its neighbours it has scanned
    lab: NDArray[np.int32]
    queue: NDArray[np.int32]  #: the search queue; every plan is written to its front
    ctr: NDArray[np.int64]
    ctl: NDArray[np.int64]  #: [started, sp, mode, phase, py, pd, pe, root]
    r0: int  #: mega-cells start at row r0, column c0
    c0: int
    h2: int  #: mega-cells down and across
    w2: int
    full: bool


@jit_noalloc
def _push(s: StcState, sp: int, y: int, d: int) -> int:
    """Mega-cell ``y``, entered along direction ``d``, joins the tree as the child of the top
    of the stack (whose scan moves on); returns the new stack height."""
    s.mstate[y] = _TREE
    s.stk_k[sp - 1] += 1
    s.stk_m[sp] = y
    s.stk_p[sp] = (d + 2) % 4
    s.stk_k[sp] = 0
    return sp + 1


@jit
def _resume(truth: NDArray[np.uint8], ag: Agent, s: StcState) -> tuple[int, StcState]:
    h = ag.h
    w = ag.w
    know = ag.know
    visited = ag.visited
    r0 = s.r0
    c0 = s.c0
    h2 = s.h2
    w2 = s.w2
    full = s.full
    mstate = s.mstate
    stk_m = s.stk_m
    stk_p = s.stk_p
    stk_k = s.stk_k
    queue = s.queue
    ctl = s.ctl
    if ctl[0] == 0:  # the first call: the start's mega-cell is the first root
        ctl[0] = 1
        ctl[7] = _mega(here(ag), w, h2, w2, r0, c0)
        ctl[2] = _MODE_ROOT if ctl[7] >= 0 else _MODE_TRAVEL
        ctl[3] = _PHASE_SCAN
        ctl[4] = -1
        ctl[6] = -1
    sp = ctl[1]
    mode = ctl[2]
    phase = ctl[3]
    py = ctl[4]  # the probed mega-cell, its direction and the exit subcell it was probed from
    pd = ctl[5]
    pe = ctl[6]
    root = ctl[7]
    status = RUN_OK
    while True:
        if walking(ag):
            status = walk(ag, truth, queue, -1)
            if status != RUN_OK:
                break
            continue
        cur = here(ag)
        m = 0
        kind = STEP_FLOW
        if mode == _MODE_ROOT:
            st = _status(know, root, w2, w, r0, c0)
            if st == _M_STATUS_FREE:
                mstate[root] = _TREE
                stk_m[0] = root
                stk_p[0] = -1
                stk_k[0] = 0
                sp = 1
                mode = _MODE_TREE
                phase = _PHASE_SCAN
                continue
            if st == _M_STATUS_BLOCKED:
                mstate[root] = _BLOCKED
                if not full:
                    break
                mode = _MODE_TRAVEL
                continue
            q = _quad(cur, w, r0, c0)
            a = _sub(root, (q + 1) % 4, w2, w, r0, c0)
            b = _sub(root, (q + 3) % 4, w2, w, r0, c0)
            queue[0] = a if know[a] == _FREE else b
            m = 1
            kind = STEP_DETOUR
        elif mode == _MODE_TRAVEL:
            if not full:
                break
            mi = _mega(cur, w, h2, w2, r0, c0)
            if mi >= 0 and mstate[mi] == _NEW:
                root = mi
                mode = _MODE_ROOT
                continue
            goal, m = nearest_path(know, visited, h, w, cur, s.lab, queue, s.ctr)
            if goal < 0:
                break
            kind = STEP_SWEEP
        elif phase == _PHASE_PROBE:
            st = _status(know, py, w2, w, r0, c0)
            if st == _M_STATUS_FREE:
                sp = _push(s, sp, py, pd)
                phase = _PHASE_SCAN
                continue
            kind = STEP_DETOUR
            entry = _sub(py, (pd + 1) % 4, w2, w, r0, c0)
            if st == _M_STATUS_BLOCKED:  # retreat the way the probe came
                mstate[py] = _BLOCKED
                stk_k[sp - 1] += 1
                phase = _PHASE_SCAN
                if cur != entry:
                    queue[m] = entry
                    m += 1
                queue[m] = pe
                m += 1
            else:
                # see the subcell diagonal to the entry from one of its neighbours in y: the
                # successor lies on the circuit, unless y's first scan (the direction after
                # its parent) may leave from the entry itself; then the predecessor is nearer
                q = _quad(cur, w, r0, c0)
                z = _neighbour(py, (pd + 3) % 4, h2, w2)
                first = (
                    3
                    if z >= 0
                    and mstate[z] == _NEW
                    and (_status(know, z, w2, w, r0, c0) != _M_STATUS_BLOCKED)
                    else 1
                )
                a = _sub(py, (q + first) % 4, w2, w, r0, c0)
                queue[0] = a if know[a] == _FREE else _sub(py, (q + 4 - first) % 4, w2, w, r0, c0)
                m = 1
        else:  # growing the tree at its top mega-cell
            x = stk_m[sp - 1]
            p = stk_p[sp - 1]
            k = stk_k[sp - 1]
            if k < (4 if p < 0 else 3):
                d = k if p < 0 else (p + 1 + k) % 4
                y = _neighbour(x, d, h2, w2)
                if y < 0 or mstate[y] != _NEW:
                    stk_k[sp - 1] += 1
                    continue
                st = _status(know, y, w2, w, r0, c0)
                if st == _M_STATUS_BLOCKED:
                    mstate[y] = _BLOCKED
                    stk_k[sp - 1] += 1
                    continue
                eq = (d + 2) % 4
                e = _sub(x, eq, w2, w, r0, c0)
                if cur != e:
                    m = _ccw_walk(cur, eq, x, w2, w, r0, c0, queue)
                else:
                    queue[0] = _sub(y, (d + 1) % 4, w2, w, r0, c0)  # sensed free from e
                    m = 1
                    if st == _M_STATUS_FREE:
                        sp = _push(s, sp, y, d)
                    else:
                        phase = _PHASE_PROBE
                        py = y
                        pd = d
                        pe = e
            elif p >= 0:  # back to the parent
                eq = (p + 2) % 4
                if cur != _sub(x, eq, w2, w, r0, c0):
                    m = _ccw_walk(cur, eq, x, w2, w, r0, c0, queue)
                else:
                    queue[0] = _sub(_neighbour(x, p, h2, w2), (p + 1) % 4, w2, w, r0, c0)
                    m = 1
                    sp -= 1
            else:  # the root is done: finish its unvisited subcells
                q = _quad(cur, w, r0, c0)
                for t in range(1, 4):
                    if visited[_sub(x, (q + t) % 4, w2, w, r0, c0)] == 0:
                        m = _ccw_walk(cur, (q + t) % 4, x, w2, w, r0, c0, queue)
                        break
                if m == 0:
                    sp = 0
                    if not full:
                        break
                    mode = _MODE_TRAVEL
                    continue
        if m > 0:
            plan_walk(ag, m, kind, -1, False)
    ctl[1] = sp
    ctl[2] = mode
    ctl[3] = phase
    ctl[4] = py
    ctl[5] = pd
    ctl[6] = pe
    ctl[7] = root
    return status, s


def _init(full: bool) -> Any:
    def init(h: int, w: int, start: int, params: dict[str, Any]) -> StcState:
        r0 = (start // w) % 2  # mega-cells aligned so that the start is a top-left subcell
        c0 = (start % w) % 2
        h2 = (h - r0) // 2
        w2 = (w - c0) // 2
        n_mega = max(1, h2 * w2)
        lab, queue, ctr = new_scratch(max(8, h * w))
        return StcState(
            np.zeros(n_mega, np.uint8),
            np.empty(n_mega, np.int64),
            np.empty(n_mega, np.int64),
            np.empty(n_mega, np.int64),
            lab,
            queue,
            ctr,
            np.zeros(8, np.int64),
            r0,
            c0,
            h2,
            w2,
            full,
        )

    return init


def _kernel(full: bool) -> Kernel:
    name = "spiral-stc-full" if full else "spiral-stc"
    return Kernel(
        init=_init(full),
        resume=_resume,
        capacity=lambda h, w, s: h * w + 16,
        progress=lambda ag, s: (name, moves_done(ag), None),
        stats=lambda s: {"searches": int(s.ctr[1])},
    )


#: Basic Spiral-STC (free mega-cells only).
KERNEL = _kernel(False)
#: Full Spiral-STC: the trees, then every free cell they leave.
KERNEL_FULL = _kernel(True)
