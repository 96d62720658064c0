"""TRACC — TRaversal Algorithm for Complete Coverage, as the paper gives it.

Thiayagarajan, K. and Balaji, C. G. (2012). *Traversal Algorithm for Complete Coverage.*
Journal of Computer Science 8(12): 2032-2041. doi:10.3844/jcssp.2012.2032.2041

Capabilities: online (senses as it goes, never reads the map), sensor = the cardinal cross,
goal = *sense* every sensable cell, complete on every map.

The algorithm (Table 2 and §3 of the paper):

1. **Flow path.** Serpentine lanes on every other row; at each lane's end a connector runs
   down the column to the next lane. On the 11x11 region: C1→C11, C22, C33→C23, C34,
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
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit
from gridcover.planners._search import (
    frontier_add,
    frontier_new,
    frontier_reserve,
    mark_unreachable,
    nearest_frontier_path,
    new_scratch,
    shortest_path,
)
from gridcover.sensors import sense_cross
from gridcover.sim import (
    RUN_BUDGET,
    RUN_FULL,
    RUN_ILLEGAL,
    RUN_OK,
    STEP_DETOUR,
    STEP_FLOW,
    STEP_START,
    STEP_SWEEP,
    Progress,
    RawTrace,
    enter,
    grow_trace,
    new_trace,
    run_kernel,
)

__all__ = ["flow_layout", "flow_path", "precompile", "run", "warm"]

_FREE = K.FREE
_UNKNOWN = K.UNKNOWN
_UNREACHABLE = K.UNREACHABLE


def flow_layout(h: int, w: int, start: tuple[int, int]) -> tuple[int, int, bool, bool, int]:
    """``(first_lane_row, n_lanes, flip_rows, flip_cols, n_flow_cells)`` of the flow path.

    Rows and columns are those of the mirrored field (see the module's *Deviations*).
    """
    r, c = start
    flipv = r > (h - 1) / 2
    fliph = c > (w - 1) / 2
    rr = h - 1 - r if flipv else r
    r0 = rr % 2
    nlanes = (h - 1 - r0) // 2 + 1
    return r0, nlanes, flipv, fliph, nlanes * (w + 1) - 1


@jit
def _flow_cell(k: int, h: int, w: int, r0: int, flipv: bool, fliph: bool) -> int:
    lane = k // (w + 1)
    pos = k - lane * (w + 1)
    r = r0 + 2 * lane
    if pos < w:
        c = pos if lane % 2 == 0 else w - 1 - pos
    else:
        r += 1
        c = w - 1 if lane % 2 == 0 else 0
    if flipv:
        r = h - 1 - r
    if fliph:
        c = w - 1 - c
    return r * w + c


def flow_path(h: int, w: int, start: tuple[int, int] = (0, 0)) -> NDArray[np.int64]:
    """The flow path for an ``h`` x ``w`` field and ``start``, as an ``(n, 2)`` array.

    >>> fp = flow_path(11, 11)
    >>> len(fp), [int(r * 11 + c + 1) for r, c in fp[9:14]]
    (71, [10, 11, 22, 33, 32])
    """
    r0, _, flipv, fliph, n = flow_layout(h, w, start)
    flat = np.array([_flow_cell(k, h, w, r0, flipv, fliph) for k in range(n)], dtype=np.int64)
    return np.stack([flat // w, flat % w], axis=1)


@jit
def _plan_blocked(know: NDArray[np.uint8], plan: NDArray[np.int32], frm: int, to: int) -> bool:
    for q in range(frm, to):
        k = know[plan[q]]
        if k != _FREE and k != _UNKNOWN:
            return True
    return False


# the resumable state of a run, kept in one small int64 array between calls of _phases
_N, _CUR, _K, _PREV, _PHASE, _U, _NEED = range(7)


@jit
def _walk(
    truth: NDArray[np.uint8],
    know: NDArray[np.uint8],
    h: int,
    w: int,
    path: NDArray[np.int32],
    kinds: NDArray[np.uint8],
    st: NDArray[np.int64],
    plan: NDArray[np.int32],
    m: int,
    kind: int,
    goal: int,
    budget: int,
) -> int:
    """Walk ``plan[:m]`` until its end, a newly sensed obstacle on the rest of it, or (with
    ``goal >= 0``) until ``goal`` is sensed. Returns a RUN_* status."""
    n = st[_N]
    cur = st[_CUR]
    status = RUN_OK
    for q in range(m):
        if budget >= 0 and n - 1 >= budget:
            status = RUN_BUDGET
            break
        n2 = enter(know, w, path, kinds, n, plan[q], kind)
        if n2 < 0:
            status = RUN_ILLEGAL
            break
        n = n2
        cur = plan[q]
        new_unsafe = sense_cross(truth, know, h, w, cur)
        if goal >= 0 and know[goal] != _UNKNOWN:
            break
        if new_unsafe > 0 and _plan_blocked(know, plan, q + 1, m):
            break  # replan (or skip the target, if it turned out unsafe)
    st[_N] = n
    st[_CUR] = cur
    return status


@jit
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


@jit
def _phases(
    truth: NDArray[np.uint8],
    know: NDArray[np.uint8],
    h: int,
    w: int,
    path: NDArray[np.int32],
    kinds: NDArray[np.uint8],
    st: NDArray[np.int64],
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
    r0: int,
    flipv: bool,
    fliph: bool,
    nflow: int,
    sweep_list: bool,
    budget: int,
    skip_sensed: bool,
) -> int:
    """Run from state ``st`` until the end (RUN_OK), a stop, or RUN_FULL (``st[_NEED]``)."""
    cap = path.shape[0]
    n_cells = h * w
    # ---- phase 0: the flow path, with detours (hot: state in locals, saved on leaving)
    n = st[_N]
    cur = st[_CUR]
    k = st[_K]
    prev = st[_PREV]
    status = RUN_OK
    while st[_PHASE] == 0:
        if k >= nflow:
            st[_PHASE] = 1
            break
        t = _flow_cell(k, h, w, r0, flipv, fliph)
        kt = know[t]
        if t == cur:
            prev = k
            k += 1
            continue
        if kt != _FREE and kt != _UNKNOWN:  # unsafe, outside or proved unreachable
            k += 1
            continue
        if skip_sensed and _footprint_known(know, h, w, t):  # the lean variant
            k += 1
            continue
        if prev == k - 1 and kt == _FREE:  # the next flow cell, next to the agent
            if budget >= 0 and n - 1 >= budget:
                status = RUN_BUDGET
                break
            if n + 1 > cap:
                st[_NEED] = n + 1
                status = RUN_FULL
                break
            n2 = enter(know, w, path, kinds, n, t, STEP_FLOW)
            if n2 < 0:
                status = RUN_ILLEGAL
                break
            n = n2
            cur = t
            sense_cross(truth, know, h, w, t)
            prev = k
            k += 1
            if k & 4095 == 0:  # for a progress report from another thread
                st[_K] = k
            continue
        m = shortest_path(know, h, w, cur, t, lab, queue, ctr)
        if m < 0:
            mark_unreachable(know, queue, -m)
            k += 1
            continue
        if n + m > cap:
            st[_NEED] = n + m
            status = RUN_FULL
            break
        prev = -1
        st[_N] = n
        st[_CUR] = cur
        st[_K] = k
        status = _walk(truth, know, h, w, path, kinds, st, queue, m, STEP_DETOUR, -1, budget)
        n = st[_N]
        cur = st[_CUR]
        if status != RUN_OK:
            break
        if cur == t:
            prev = k
            k += 1
    st[_N] = n
    st[_CUR] = cur
    st[_K] = k
    st[_PREV] = prev
    if status != RUN_OK:
        return status
    # ---- phase 1 (list order; the nearest-first order is _sweep_nearest)
    while st[_PHASE] == 1 and sweep_list:
        cur = st[_CUR]
        u = st[_U]
        while u < n_cells and know[u] != _UNKNOWN:
            u += 1
        st[_U] = u
        if u == n_cells:
            st[_PHASE] = 2
            break
        goal = u
        m = shortest_path(know, h, w, cur, goal, lab, queue, ctr)
        if m < 0:
            mark_unreachable(know, queue, -m)
            continue
        if st[_N] + m > cap:
            st[_NEED] = st[_N] + m
            return RUN_FULL
        status = _walk(truth, know, h, w, path, kinds, st, queue, m, STEP_SWEEP, goal, budget)
        if status != RUN_OK:
            return status
    return RUN_OK


@jit
def _sweep_nearest(
    truth: NDArray[np.uint8],
    know: NDArray[np.uint8],
    h: int,
    w: int,
    path: NDArray[np.int32],
    kinds: NDArray[np.uint8],
    st: NDArray[np.int64],
    lab: NDArray[np.int32],
    queue: NDArray[np.int32],
    ctr: NDArray[np.int64],
    budget: int,
) -> tuple[NDArray[np.int32], NDArray[np.uint8], int]:
    """Phase 1, nearest first: trips to the nearest unchecked cell until none is reachable.

    The nearest unchecked cell is found among the *frontier* (unknown cells next to a
    known-free cell — all reachable, and the only candidates) kept in a bucket index: the
    Manhattan-nearest frontier cells bound the search, and an A* towards them gives the same
    goal and path as a breadth-first search from the agent would, far more cheaply.
    """
    n_cells = h * w
    count = 0
    for i in range(n_cells):
        if know[i] == _UNKNOWN and _next_to_free(know, h, w, i):
            count += 1
    head, nxt, cell, meta = frontier_new(h, w, count + 1024)
    _index_frontier(know, h, w, head, nxt, cell, meta)
    goals = np.empty(64, np.int32)
    while True:
        cur = st[_CUR]
        goal, m = nearest_frontier_path(
            know, h, w, cur, head, nxt, cell, meta, goals, lab, queue, ctr
        )
        if goal < 0:
            break  # nothing unchecked is reachable any more
        n = st[_N]
        if n + m > path.shape[0]:
            path, kinds = grow_trace(path, kinds, n, n + m)
        nxt, cell = frontier_reserve(nxt, cell, meta, 12 * m)  # <= 12 new entries a step
        status = _sweep_trip(
            truth, know, h, w, path, kinds, st, queue, m, goal, budget, head, nxt, cell, meta
        )
        if status != RUN_OK:
            return path, kinds, status
    st[_PHASE] = 2
    return path, kinds, RUN_OK


@jit
def _index_frontier(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    head: NDArray[np.int32],
    nxt: NDArray[np.int32],
    cell: NDArray[np.int32],
    meta: NDArray[np.int64],
) -> None:
    for i in range(h * w):
        if know[i] == _UNKNOWN and _next_to_free(know, h, w, i):
            frontier_add(head, nxt, cell, meta, w, i)


@jit
def _sweep_trip(
    truth: NDArray[np.uint8],
    know: NDArray[np.uint8],
    h: int,
    w: int,
    path: NDArray[np.int32],
    kinds: NDArray[np.uint8],
    st: NDArray[np.int64],
    plan: NDArray[np.int32],
    m: int,
    goal: int,
    budget: int,
    head: NDArray[np.int32],
    nxt: NDArray[np.int32],
    cell: NDArray[np.int32],
    meta: NDArray[np.int64],
) -> int:
    """Walk one sweep trip until ``goal`` is sensed, indexing the new frontier on the way."""
    n = st[_N]
    status = RUN_OK
    for q in range(m):
        if budget >= 0 and n - 1 >= budget:
            status = RUN_BUDGET
            break
        nx = plan[q]
        n2 = enter(know, w, path, kinds, n, nx, STEP_SWEEP)
        if n2 < 0:
            status = RUN_ILLEGAL
            break
        n = n2
        st[_CUR] = nx
        # which neighbours are unknown now: those sensed free next join the frontier's edge
        r = nx // w
        c = nx - r * w
        up = r > 0 and know[nx - w] == _UNKNOWN
        lf = c > 0 and know[nx - 1] == _UNKNOWN
        rt = c < w - 1 and know[nx + 1] == _UNKNOWN
        dn = r < h - 1 and know[nx + w] == _UNKNOWN
        sense_cross(truth, know, h, w, nx)
        if up and know[nx - w] == _FREE:
            _index_unknown_around(know, h, w, nx - w, head, nxt, cell, meta)
        if lf and know[nx - 1] == _FREE:
            _index_unknown_around(know, h, w, nx - 1, head, nxt, cell, meta)
        if rt and know[nx + 1] == _FREE:
            _index_unknown_around(know, h, w, nx + 1, head, nxt, cell, meta)
        if dn and know[nx + w] == _FREE:
            _index_unknown_around(know, h, w, nx + w, head, nxt, cell, meta)
        if know[goal] != _UNKNOWN:
            break
    st[_N] = n
    return status


@jit
def _next_to_free(know: NDArray[np.uint8], h: int, w: int, i: int) -> bool:
    r = i // w
    c = i - r * w
    return bool(
        (r > 0 and know[i - w] == _FREE)
        or (c > 0 and know[i - 1] == _FREE)
        or (c < w - 1 and know[i + 1] == _FREE)
        or (r < h - 1 and know[i + w] == _FREE)
    )


@jit
def _index_unknown_around(
    know: NDArray[np.uint8],
    h: int,
    w: int,
    i: int,
    head: NDArray[np.int32],
    nxt: NDArray[np.int32],
    cell: NDArray[np.int32],
    meta: NDArray[np.int64],
) -> None:
    """``i`` has just been sensed free: its unknown neighbours join the frontier."""
    r = i // w
    c = i - r * w
    if r > 0 and know[i - w] == _UNKNOWN:
        frontier_add(head, nxt, cell, meta, w, i - w)
    if c > 0 and know[i - 1] == _UNKNOWN:
        frontier_add(head, nxt, cell, meta, w, i - 1)
    if c < w - 1 and know[i + 1] == _UNKNOWN:
        frontier_add(head, nxt, cell, meta, w, i + 1)
    if r < h - 1 and know[i + w] == _UNKNOWN:
        frontier_add(head, nxt, cell, meta, w, i + w)


@jit
def _tracc_kernel(
    truth: NDArray[np.uint8],
    h: int,
    w: int,
    start: int,
    r0: int,
    flipv: bool,
    fliph: bool,
    nflow: int,
    sweep_list: bool,
    budget: int,
    capacity: int,
    st: NDArray[np.int64],
    skip_sensed: bool,
) -> tuple[NDArray[np.int32], NDArray[np.uint8], int, int, NDArray[np.int64]]:
    n_cells = h * w
    know = np.zeros(n_cells, np.uint8)
    lab, queue, ctr = new_scratch(n_cells)
    path, kinds = new_trace(capacity)
    path[0] = start
    kinds[0] = STEP_START
    sense_cross(truth, know, h, w, start)
    st[_N] = 1
    st[_CUR] = start
    st[_PREV] = -1  # index of the flow cell the agent stands on, or -1
    while True:
        status = _phases(
            truth,
            know,
            h,
            w,
            path,
            kinds,
            st,
            lab,
            queue,
            ctr,
            r0,
            flipv,
            fliph,
            nflow,
            sweep_list,
            budget,
            skip_sensed,
        )
        if status != RUN_FULL:
            break
        path, kinds = grow_trace(path, kinds, st[_N], st[_NEED])
    if status == RUN_OK and st[_PHASE] == 1:
        path, kinds, status = _sweep_nearest(
            truth, know, h, w, path, kinds, st, lab, queue, ctr, budget
        )
    return path, kinds, int(st[_N]), status, ctr


def run(
    truth: NDArray[np.uint8],
    h: int,
    w: int,
    start: int,
    params: dict[str, Any],
    budget: int,
    progress: Progress | None = None,
) -> RawTrace:
    """Run TRACC; ``truth`` is only handed to the simulator's sensor.

    With ``progress``, the compiled kernel runs in a worker thread (it releases the GIL)
    and ``progress(phase, done, total)`` is called about ten times a second.
    """
    r0, _, flipv, fliph, nflow = flow_layout(h, w, divmod(start, w))
    st = np.zeros(8, np.int64)
    args = (
        truth,
        h,
        w,
        start,
        r0,
        flipv,
        fliph,
        nflow,
        params["sweep"] == "list",
        budget,
        nflow + nflow // 4 + 16,
        st,
        bool(params["skip_sensed"]),
    )

    def report() -> None:
        if progress is not None:
            if st[_PHASE] == 0:
                progress("flow path", int(st[_K]), nflow)
            else:
                progress("unchecked cells", int(st[_N]) - 1, None)

    path, kinds, n, status, ctr = run_kernel(_tracc_kernel, args, report if progress else None)
    stats = {"searches": int(ctr[1]), "labelled": int(ctr[2])}
    return RawTrace(path[:n], kinds[:n], status, stats)


def _dummy_state() -> tuple[Any, ...]:
    """Arguments of the kernel's parts for a 1x1 field, typed exactly as a real run's."""
    dummy = np.zeros(1, np.uint8)
    dummy.setflags(write=False)  # a Grid's cells are read-only, and numba types them apart
    lab, queue, ctr = new_scratch(1)
    path, kinds = new_trace(16)
    path[0] = 0
    st = np.zeros(8, np.int64)
    st[_N] = 1
    st[_PHASE] = 1
    return dummy, np.ones(1, np.uint8), lab, queue, ctr, path, kinds, st


def precompile(part: str) -> None:
    """Compile (and cache on disk) one part of the kernel: ``"sweep"`` or ``"phases"``."""
    truth, know, lab, queue, ctr, path, kinds, st = _dummy_state()
    if part == "sweep":
        _sweep_nearest(truth, know, 1, 1, path, kinds, st, lab, queue, ctr, -1)
    else:
        _phases(
            truth, know, 1, 1, path, kinds, st, lab, queue, ctr, 0, False, False, 1, True, -1, False
        )


def warm(also: Callable[[], None] | None = None) -> None:
    """Make sure the compiled kernel is ready, compiling on both cores when the disk cache
    is empty (the first run after an install): a helper process compiles and caches the
    sweep while this one compiles the flow phase, then ``also()`` (the simulator's own
    kernels). Safe if the helper fails: whatever is not cached is compiled here."""
    try:
        cold = not os.path.exists(_tracc_kernel._cache._cache_file._index_path)  # type: ignore[attr-defined]
    except AttributeError:  # numba internals moved: just compile here
        cold = False
    if not cold:
        return
    helper = subprocess.Popen(
        [sys.executable, "-c", "from gridcover.planners import tracc; tracc.precompile('sweep')"],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    precompile("phases")
    if also is not None:
        also()
    try:
        helper.wait(timeout=300)
    except subprocess.TimeoutExpired:  # pragma: no cover - a stuck helper: compile here
        helper.kill()
