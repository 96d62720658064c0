"""Metrics of a coverage run, and what it found, computed from the path and the ground truth.

:func:`summarise` does it in a few compiled passes with one byte of flags per cell (plus a
BFS queue for the start's component), so it scales with the grid like the run itself.

* ``moves`` — steps taken (path cells − 1), a diagonal step counting one.
* ``length`` — the path's length in cells: a step to a 4-neighbour counts 1, a diagonal
  step √2 (so ``length == moves`` for a 4-connected path).
* ``turns`` — by the run's motion model (``summarise(..., motion=)``): with 4, the number of
  heading changes between consecutive moves, a 90° turn and a U-turn each counting one;
  with 8, the total heading change in 45° units (45° = 1, 90° = 2, 135° = 3, a U-turn 4).
  The unit is not 360°/motion for motion 4 (a U-turn would be 2): it is the count as the
  paper's turns were always counted.
* ``visited`` — distinct cells entered; ``revisits`` = path cells − visited.
* ``sensed`` — cells inside the area (not *outside*) in the sensor footprint of the path
  (with line of sight, only the cells the path saw).
* ``sensable`` — cells inside the area in the footprint of the start's 4-connected free
  component (with line of sight, the cells some cell of it sees): everything an agent could
  sense from where it can go.
* ``coverage`` — sensed ∩ sensable ÷ sensable.
* ``visit_coverage`` — visited ÷ free cells of the start's component.
* ``interior_obstacles`` — obstacle cells that are not sensable (with the cross: no cell of the
  start's component touches them, they are inside solid walls): nobody could sense them, so
  they are not listed as *unsensed*.
* ``flow_redundancy`` — the paper's Rr: the share of sensed cells lying in the footprint of
  two or more *lanes*, a lane being a maximal run of two or more path cells moving
  horizontally in one direction (a diagonal step is not horizontal: it ends a lane). See
  ``docs/metrics.md`` for why this reading of Rr = Uc/Cc gives the paper's 45.45 %.
* ``seconds`` — wall time of the planner's run (not of metrics or output).

The sensor (:mod:`gridcover.sensors`) changes ``sensed``, ``sensable`` (so ``coverage``),
``interior_obstacles`` and the unsensed cells. ``flow_redundancy`` is the cross's whatever
the sensor — a lane's footprint is its row and the rows beside it, and the share is of the
cells the cross would have sensed — so a path has one Rr. A *blocked* cell stays an unsensed
cell whose four neighbours are sensed unsafe cells (sensed by the run's sensor). The cross
has its own passes; the general ones loop over the sensor's offset and ray tables.

Motion 8 (diagonal steps without corner cutting) changes ``length`` and ``turns`` only:
the footprints are of the cells the path enters, whatever the step between them, and the
start's component is the same 4-connected one (a diagonal step between free cells whose
two side cells are free has the 4-connected way round through either side, so both models
reach the same cells).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from gridcover._jit import jit, jit_noalloc
from gridcover.errors import InvalidParameterError
from gridcover.grid import FREE, OBSTACLE, OUTSIDE
from gridcover.sensors import Sensor, parse_sensor

__all__ = ["Summary", "footprint_mask", "precompile", "sensable_mask", "sensing_bound", "summarise"]


#: The steps of each motion model, up to sign (|F ∖ (F + d)| = |F ∖ (F − d)| for any
#: footprint F: shifting F ∩ (F − d) by d gives (F + d) ∩ F).
_STEPS: dict[int, tuple[tuple[int, int], ...]] = {
    4: ((0, 1), (1, 0)),
    8: ((0, 1), (1, 0), (1, 1), (1, -1)),
}
#: The motion models the metrics know: 4 (cardinal steps), 8 (diagonal steps too).
_MOTIONS = (4, 8)
_SQRT2 = math.sqrt(2.0)


def _check_motion(motion: object) -> int:
    """``motion`` as an int, or a one-line InvalidParameterError naming the valid values."""
    if isinstance(motion, (int, np.integer)) and not isinstance(motion, bool):
        m = int(motion)
        if m in _MOTIONS:
            return m
    raise InvalidParameterError(
        f"unknown motion {motion!r}: use 4 (cardinal steps) or 8 (also diagonal steps)"
    )


def sensing_bound(sensable: int, sensor: Sensor | str | None = None, motion: int = 4) -> int:
    """The sensing lower bound ⌈(N − |F|)/m⌉ on the moves that sense ``N`` cells; 0 for
    ``N`` ≤ |F|.

    |F| is the size of the sensor's footprint (the most the start senses) and ``m`` the most
    cells one step can add to the union of footprints (:meth:`Sensor.most_new` over the
    steps of ``motion``: 4 — the four neighbours; 8 — the diagonals too). With the cross
    (the default) that is ⌈(N − 5)/3⌉. Line of sight only hides cells, and what a path sees
    lies in the union of its cells' footprints, which grows by at most ``m`` a step — so the
    bound computed without line of sight holds with it (one step may *see* more than ``m``
    new cells, the union never grows by more).
    """
    s = parse_sensor(sensor)
    motion = _check_motion(motion)
    f = int(s.offsets.shape[0])
    m = s.most_new(_STEPS[motion])
    return max(0, -(-(sensable - f) // m))


_OBST = OBSTACLE
_OUT = OUTSIDE
_SENSED = 1
_VISITED = 2
_LANE1 = 4
_LANE2 = 8
_COMP = 16
_SEEN_FROM = 32  # general sensor: a path cell whose footprint is marked
_SABLE = 64  # general sensor: sensable


@jit_noalloc
def _footprint(path: NDArray[np.int32], h: int, w: int, fl: NDArray[np.uint8], bit: int) -> None:
    for q in range(path.shape[0]):
        i = path[q]
        r = i // w
        c = i - r * w
        fl[i] |= bit
        if r > 0:
            fl[i - w] |= bit
        if c > 0:
            fl[i - 1] |= bit
        if c < w - 1:
            fl[i + 1] |= bit
        if r < h - 1:
            fl[i + w] |= bit


@jit_noalloc
def _lane_bump(fl: NDArray[np.uint8], i: int) -> None:
    if fl[i] & _LANE1:
        fl[i] |= _LANE2
    else:
        fl[i] |= _LANE1


@jit_noalloc
def _path_pass(
    path: NDArray[np.int32], h: int, w: int, fl: NDArray[np.uint8]
) -> tuple[int, int, int, int, float]:
    """Flags visited/sensed/lane bits; returns ``(turns, visited, diagonal, jumps,
    jump_length)``: ``turns`` as motion 4 counts them (the changes of step), the diagonal
    steps, and the steps to no neighbour (which the verifier rejects) with their total
    Euclidean length.

    One pass; the row and column are carried along (a step changes them by at most one), so
    there is no division per step. A flat step decodes to a neighbour only when the column
    it implies is on the grid (on a grid two wide a flat +1 from the last column is a
    diagonal step; on a wider one, a jump to the next row); any other step recomputes the
    row and column. A lane is a run of steps along the row (column ±1) in one direction.
    """
    n = path.shape[0]
    visited = 0
    turns = 0
    diagonal = 0
    jumps = 0
    jump_length = 0.0
    i = path[0]
    r = i // w
    c = i - r * w
    prev_d = 0
    prev_hd = 0  # the previous step along the row: +1, -1, or 0 (not along the row)
    run_start = 0  # index where the current run along the row started
    for q in range(n):
        i = path[q]
        if q > 0:
            d = i - path[q - 1]
            hd = 0
            if d == w:  # vertical first: on a one-column grid d == w == 1
                r += 1
            elif d == -w:
                r -= 1
            elif d == 1 and c < w - 1:
                c += 1
                hd = 1
            elif d == -1 and c > 0:
                c -= 1
                hd = -1
            elif d == w + 1 and c < w - 1:
                r += 1
                c += 1
                diagonal += 1
            elif d == w - 1 and c > 0:
                r += 1
                c -= 1
                diagonal += 1
            elif d == 1 - w and c < w - 1:
                r -= 1
                c += 1
                diagonal += 1
            elif d == -1 - w and c > 0:
                r -= 1
                c -= 1
                diagonal += 1
            else:  # not a step to a neighbour
                pr = r
                pc = c
                r = i // w
                c = i - r * w
                jumps += 1
                jump_length += np.sqrt(float((r - pr) ** 2 + (c - pc) ** 2))
            if q > 1 and d != prev_d:
                turns += 1
            # a run along the row in one direction ends where the direction changes
            if hd != prev_hd or hd == 0:
                if q - 1 > run_start and prev_hd != 0:
                    _lane(path, run_start, q - 1, h, w, fl)
                run_start = q - 1
            prev_d = d
            prev_hd = hd
        f = fl[i]
        if f & _VISITED == 0:
            fl[i] = f | _VISITED | _SENSED
            visited += 1
            if r > 0:
                fl[i - w] |= _SENSED
            if c > 0:
                fl[i - 1] |= _SENSED
            if c < w - 1:
                fl[i + 1] |= _SENSED
            if r < h - 1:
                fl[i + w] |= _SENSED
    if n - 1 > run_start and prev_hd != 0:
        _lane(path, run_start, n - 1, h, w, fl)
    return turns, visited, diagonal, jumps, jump_length


@jit_noalloc
def _heading8(dr: int, dc: int) -> int:
    """The heading of a step by the signs of its row and column change, in 45° units
    clockwise from east (0 east, 1 south-east, 2 south, … 7 north-east); -1 for no change."""
    if dr == 0:
        if dc == 0:
            return -1
        return 0 if dc > 0 else 4
    if dr > 0:
        return 2 if dc == 0 else (1 if dc > 0 else 3)
    return 6 if dc == 0 else (7 if dc > 0 else 5)


@jit_noalloc
def _turns8(path: NDArray[np.int32], w: int) -> int:
    """Motion 8's ``turns``: the total heading change between consecutive steps in 45°
    units (a step's heading by the signs of its row and column change; a step that stays
    put has none and is skipped)."""
    turns = 0
    prev = -1
    i = path[0]
    r = i // w
    c = i - r * w
    for q in range(1, path.shape[0]):
        i = path[q]
        pr = r
        pc = c
        r = i // w
        c = i - r * w
        head = _heading8(r - pr, c - pc)
        if head < 0:
            continue
        if prev >= 0:
            t = abs(head - prev)
            turns += 8 - t if t > 4 else t
        prev = head
    return turns


@jit_noalloc
def _lane(path: NDArray[np.int32], q0: int, q1: int, h: int, w: int, fl: NDArray[np.uint8]) -> None:
    """Count the footprint of the lane ``path[q0..q1]`` (a horizontal run) once per cell."""
    lo = min(path[q0], path[q1])
    hi = max(path[q0], path[q1])
    r = lo // w
    c_lo = lo - r * w
    c_hi = hi - r * w
    for i in range(lo, hi + 1):
        _lane_bump(fl, i)
        if r > 0:
            _lane_bump(fl, i - w)
        if r < h - 1:
            _lane_bump(fl, i + w)
    if c_lo > 0:
        _lane_bump(fl, lo - 1)
    if c_hi < w - 1:
        _lane_bump(fl, hi + 1)


class _Tables(NamedTuple):
    """A sensor's tables for the general passes, on a grid ``w`` wide."""

    sensor: Sensor
    offsets: NDArray[np.int32]  # (k, 2) (drow, dcol)
    flat: NDArray[np.int64]  # (k,) drow * w + dcol
    ray_ptr: NDArray[np.int32]  # (k + 1,) offset q's ray is ray_*[ray_ptr[q]:ray_ptr[q + 1]]
    ray_cells: NDArray[np.int32]  # (n, 2)
    ray_flat: NDArray[np.int64]  # (n,)
    reach: int  # the largest |drow| or |dcol|: a cell that far from the border needs no checks


_NO_RAYS = np.zeros((0, 2), np.int32)


def _tables(sensor: Sensor | str | None, h: int, w: int) -> _Tables | None:
    """The sensor (capped to the grid) and its offset and ray tables; None for the cross,
    which has passes of its own (a cross sees its neighbours whatever the line of sight)."""
    s = parse_sensor(sensor)
    if s.kind == "cross":
        return None
    s = s.capped(h, w)
    off = np.ascontiguousarray(s.offsets, np.int32)
    if s.los:
        ptr, cells = (np.ascontiguousarray(x, np.int32) for x in s.rays)
    else:
        ptr, cells = np.zeros(off.shape[0] + 1, np.int32), _NO_RAYS
    flat = off[:, 0].astype(np.int64) * w + off[:, 1]
    ray_flat = cells[:, 0].astype(np.int64) * w + cells[:, 1]
    reach = int(np.abs(off).max())
    return _Tables(s, off, flat, ptr, cells, ray_flat, reach)


@jit_noalloc
def _mark_footprint(
    truth: NDArray[np.uint8],
    fl: NDArray[np.uint8],
    h: int,
    w: int,
    r: int,
    c: int,
    offsets: NDArray[np.int32],
    flat: NDArray[np.int64],
    los: bool,
    ray_ptr: NDArray[np.int32],
    ray_cells: NDArray[np.int32],
    ray_flat: NDArray[np.int64],
    reach: int,
    bit: int,
) -> None:
    """Set ``bit`` on the in-grid cells of the sensor's footprint at ``(r, c)`` — with
    ``los`` only those in sight: no cell of the offset's ray (in the grid) is an obstacle;
    outside cells block nothing. A cell already flagged is skipped before its ray is
    walked. Away from the border (``reach``) the flat offsets need no bounds checks."""
    i = r * w + c
    if reach <= r < h - reach and reach <= c < w - reach:
        for q in range(flat.shape[0]):
            j = i + flat[q]
            if fl[j] & bit:
                continue
            if los:
                seen = True
                for p in range(ray_ptr[q], ray_ptr[q + 1]):
                    if truth[i + ray_flat[p]] == _OBST:
                        seen = False
                        break
                if not seen:
                    continue
            fl[j] |= bit
        return
    for q in range(offsets.shape[0]):
        rr = r + offsets[q, 0]
        cc = c + offsets[q, 1]
        if rr < 0 or rr >= h or cc < 0 or cc >= w:
            continue
        j = rr * w + cc
        if fl[j] & bit:
            continue
        if los:
            seen = True
            for p in range(ray_ptr[q], ray_ptr[q + 1]):
                br = r + ray_cells[p, 0]
                bc = c + ray_cells[p, 1]
                if 0 <= br < h and 0 <= bc < w and truth[br * w + bc] == _OBST:
                    seen = False
                    break
            if not seen:
                continue
        fl[j] |= bit


@jit_noalloc
def _path_footprint(
    truth: NDArray[np.uint8],
    path: NDArray[np.int32],
    h: int,
    w: int,
    fl: NDArray[np.uint8],
    offsets: NDArray[np.int32],
    flat: NDArray[np.int64],
    los: bool,
    ray_ptr: NDArray[np.int32],
    ray_cells: NDArray[np.int32],
    ray_flat: NDArray[np.int64],
    reach: int,
    bit: int,
) -> None:
    """Set ``bit`` on the footprint of every distinct cell of ``path`` (``_SEEN_FROM`` marks
    the cells done)."""
    for q in range(path.shape[0]):
        i = path[q]
        if fl[i] & _SEEN_FROM:
            continue
        fl[i] |= _SEEN_FROM
        r = i // w
        _mark_footprint(
            truth, fl, h, w, r, i - r * w, offsets, flat, los, ray_ptr, ray_cells, ray_flat,
            reach, bit,
        )  # fmt: skip


@jit_noalloc
def _sensable_pass(
    truth: NDArray[np.uint8],
    h: int,
    w: int,
    fl: NDArray[np.uint8],
    offsets: NDArray[np.int32],
    flat: NDArray[np.int64],
    los: bool,
    ray_ptr: NDArray[np.int32],
    ray_cells: NDArray[np.int32],
    ray_flat: NDArray[np.int64],
    reach: int,
) -> None:
    """Flag ``_SABLE`` on the footprint (in sight, with ``los``) of the start's component."""
    for r in range(h):
        for c in range(w):
            if fl[r * w + c] & _COMP:
                _mark_footprint(
                    truth, fl, h, w, r, c, offsets, flat, los, ray_ptr, ray_cells, ray_flat,
                    reach, _SABLE,
                )  # fmt: skip


@jit_noalloc
def _closed_component(
    truth: NDArray[np.uint8], h: int, w: int, start: int, path: NDArray[np.int32],
    fl: NDArray[np.uint8],
) -> int:  # fmt: skip
    """The start's free component read off a path of 4-steps, without labelling: flag it
    ``_COMP`` and return its size, or return -1 (nothing flagged) when this cannot prove it.

    Called only when every step of ``path`` is to a 4-neighbour (:func:`_path_pass` found
    no diagonal step and no jump). If the path starts at ``start`` and every cell of it is
    free, every free cell of its cross footprint (``_SENSED``) is 4-connected to ``start``;
    if moreover no free cell outside that set lies next to one inside (one pass over the
    grid), the set is closed, so it is the whole component. That holds after every complete
    cross run; else the caller labels. Branch-free passes: about 2 ms on 1000², against
    4–8 ms for the labelling.
    """
    n = path.shape[0]
    if n == 0 or path[0] != start:
        return -1
    bad = 0
    for q in range(n):
        bad |= truth[path[q]]  # FREE is 0
    if bad:
        return -1
    for r in range(h):
        row = r * w
        for c in range(w - 1):
            i = row + c
            bad |= (truth[i] == FREE) & (truth[i + 1] == FREE) & ((fl[i] ^ fl[i + 1]) & _SENSED)
        if r + 1 < h:
            for c in range(w):
                i = row + c
                bad |= (truth[i] == FREE) & (truth[i + w] == FREE) & ((fl[i] ^ fl[i + w]) & _SENSED)
        if bad:
            return -1
    size = 0
    for i in range(h * w):
        m = (truth[i] == FREE) & (fl[i] & _SENSED)
        fl[i] |= m << 4  # _COMP == 16
        size += m
    return size


def _component(
    truth: NDArray[np.uint8],
    h: int,
    w: int,
    start: int,
    fl: NDArray[np.uint8],
    passable: NDArray[np.bool_] | None = None,
) -> int:
    """Flag the 4-connected free component of ``start`` (of ``passable`` cells when given:
    the cells a robot with clearance may enter); return its size.

    scipy's connected-component labelling (C, cache-friendly) does it about twice as fast as
    a compiled breadth-first search, with the same 4 bytes a cell.
    """
    ok = truth.reshape(h, w) == FREE if passable is None else passable.reshape(h, w)
    if not ok.reshape(-1)[start]:
        return 0
    from scipy import ndimage

    lab, _ = ndimage.label(ok)
    comp = lab.reshape(-1) == lab.reshape(-1)[start]
    del lab
    fl |= comp.view(np.uint8) << 4  # _COMP == 16
    return int(np.count_nonzero(comp))


@jit_noalloc
def _is_blocked(
    truth: NDArray[np.uint8], fl: NDArray[np.uint8], h: int, w: int, r: int, c: int
) -> bool:
    """An unsensed cell whose every in-grid neighbour is a sensed unsafe cell."""
    i = r * w + c
    if r > 0 and not (fl[i - w] & _SENSED and truth[i - w] != FREE):
        return False
    if c > 0 and not (fl[i - 1] & _SENSED and truth[i - 1] != FREE):
        return False
    if c < w - 1 and not (fl[i + 1] & _SENSED and truth[i + 1] != FREE):
        return False
    return not (r < h - 1 and not (fl[i + w] & _SENSED and truth[i + w] != FREE))


@jit_noalloc
def _near(fl: NDArray[np.uint8], h: int, w: int, r: int, c: int) -> bool:
    """Whether cell ``(r, c)`` lies in the footprint of the start's component."""
    i = r * w + c
    return bool(
        fl[i] & _COMP
        or (r > 0 and fl[i - w] & _COMP)
        or (c > 0 and fl[i - 1] & _COMP)
        or (c < w - 1 and fl[i + 1] & _COMP)
        or (r < h - 1 and fl[i + w] & _COMP)
    )


@jit_noalloc
def _sensable_at(fl: NDArray[np.uint8], h: int, w: int, r: int, c: int, flagged: bool) -> bool:
    """Whether cell ``(r, c)`` is sensable: flagged ``_SABLE`` (any sensor's pass) when
    ``flagged``, else in the cross footprint of the start's component (:func:`_near`)."""
    if flagged:
        return bool(fl[r * w + c] & _SABLE)
    return _near(fl, h, w, r, c)


@jit_noalloc
def _cell_pass(
    truth: NDArray[np.uint8], h: int, w: int, fl: NDArray[np.uint8], flagged: bool
) -> tuple[int, int, int, int, int, int, int, int]:
    """``(sensed, sensable, covered, redundant, found, unsensed, blocked, interior)`` counts
    (``flagged``: as :func:`_sensable_at`).

    *Unsensed* (not scanned) cells are the free cells and the sensable cells that were not
    sensed; an obstacle cell no reachable cell touches (inside a solid wall) is *interior*
    and counted apart.
    """
    sensed = sensable = covered = redundant = found = unsensed = blocked = interior = 0
    for r in range(h):
        for c in range(w):
            i = r * w + c
            t = truth[i]
            if t == _OUT:
                continue
            f = fl[i]
            s = f & _SENSED
            near = _sensable_at(fl, h, w, r, c, flagged)
            if s:
                sensed += 1
                if t == _OBST:
                    found += 1
            elif t == FREE or near:
                unsensed += 1
                if _is_blocked(truth, fl, h, w, r, c):
                    blocked += 1
            else:
                interior += 1
            if f & _LANE2:
                redundant += 1
            if near:
                sensable += 1
                if s:
                    covered += 1
    return sensed, sensable, covered, redundant, found, unsensed, blocked, interior


@jit
def _extract(
    truth: NDArray[np.uint8],
    h: int,
    w: int,
    fl: NDArray[np.uint8],
    found: int,
    unsensed: int,
    blocked: int,
    flagged: bool,
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    fo = np.empty((found, 2), np.int64)
    un = np.empty((unsensed, 2), np.int64)
    bl = np.empty((blocked, 2), np.int64)
    a = b = k = 0
    for r in range(h):
        for c in range(w):
            i = r * w + c
            t = truth[i]
            if t == _OUT:
                continue
            if fl[i] & _SENSED:
                if t == _OBST:
                    fo[a, 0] = r
                    fo[a, 1] = c
                    a += 1
            elif t == FREE or _sensable_at(fl, h, w, r, c, flagged):
                un[b, 0] = r
                un[b, 1] = c
                b += 1
                if _is_blocked(truth, fl, h, w, r, c):
                    bl[k, 0] = r
                    bl[k, 1] = c
                    k += 1
    return fo, un, bl


@jit_noalloc
def _count_inside(truth: NDArray[np.uint8], fl: NDArray[np.uint8], bit: int) -> int:
    """How many cells inside the area have ``bit``."""
    n = 0
    for i in range(truth.shape[0]):
        if fl[i] & bit and truth[i] != _OUT:
            n += 1
    return n


def _args(
    tb: _Tables,
) -> tuple[
    NDArray[np.int32], NDArray[np.int64], bool, NDArray[np.int32], NDArray[np.int32],
    NDArray[np.int64], int,
]:  # fmt: skip
    """The compiled passes' sensor arguments."""
    return tb.offsets, tb.flat, tb.sensor.los, tb.ray_ptr, tb.ray_cells, tb.ray_flat, tb.reach


@dataclass(frozen=True)
class Summary:
    """What :func:`summarise` computes: the metrics dict and the cells found."""

    metrics: dict[str, Any]
    obstacles_found: NDArray[np.int64]
    unsensed: NDArray[np.int64]
    blocked: NDArray[np.int64]


def summarise(
    truth: NDArray[np.uint8],
    start: tuple[int, int],
    flat_path: NDArray[np.int32],
    seconds: float,
    passable: NDArray[np.bool_] | None = None,
    sensor: Sensor | str | None = None,
    motion: int = 4,
) -> Summary:
    """Metrics (see the module docstring) and the obstacles found, unsensed and blocked cells.

    ``passable``: the cells the robot's centre may enter, when that is not every free cell
    (a run with clearance, :mod:`gridcover.clearance`); the start's component is made of them.
    ``sensor``: the run's sensor, a :class:`~gridcover.sensors.Sensor` or its spec (``None``:
    the cross); with line of sight, what is in sight is decided on ``truth``.
    ``motion``: the run's motion model, 4 or 8; it decides how ``turns`` counts (the module
    docstring). A bad one raises
    :class:`~gridcover.errors.InvalidParameterError`.
    """
    motion = _check_motion(motion)
    h, w = truth.shape
    t = np.ascontiguousarray(truth).reshape(-1)
    path = np.ascontiguousarray(flat_path, dtype=np.int32)
    tables = _tables(sensor, h, w)
    fl = np.zeros(h * w, np.uint8)
    turns, visited, diagonal, jumps, jump_length = _path_pass(path, h, w, fl)
    if motion == 8:
        turns = _turns8(path, w)
    s0 = start[0] * w + start[1]
    comp = -1
    if passable is None and diagonal == 0 and jumps == 0:
        comp = _closed_component(t, h, w, s0, path, fl)
    if comp < 0:
        comp = _component(t, h, w, s0, fl, passable)
    cross_sensed = -1
    if tables is None:
        counts = _cell_pass(t, h, w, fl, False)
    else:
        cross_sensed = _count_inside(t, fl, _SENSED)  # Rr's denominator stays the cross's
        _path_footprint(t, path, h, w, fl, *_args(tables), _SENSED)
        _sensable_pass(t, h, w, fl, *_args(tables))
        counts = _cell_pass(t, h, w, fl, True)
    sensed, sensable, covered, redundant, found, unsensed, blocked, interior = counts
    fo, un, bl = _extract(t, h, w, fl, found, unsensed, blocked, tables is not None)
    n = int(path.shape[0])
    if cross_sensed < 0:
        cross_sensed = sensed
    straight = n - 1 - int(diagonal) - int(jumps)
    metrics = {
        "moves": n - 1,
        "length": straight + int(diagonal) * _SQRT2 + float(jump_length),
        "turns": int(turns),
        "visited": int(visited),
        "revisits": n - int(visited),
        "sensed": int(sensed),
        "sensable": int(sensable),
        "coverage": covered / sensable if sensable else 1.0,
        "visit_coverage": visited / comp if comp else 1.0,
        "interior_obstacles": int(interior),
        "flow_redundancy": redundant / cross_sensed if cross_sensed else 0.0,
        "seconds": float(seconds),
    }
    return Summary(metrics, fo, un, bl)


def footprint_mask(
    flat_path: NDArray[np.int32],
    shape: tuple[int, int],
    sensor: Sensor | str | None = None,
    truth: NDArray[np.uint8] | None = None,
) -> NDArray[np.bool_]:
    """Boolean ``shape`` mask of the cells sensed from ``flat_path`` (*outside* cells
    included): the cross by default, else ``sensor``'s footprint — in sight on ``truth``
    for a line-of-sight sensor, which then needs ``truth``."""
    h, w = shape
    path = np.ascontiguousarray(flat_path, dtype=np.int32)
    m = np.zeros(h * w, np.uint8)
    tables = _tables(sensor, h, w)
    if tables is None:
        _footprint(path, h, w, m, 1)
    else:
        if tables.sensor.los and truth is None:
            name = tables.sensor.name
            raise ValueError(f"footprint_mask: the sensor {name} needs the truth (line of sight)")
        t = np.zeros(0, np.uint8) if truth is None else np.ascontiguousarray(truth).reshape(-1)
        _path_footprint(t, path, h, w, m, *_args(tables), 1)
        m &= 1
    return m.reshape(h, w).view(np.bool_)


def sensable_mask(
    truth: NDArray[np.uint8], start: tuple[int, int], sensor: Sensor | str | None = None
) -> NDArray[np.bool_]:
    """Cells inside the area in the footprint of ``start``'s free component (the cross by
    default, else ``sensor``'s, in sight on ``truth`` with line of sight)."""
    h, w = truth.shape
    t = np.ascontiguousarray(truth).reshape(-1)
    fl = np.zeros(h * w, np.uint8)
    _component(t, h, w, start[0] * w + start[1], fl)
    tables = _tables(sensor, h, w)
    if tables is None:
        comp = np.flatnonzero(fl & _COMP).astype(np.int32)
        out: NDArray[np.bool_] = footprint_mask(comp, (h, w)) & (truth != OUTSIDE)
        return out
    _sensable_pass(t, h, w, fl, *_args(tables))
    sable = (fl & _SABLE).astype(np.bool_).reshape(h, w)
    out = sable & (truth != OUTSIDE)
    return out


def precompile(sensor: Sensor | str | None = None) -> None:
    """Compile (and cache on disk) the summary kernels, on a 1x1 field: the cross's, and
    the general sensor's too when ``sensor`` is not the cross."""
    truth = np.zeros((1, 1), np.uint8)
    truth.setflags(write=False)
    summarise(truth, (0, 0), np.zeros(1, np.int32), 0.0)
    if parse_sensor(sensor).kind != "cross":
        summarise(truth, (0, 0), np.zeros(1, np.int32), 0.0, sensor=parse_sensor(sensor))
