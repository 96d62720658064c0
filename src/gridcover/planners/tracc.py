"""TRACC — TRaversal Algorithm for Complete Coverage, as the paper gives it.

Thiayagarajan, K. and Balaji, C. G. (2012). *Traversal Algorithm for Complete Coverage.*
Journal of Computer Science 8(12): 2032-2041. doi:10.3844/jcssp.2012.2032.2041

Capabilities: online (senses as it goes, never reads the map), sensor = the cardinal cross
(the paper's; every other sensor model too, with lanes spaced to its reach), motion 4 (the
paper's) or 8, goal = *sense* every sensable cell, complete on every map.

The algorithm (Table 2 and §3 of the paper):

1. **Flow path.** Serpentine lanes on every other row; at each lane's end a connector runs
   down the column to the next lane. (With a sensor that reaches ``R`` rows, lanes are
   ``2R`` rows apart, so that each lane's footprint meets the next's as the cross's do.)
   On the 11x11 region: C1→C11, C22, C33→C23, C34,
   C45→C55, …, C121→C111 (71 cells, 70 moves). The rows between lanes are sensed from the
   lanes above and below.
2. **Core loop** (``scanCell`` / ``findNeighbour``). On entering a cell the agent senses its
   four cardinal neighbours; a sensed obstacle goes on the list of unsafe cells, and every
   sensed cell leaves the list of unchecked cells. The agent then moves to the next cell of
   the flow path, which it has already scanned from where it stands.
3. **Detours** (``shortestPath``). When the next flow cell is unsafe, the agent plans the
   shortest path to the next flow cell after it, avoiding the unsafe cells, and walks it,
   sensing from every cell; it replans as soon as a newly sensed obstacle lies on the rest
   of its path.
4. **Unchecked cells.** After the last flow cell the agent travels to each unchecked cell by
   the shortest safe path and senses it, until none that can be reached is left. A cell that
   is still unchecked then is reported: *blocked* when all its neighbours are unsafe (the
   paper's C41), *unreachable* otherwise.

Deviations and choices
----------------------
The paper leaves these open; each choice is also listed in ``docs/planners.md``.

* **Tie-break.** Among equally short paths the agent takes the one whose cells have the
  lexicographically smallest paper ids: at each step the neighbour up, then left, right,
  down. (Fig. 5 needs ties to prefer the upward route.)
* **Planning through unknown cells.** ``shortestPath`` avoids the unsafe list only, so
  unknown cells are assumed passable; this is safe because every step is to a neighbour,
  which was sensed on arriving at the current cell.
* **Replanning.** The paper replans when the next cell of the path is an obstacle; this
  implementation replans as soon as any newly sensed obstacle lies on the rest of the path,
  so each walked segment is a shortest path for what is known when it is planned.
* **Unreachable flow cells** are skipped (the final sweep deals with what they leave).
  A failed search proves its whole region unreachable; later targets in it are skipped with
  no new search.
* **Sweep order** (``sweep``): ``"nearest"`` (default) goes next to the nearest unchecked
  cell, ties to the smallest id; ``"list"`` takes the unchecked cells in the paper's list
  (id) order. Both repeat until no reachable unchecked cell is left (a fixpoint), so a
  pocket that can only be entered through another unchecked cell is still sensed. A trip
  ends as soon as its target is sensed, i.e. on the neighbouring cell.
* **Other sizes and starts.** The field is mirrored (vertically and/or horizontally) so the
  start lies in the top-left quadrant; lanes run on the rows of the start row's parity, so
  the start's own row is a lane; the flow path begins at the first cell of the first lane,
  reached from the start by a diverted path when the start is elsewhere. With the paper's
  start C1 nothing is mirrored.
* **Walking the flow path.** Like the paper, the agent walks to every flow cell even when
  its whole footprint is already sensed.
* **How replans are computed** (``replan``; the path is the same every way). A detour's
  first search is an A*; its replans repair that search with D* Lite
  (:mod:`gridcover.planners._search.incremental`) when it labelled at least
  :data:`SEED_MIN` cells (``"auto"``), always (``"repair"``) or never (``"search"``: a
  fresh A* each time).
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit, jit_noalloc
from gridcover.planners._frontier import (
    Frontier,
    nearest,
    new_frontier,
    placeholder,
    reserve,
    walk_indexed,
)
from gridcover.planners._search.incremental import (
    Incremental,
    expanded,
    goal,
    new_incremental,
    replan_path,
    seed_from_search,
)
from gridcover.planners._search.nearest import nearest_path
from gridcover.planners._search.point import shortest_path
from gridcover.planners._search.scratch import mark_unreachable, new_scratch
from gridcover.sim import (
    Agent,
    Kernel,
    here,
    new_agent,
    plan_walk,
    step,
    walk,
    walking,
    wide_sensor,
)
from gridcover.trace import RUN_OK, STEP_DETOUR, STEP_FLOW, STEP_SWEEP

__all__ = ["KERNEL", "TraccState", "flow_layout", "flow_path", "precompile", "warm"]

_FREE = K.FREE
_UNKNOWN = K.UNKNOWN
_UNREACHABLE = K.UNREACHABLE


def flow_layout(
    h: int, w: int, start: tuple[int, int], spacing: int = 2
) -> tuple[int, int, bool, bool, int]:
    """``(first_lane_row, n_lanes, flip_rows, flip_cols, n_flow_cells)`` of the flow path
    with lanes ``spacing`` rows apart (2, the paper's, for the cross).

    Rows and columns are those of the mirrored field (see the module's *Deviations*).
    """
    r, c = start
    flipv = r > (h - 1) / 2
    fliph = c > (w - 1) / 2
    rr = h - 1 - r if flipv else r
    r0 = rr % spacing
    nlanes = (h - 1 - r0) // spacing + 1
    return r0, nlanes, flipv, fliph, nlanes * (w + spacing - 1) - (spacing - 1)


@jit_noalloc
def _flow_cell(k: int, h: int, w: int, r0: int, flipv: bool, fliph: bool, spacing: int) -> int:
    per = w + spacing - 1  # a lane's cells and its connector's down to the next lane
    lane = k // per
    pos = k - lane * per
    r = r0 + spacing * lane
    if pos < w:
        c = pos if lane % 2 == 0 else w - 1 - pos
    else:
        r += pos - w + 1
        c = w - 1 if lane % 2 == 0 else 0
    if flipv:
        r = h - 1 - r
    if fliph:
        c = w - 1 - c
    return r * w + c


def flow_path(
    h: int, w: int, start: tuple[int, int] = (0, 0), spacing: int = 2
) -> NDArray[np.int64]:
    """The flow path for an ``h`` x ``w`` field and ``start``, as an ``(n, 2)`` array; lanes
    ``spacing`` rows apart (:func:`flow_layout`).

    >>> fp = flow_path(11, 11)
    >>> len(fp), [int(r * 11 + c + 1) for r, c in fp[9:14]]
    (71, [10, 11, 22, 33, 32])
    """
    r0, _, flipv, fliph, n = flow_layout(h, w, start, spacing)
    cells = [_flow_cell(k, h, w, r0, flipv, fliph, spacing) for k in range(n)]
    flat = np.array(cells, dtype=np.int64)
    return np.stack([flat // w, flat % w], axis=1)


class TraccState(NamedTuple):
    """TRACC's state between calls: where it is on the flow path, the search scratch, and
    the frontier index of the final sweep."""

    lab: NDArray[np.int32]
    queue: NDArray[np.int32]  #: the search queue; every plan is written to its front
    ctr: NDArray[np.int64]  #: the searches' counters
    st: NDArray[np.int64]  #: [flow index k, flow index stood on or -1, phase, list cursor, indexed]
    fr: Frontier  #: the frontier index (built when the final sweep begins)
    inc: Incremental  #: the detour searches' D* Lite state (one flow cell at a time)
    r0: int  #: the first lane's row (of the mirrored field)
    flipv: bool
    fliph: bool
    nflow: int  #: flow cells
    spacing: int  #: rows between lanes: twice the sensor's reach (2 for the cross, the paper's)
    sweep_list: bool  #: the final sweep in the paper's list order (else nearest first)
    skip_sensed: bool
    seed_min: int  #: the fewest cells a detour's A* labels for its replans to be repairs


# the slots of TraccState.st; the last four: the last A* of a detour (its flow cell or -1,
# from where, its length, the trace length then), for a replan to seed D* Lite from
_K, _PREV, _PHASE, _U, _INDEXED, _LT, _LS, _LB, _LN = range(9)
#: ``replan="auto"``: the fewest cells an A* labels for its replans to be D* Lite repairs;
#: below, a fresh A* is cheaper than seeding (and touches less memory)
SEED_MIN = 2048


@jit_noalloc
def _footprint_known(know: NDArray[np.uint8], h: int, w: int, t: int) -> bool:
    """Whether ``t`` and its in-grid neighbours are all sensed already."""
    if know[t] == _UNKNOWN or know[t] == _UNREACHABLE:
        return False
    r = t // w
    c = t - r * w
    for j, ok in ((t - w, r > 0), (t - 1, c > 0), (t + 1, c < w - 1), (t + w, r < h - 1)):
        if ok and (know[j] == _UNKNOWN or know[j] == _UNREACHABLE):
            return False
    return True


@jit_noalloc
def _flow(truth: NDArray[np.uint8], ag: Agent, s: TraccState) -> int:
    """Phase 0: the flow path, with detours; returns a run code (RUN_OK once it is done)."""
    know = ag.know
    h = ag.h
    w = ag.w
    st = s.st
    queue = s.queue
    r0 = s.r0
    flipv = s.flipv
    fliph = s.fliph
    nflow = s.nflow
    k = st[_K]
    prev = st[_PREV]
    status = RUN_OK
    while True:
        if walking(ag):  # a detour to flow cell k
            status = walk(ag, truth, queue, -1)
            if status != RUN_OK:
                break
            if here(ag) == _flow_cell(k, h, w, r0, flipv, fliph, s.spacing):
                prev = k
                k += 1
            continue
        if k >= nflow:
            st[_PHASE] = 1
            break
        t = _flow_cell(k, h, w, r0, flipv, fliph, s.spacing)
        kt = know[t]
        cur = here(ag)
        if t == cur:
            prev = k
            k += 1
            continue
        if kt != _FREE and kt != _UNKNOWN:  # unsafe, outside or proved unreachable
            k += 1
            continue
        if s.skip_sensed and _footprint_known(know, h, w, t):  # the lean variant
            k += 1
            continue
        if prev == k - 1 and kt == _FREE:  # the next flow cell, next to the agent
            r = step(ag, truth, t, STEP_FLOW)
            if r < 0:
                status = -r
                break
            prev = k
            k += 1
            continue
        inc = s.inc
        if t == st[_LT] or goal(inc) == t:  # a replan: D* Lite repairs the last search
            if goal(inc) != t:
                seed_from_search(inc, h, w, t, st[_LS], st[_LB], s.ctr[0], st[_LN], s.lab, queue)
            st[_LT] = -1
            m = replan_path(know, h, w, cur, t, ag.path, ag.ctl[0], inc, queue)
            if m < 0:  # unreachable: the plain search collects t's region
                m = shortest_path(know, h, w, cur, t, s.lab, queue, s.ctr)
        else:  # the first search for t (or a small one): the A*, kept for a replan to seed from
            before = s.ctr[1]
            cells = s.ctr[2]
            m = shortest_path(know, h, w, cur, t, s.lab, queue, s.ctr)
            # one A* (not a short case, nor the BFS), and big enough for a repair to pay
            # (not with a wider sensor: D* Lite hears only of what the cross senses)
            ok = m > 0 and s.ctr[1] == before + 1 and s.ctr[2] - cells >= s.seed_min
            ok = ok and not wide_sensor(ag)
            st[_LT] = t if ok else -1
            st[_LS] = cur
            st[_LB] = m
            st[_LN] = ag.ctl[0]
        if m < 0:
            mark_unreachable(know, queue, -m)
            k += 1
            continue
        prev = -1
        plan_walk(ag, m, STEP_DETOUR, -1, True)
    st[_K] = k
    st[_PREV] = prev
    return status


@jit_noalloc
def _sweep_list(truth: NDArray[np.uint8], ag: Agent, s: TraccState) -> int:
    """Phase 1 in the paper's list (id) order: trips to each unchecked cell in turn."""
    know = ag.know
    h = ag.h
    w = ag.w
    st = s.st
    n_cells = h * w
    while True:
        if walking(ag):
            status = walk(ag, truth, s.queue, -1)
            if status != RUN_OK:
                return status
            continue
        u = st[_U]
        while u < n_cells and know[u] != _UNKNOWN:
            u += 1
        st[_U] = u
        if u == n_cells:
            st[_PHASE] = 2
            return RUN_OK
        m = shortest_path(know, h, w, here(ag), u, s.lab, s.queue, s.ctr)
        if m < 0:
            mark_unreachable(know, s.queue, -m)
            continue
        plan_walk(ag, m, STEP_SWEEP, u, True)


@jit
def _sweep_nearest(truth: NDArray[np.uint8], ag: Agent, s: TraccState) -> tuple[int, TraccState]:
    """Phase 1, nearest first: trips to the nearest unchecked cell until none is reachable.

    The nearest unchecked cell is found among the *frontier* (unknown cells next to a
    known-free cell — all reachable, and the only candidates) kept in a bucket index: the
    Manhattan-nearest frontier cells bound the search, and an A* towards them gives the same
    goal and path as a breadth-first search from the agent would, far more cheaply. Returns
    the state with the index (which grows).
    """
    know = ag.know
    h = ag.h
    w = ag.w
    st = s.st
    wide = wide_sensor(ag)
    if st[_INDEXED] == 0:  # the sweep begins: index the frontier
        fr = new_frontier(know, h, w)
        st[_INDEXED] = 1
    else:
        fr = s.fr
    status = RUN_OK
    while True:
        if walking(ag):
            status = walk_indexed(ag, truth, s.queue, fr)
            if status != RUN_OK:
                break
            continue
        if wide:  # the index follows what the cross senses: a plain search is exact
            goal, m = nearest_path(know, None, h, w, here(ag), s.lab, s.queue, s.ctr)
        else:
            goal, m = nearest(know, h, w, here(ag), fr, s.lab, s.queue, s.ctr)
        if goal < 0:
            st[_PHASE] = 2  # nothing unchecked is reachable any more
            break
        fr = reserve(fr, m)
        plan_walk(ag, m, STEP_SWEEP, goal, False)
    out = TraccState(
        s.lab, s.queue, s.ctr, st, fr, s.inc,
        s.r0, s.flipv, s.fliph, s.nflow, s.spacing, s.sweep_list, s.skip_sensed, s.seed_min,
    )  # fmt: skip
    return status, out


@jit
def _resume(truth: NDArray[np.uint8], ag: Agent, s: TraccState) -> tuple[int, TraccState]:
    while True:
        phase = s.st[_PHASE]
        if phase == 0:
            status = _flow(truth, ag, s)
        elif phase == 1 and s.sweep_list:
            status = _sweep_list(truth, ag, s)
        elif phase == 1:
            status, s = _sweep_nearest(truth, ag, s)
        else:
            return RUN_OK, s
        if status != RUN_OK:
            return status, s


def _init(h: int, w: int, start: int, params: dict[str, Any]) -> TraccState:
    spacing = 2 * int(params.get("_reach", 1))  # each lane's footprint meets the next's
    r0, _, flipv, fliph, nflow = flow_layout(h, w, divmod(start, w), spacing)
    lab, queue, ctr = new_scratch(h * w)
    st = np.zeros(12, np.int64)
    st[_PREV] = -1  # the flow cell the agent stands on: none yet
    st[_LT] = -1
    return TraccState(
        lab, queue, ctr, st, placeholder(), new_incremental(h * w),
        r0, flipv, fliph, nflow, spacing, params["sweep"] == "list", bool(params["skip_sensed"]),
        {"auto": SEED_MIN, "repair": 0, "search": 2**62}[params.get("replan", "auto")],
    )  # fmt: skip


def _progress(ag: Agent, s: TraccState) -> tuple[str, int, int | None]:
    """Cells sensed out of the field's cells, by phase. The count moves on every step that
    senses something: along the lanes, through a long detour (its replans follow newly
    sensed obstacles) and on every trip of the sweep (each ends by sensing its goal) — not
    only when the flow index moves on. Cells never sensed (inside walls, beyond the reach)
    keep the bar short of its end until the run ends."""
    phase = "flow path" if s.st[_PHASE] == 0 else "unchecked cells"
    return f"{phase}: cells sensed", K.sensed_count(ag.know), ag.h * ag.w


def precompile(part: str) -> None:
    """Compile (and cache on disk) one part of the kernel: ``"sweep"``, ``"flow"`` or
    ``"resume"`` (the whole kernel, which loads the other two from the cache if they are
    there), with exactly the types of a real run."""
    field = np.zeros(1, np.uint8)
    field.setflags(write=False)  # a Grid's cells are read-only, and numba types them apart
    ag = new_agent(1, 1, -1, 16)
    ag.path[0] = 0
    ag.ctl[0] = 1
    s = _init(1, 1, 0, {"sweep": "nearest", "skip_sensed": False, "replan": "auto"})
    if part == "sweep":
        _sweep_nearest(field, ag, s)
    elif part == "resume":
        _resume(field, ag, s)
    else:
        _flow(field, ag, s)


def warm(also: Callable[[], None] | None = None) -> None:
    """Make sure the compiled kernel is ready, compiling on both cores when the disk cache
    is empty (the first run after an install): a helper process compiles and caches the
    sweep while this one compiles the flow phase, then ``also()`` (the simulator's own
    kernels); the helper then compiles the whole kernel from the two cached phases. Safe
    if the helper fails: whatever is not cached is compiled here."""
    try:
        cold = not os.path.exists(_resume._cache._cache_file._index_path)  # type: ignore[attr-defined]
    except AttributeError:  # numba internals moved: just compile here
        cold = False
    if not cold:
        return
    helper = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "from gridcover.planners import tracc; "
            "tracc.precompile('sweep'); tracc.precompile('resume')",
        ],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    precompile("flow")
    if also is not None:
        also()
    try:
        helper.wait(timeout=300)
    except subprocess.TimeoutExpired:  # pragma: no cover - a stuck helper: compile here
        helper.kill()


#: TRACC as the paper gives it (with its open choices as parameters).
KERNEL = Kernel(
    init=_init,
    resume=_resume,
    capacity=lambda h, w, s: s.nflow + s.nflow // 4 + 16,
    progress=_progress,
    stats=lambda s: {
        "searches": int(s.ctr[1]),
        "labelled": int(s.ctr[2]),
        "detour_expanded": expanded(s.inc),
    },
    warm=warm,
)
