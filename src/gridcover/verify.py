"""An independent certificate of a coverage run, recomputed from the path alone.

:func:`verify` does not trust anything a planner, the simulator or the metrics module
computed: it takes the ground truth and the path, and recomputes with plain numpy/scipy
(a different implementation from :mod:`gridcover.metrics` and :mod:`gridcover.sensors`)
what the run sensed, then compares every claim of the result with it.

**Sensors.** The sensor is the result's ``sensor`` (a spec, ``cross`` when absent: results
from before sensors existed), or ``verify(..., sensor=spec)``. Of :mod:`gridcover.sensors`
the verifier uses only :func:`~gridcover.sensors.parse_sensor`, to read the spec (kind,
radius, line of sight, canonical name) the same way; the footprint and the line of sight
are its own:

* the footprint is derived here from the kind and radius (``square:R``: Chebyshev distance
  ≤ ``R``; ``disc:R``: ``dr² + dc² ≤ R² + 1e-9``; ``cross``: the four neighbours), never
  from :attr:`~gridcover.sensors.Sensor.offsets`;
* line of sight (``:los``) from cell ``A`` to cell ``A + o``: blocked when an obstacle cell
  other than the two ends has an open square ``(i ± ½) × (j ± ½)`` that the closed
  centre-to-centre segment meets. The cells it meets are found by Liang–Barsky clipping
  in whole numbers (:func:`_blockers`), not by the sensor's grid-line crossings; touching
  an edge or a corner does not block, *outside* cells and cells off the grid block nothing.
  Only real obstacles block: with a clearance the band cells are free and do not.

Visibility depends on the truth alone, so the sensed cells are the union of the visible
footprints of the path's cells (the start's included). The passes are whole-grid boolean
masks shifted once per footprint offset (and, with line of sight, once per blocking cell
of each offset's segment), so the cost grows with the footprint and its segments, not
with Python work per cell: a 1000 x 1000 field's path verifies in about 0.2 s with
``disc:3:los``. The ``cross`` keeps its own fast path (the four-neighbour minima), the
same numbers as before sensors; ``cross:los`` is the cross (nothing lies between
neighbours).

What the sensor changes in the checks:

* *sensed before entered*: a cell entered at step ``k`` (not the start) must be visible
  from a cell first entered before ``k`` — for each offset, the earliest first entry of
  the cell at ``-o`` when it sees this one, the minimum over the offsets. (With every
  sensor the four neighbours are in the footprint and always visible, so only a step that
  is not a 4-neighbour move can enter an unsensed cell.)
* *sensable*: the cells inside the area visible from some cell of the start's component
  of enterable cells (keeping the clearance), that component included;
* *not scanned* (``unsensed``): inside, not sensed, and free or sensable — as before.

**Motion.** The motion model is the result's ``motion`` (JSON key ``"motion"`` or the
attribute; 4 when absent: results from before diagonal moves existed), or
``verify(..., motion=m)``; anything but 4 or 8 raises
:class:`~gridcover.errors.InvalidParameterError`. The verifier reads it with its own code
(not :mod:`gridcover.motion`, the simulator's table) and checks:

* with 4, every step goes to one of the four 4-neighbours; with 8, to one of the eight
  (row and column each change by at most one, not both by none): a knight's move, a jump
  or staying put is refused with the first such step;
* with 8, a diagonal step from ``(r, c)`` to ``(r + dr, c + dc)`` does not cut a corner:
  both cells beside it, ``(r + dr, c)`` and ``(r, c + dc)``, are enterable in the truth
  (free, and out of the clearance band with a clearance) — else the first such step and
  the cell beside it are named;
* entered cells sensed before entered, as above: the test is on the cells, whatever the
  step, so a diagonal step into a cell no earlier cell's footprint held is refused (with
  the cross, a diagonal neighbour is not in the footprint);
* ``metrics.turns`` and ``metrics.length`` (when claimed, and every step is legal) as
  :mod:`gridcover.metrics` defines them for the motion: with 4, the number of steps that
  differ from the one before (a U-turn counts one); with 8, the heading change in 45°
  units, each step's heading here by ``atan2`` (a U-turn counts four); the length with a
  diagonal step √2 (``hypot`` of each step when some step is illegal, for the verdict's
  ``length``).

The *sensable* cells are the same for both motions, so they are computed from the start's
4-connected component for both: a path of legal 8-steps between enterable cells is a
4-connected path once each diagonal step ``a → b`` is replaced by ``a → s → b``, ``s``
either cell beside it (enterable, since no corner is cut; a 4-neighbour of both ``a`` and
``b``); and every 4-step is an 8-step. So the cells reachable under motion 8 without
corner cutting are those reachable under motion 4 (``tests/test_verify_motion.py`` checks
it by brute force).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage

from gridcover.errors import InvalidParameterError
from gridcover.grid import FREE, OBSTACLE, OUTSIDE, Grid, as_grid
from gridcover.sensors import Sensor, parse_sensor  # the spec only: kind, radius, los, name

__all__ = ["FaultCost", "Verdict", "fault_cost", "first_seen", "verify"]

NEVER_SEEN = np.iinfo(np.int64).max  # first_seen of a cell the path never sees

_CROSS = ndimage.generate_binary_structure(2, 1)
_TURN_UNIT = {4: "heading changes", 8: "45-degree units"}
_NEIGHBOUR = {4: "a 4-neighbour", 8: "an 8-neighbour"}


@dataclass
class Verdict:
    """The verifier's answer.

    ``ok`` is true when there is no reason against the run; ``reasons`` says precisely what
    is wrong (first offending step, counts). The other fields are recomputed from the path.
    """

    ok: bool
    reasons: list[str] = field(default_factory=list)
    moves: int = 0
    sensed: int = 0
    sensable: int = 0
    coverage: float = 0.0
    obstacles_found: int = 0
    unsensed: int = 0
    sensor: str = "cross"
    motion: int = 4
    length: float = 0.0

    def __bool__(self) -> bool:
        return self.ok

    def __str__(self) -> str:
        head = "verified" if self.ok else "NOT verified"
        tail = f"; moves {self.moves}, coverage {self.coverage:.4%} of {self.sensable} sensable"
        extra = [f"sensor {self.sensor}"] if self.sensor != "cross" else []
        if self.motion != 4:
            extra.append(f"motion {self.motion}")
        if extra:
            tail += f" ({', '.join(extra)})"
        return head + tail + "".join(f"\n  - {r}" for r in self.reasons)


def _get(result: Any, key: str) -> Any:
    if isinstance(result, Mapping):
        return result.get(key)
    return getattr(result, key, None)


def _motion(value: Any) -> int:
    """The motion model ``value`` (4 or 8, or their strings; ``None``: 4), or a one-line
    InvalidParameterError naming the valid values."""
    if value is None:
        return 4
    if isinstance(value, (int, np.integer, str)) and not isinstance(value, bool):
        s = str(value).strip()
        if s in ("4", "8"):
            return int(s)
    raise InvalidParameterError(
        f"unknown motion {value!r}: use 4 (cardinal steps) or 8 (also diagonal steps)"
    )


def _turns(dr: NDArray[np.int64], dc: NDArray[np.int64], w: int, motion: int) -> int:
    """``turns`` of legal steps (row and column changes) as the metrics define it for
    ``motion``: 4, the steps that differ from the one before (compared as ``dr·w + dc``,
    one value per 4-step); 8, the heading change in 45° units (each step's heading by
    atan2, rounded to the eighth of a turn)."""
    if len(dr) < 2:
        return 0
    if motion == 4:
        d = dr * w + dc
        return int(np.count_nonzero(d[1:] != d[:-1]))
    eighth = np.rint(np.arctan2(dr, dc) / (np.pi / 4)).astype(np.int64) % 8
    t = np.abs(np.diff(eighth))
    return int(np.minimum(t, 8 - t).sum())


def _compare_cells(claim: NDArray[Any], want: NDArray[np.bool_]) -> str:
    """'' if the ``(k, 2)`` cells of ``claim`` are exactly the true cells of ``want``, else
    what differs (vectorised: no Python object per cell)."""
    h, w = want.shape
    c = np.asarray(claim, dtype=np.int64).reshape(-1, 2)
    ok = (c[:, 0] >= 0) & (c[:, 0] < h) & (c[:, 1] >= 0) & (c[:, 1] < w)
    if not ok.all():
        return f"{int((~ok).sum())} cells off the grid, e.g. {tuple(c[~ok][0].tolist())}"
    got = np.zeros((h, w), bool)
    got[c[:, 0], c[:, 1]] = True
    dupes = len(c) - int(got.sum())
    extra = got & ~want
    missing = want & ~got
    if not extra.any() and not missing.any() and dupes == 0:
        return ""
    ex = [tuple(x) for x in np.argwhere(extra)[:3].tolist()]
    mi = [tuple(x) for x in np.argwhere(missing)[:3].tolist()]
    out = f"{int(extra.sum())} extra {ex}, {int(missing.sum())} missing {mi}"
    return out + (f", {dupes} listed twice" if dupes else "")


def _obstacle_distance(truth: NDArray[np.uint8]) -> NDArray[np.float64]:
    """Each cell's distance to the nearest obstacle cell, centre to centre (an exact
    Euclidean distance transform; inf on a grid without obstacles)."""
    obstacle = truth == OBSTACLE
    if not obstacle.any():
        return np.full(truth.shape, np.inf)
    out: NDArray[np.float64] = ndimage.distance_transform_edt(~obstacle)
    return out


def _footprint(sensor: Sensor, h: int, w: int) -> list[tuple[int, int]]:
    """The ``(drow, dcol)`` offsets a sensor senses besides the agent's own cell, derived
    from its kind and radius alone (not :attr:`Sensor.offsets`), without those that cannot
    land on an ``h`` x ``w`` grid."""
    if sensor.kind == "cross":
        return [(-1, 0), (0, -1), (0, 1), (1, 0)]
    k = min(math.floor(sensor.radius + 1e-9), max(h, w))
    d = np.arange(-k, k + 1)
    dr, dc = np.meshgrid(d, d, indexing="ij")
    keep = (np.abs(dr) < h) & (np.abs(dc) < w) & ((dr != 0) | (dc != 0))
    if sensor.kind == "disc":
        keep &= dr * dr + dc * dc <= sensor.radius**2 + 1e-9
    return [(int(a), int(b)) for a, b in zip(dr[keep], dc[keep], strict=True)]


def _blockers(dr: int, dc: int) -> NDArray[np.int64]:
    """``(m, 2)``: the cells (offsets) whose open square the closed segment from (0, 0) to
    ``(dr, dc)`` meets, the two end cells left out — the cells that block that line of sight
    when they are obstacles.

    Liang–Barsky clipping in whole numbers: cell ``(i, j)`` is the open square
    ``(i ± ½) × (j ± ½)``; the segment ``t·(dr, dc)``, ``t ∈ [0, 1]``, is inside it for ``t``
    in the intersection of one open interval per axis, scaled by ``S = 2·max(1,|dr|)·
    max(1,|dc|)`` so every bound is an integer; the square is met when that intersection
    meets ``[0, S]``. Touching an edge or a corner is not meeting the open square.
    """
    i = np.arange(min(0, dr), max(0, dr) + 1, dtype=np.int64)
    j = np.arange(min(0, dc), max(0, dc) + 1, dtype=np.int64)
    ci, cj = (a.ravel() for a in np.meshgrid(i, j, indexing="ij"))
    s = 2 * max(1, abs(dr)) * max(1, abs(dc))
    lo = np.full(ci.shape, -2 * s, np.int64)  # the t-interval, scaled by s, both axes so far
    hi = np.full(ci.shape, 2 * s, np.int64)
    ok = np.ones(ci.shape, bool)
    for c, d in ((ci, dr), (cj, dc)):
        if d == 0:
            ok &= c == 0  # the segment runs along this cell centre line: only |c| < ½ holds it
            continue
        q = s // (2 * d)  # exact: s / (2|d|) is a whole number; the sign orders the bounds
        a, b = (2 * c - 1) * q, (2 * c + 1) * q
        lo = np.maximum(lo, np.minimum(a, b))
        hi = np.minimum(hi, np.maximum(a, b))
    ok &= (lo < hi) & (lo < s) & (hi > 0)
    ok &= ~((ci == 0) & (cj == 0)) & ~((ci == dr) & (cj == dc))
    return np.stack([ci[ok], cj[ok]], axis=1)


def _span(d: int, n: int) -> tuple[slice, slice]:
    """``(src, dst)`` slices of an axis of length ``n`` with ``dst = src + d``."""
    return (slice(0, n - d), slice(d, n)) if d >= 0 else (slice(-d, n), slice(0, n + d))


def _sense_footprint(
    truth: NDArray[np.uint8],
    sensor: Sensor,
    first: NDArray[np.integer[Any]],
    never: int,
    comp: NDArray[np.bool_],
) -> tuple[NDArray[np.integer[Any]], NDArray[np.bool_], NDArray[np.bool_]]:
    """Any sensor, one pass of shifted whole-grid masks per footprint offset.

    ``first``: each cell's first entry (``never``: not entered). Returns, for every cell,
    the earliest first entry of *another* cell that sees it; the cells the path senses
    (seen from an entered cell, or entered); and the cells seen from ``comp`` (or in it).
    With line of sight, offset ``o`` from cell ``A`` is seen when no cell ``A + p``, ``p``
    in :func:`_blockers` of ``o``, is an obstacle (off the grid: nothing blocks).
    """
    h, w = truth.shape
    offs = _footprint(sensor, h, w)
    visited = first != never
    sensed = visited.copy()
    sensable = comp.copy()
    earliest = np.full((h, w), never, first.dtype)
    m = max((max(abs(a), abs(b)) for a, b in offs), default=0)
    obst = np.zeros((h + 2 * m, w + 2 * m), bool)  # the obstacles, padded with free cells
    if sensor.los:
        obst[m : m + h, m : m + w] = truth == OBSTACLE
    for dr, dc in offs:
        (sr, tr), (sc, tc) = _span(dr, h), _span(dc, w)
        f, v, c = first[sr, sc], visited[sr, sc], comp[sr, sc]
        blk = _blockers(dr, dc) if sensor.los else np.zeros((0, 2), np.int64)
        if len(blk):
            blocked = np.zeros(f.shape, bool)
            for pr, pc in blk.tolist():
                r0, c0 = m + sr.start + pr, m + sc.start + pc
                blocked |= obst[r0 : r0 + f.shape[0], c0 : c0 + f.shape[1]]
            f = np.where(blocked, never, f)
            v = v & ~blocked
            c = c & ~blocked
        np.minimum(earliest[tr, tc], f, out=earliest[tr, tc])
        sensed[tr, tc] |= v
        sensable[tr, tc] |= c
    return earliest, sensed, sensable


def first_seen(grid: Grid | ArrayLike, path: ArrayLike, sensor: str | Sensor = "cross") -> Any:
    """``(h, w)`` int64: for each cell, the index in ``path`` of the first path cell from which
    the sensor sees it (entering a cell counts), :data:`NEVER_SEEN` if the path never does.

    The verifier's own footprints and line of sight, on the true map ``grid``.

    >>> first_seen(np.zeros((1, 4), np.uint8), [(0, 0), (0, 1)]).tolist()
    [[0, 0, 1, 9223372036854775807]]
    """
    g = as_grid(grid)
    h, w = g.shape
    cells = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    flat = cells[:, 0] * w + cells[:, 1]
    entered, index = np.unique(flat, return_index=True)
    first = np.full(h * w, NEVER_SEEN, np.int64)
    first[entered] = index
    first2 = first.reshape(h, w)
    spec = parse_sensor(sensor) if isinstance(sensor, str) else sensor
    earliest, _, _ = _sense_footprint(g.cells, spec, first2, NEVER_SEEN, np.zeros((h, w), bool))
    return np.minimum(first2, earliest)


def verify(
    grid: Grid | ArrayLike,
    result: Any,
    *,
    require_complete: bool | None = None,
    clearance: float | None = None,
    sensor: str | None = None,
    motion: int | None = None,
) -> Verdict:
    """Check ``result`` (a :class:`CoverageResult` or its JSON dict) against ``grid``.

    Checks, from the path alone:

    * the path is non-empty, starts at the result's start, and stays on the grid;
    * every step goes to a 4-neighbour — with ``motion`` 8 (default: the result's
      ``motion``, else 4), to an 8-neighbour, and a diagonal step has both cells beside it
      enterable (no corner cutting; the module's *Motion*); no path cell is an obstacle or
      outside;
    * every entered cell was sensed (in the visible footprint of an earlier path cell)
      before it was entered;
    * the result's moves, obstacles found, unsensed cells, sensed count and coverage match
      what the path senses, and its turns and length what the path's steps give for the
      motion;
    * ``status == "complete"`` only if every sensable cell was sensed; with
      ``require_complete=True``, that every sensable cell was sensed whatever the status;
    * with a ``clearance`` (cells; default: the one the result claims), that no path cell's
      centre lies within it of an obstacle cell's centre, and the sensable cells are those
      in the footprint of the start's component of the cells that keep it;
    * with a ``sensor`` (a spec; default: the result's ``sensor``, else ``cross``), the
      footprint and line of sight of that sensor (the module's *Sensors*). A bad spec raises
      :class:`~gridcover.errors.InvalidParameterError`, as does a motion other than 4 or 8.

    Examples
    --------
    >>> import numpy as np, gridcover
    >>> g = np.zeros((3, 4), bool)
    >>> gridcover.verify(g, gridcover.cover(g)).ok
    True
    """
    g = as_grid(grid)
    truth = g.cells
    if clearance is None:
        clearance = float(_get(result, "clearance") or 0.0)
    sens = parse_sensor(sensor if sensor is not None else (_get(result, "sensor") or "cross"))
    mo = _motion(motion if motion is not None else _get(result, "motion"))
    h, w = truth.shape
    reasons: list[str] = []
    path = np.asarray(_get(result, "path"), dtype=np.int64).reshape(-1, 2)
    if len(path) == 0:
        return Verdict(False, ["the path is empty"], sensor=sens.name, motion=mo)
    start = _get(result, "start")
    if start is not None and tuple(int(x) for x in start) != (int(path[0, 0]), int(path[0, 1])):
        reasons.append(f"path[0] {tuple(path[0].tolist())} is not the start {tuple(start)}")
    inb = (path[:, 0] >= 0) & (path[:, 0] < h) & (path[:, 1] >= 0) & (path[:, 1] < w)
    if not inb.all():
        k = int(np.argmin(inb))
        reasons.append(f"{int((~inb).sum())} path cells off the {h}x{w} grid, first at step {k}")
        return Verdict(False, reasons, moves=len(path) - 1, sensor=sens.name, motion=mo)
    kinds = truth[path[:, 0], path[:, 1]]
    for code, what in ((OBSTACLE, "an obstacle"), (OUTSIDE, "outside the area")):
        bad = kinds == code
        if bad.any():
            k = int(np.argmax(bad))
            reasons.append(
                f"{int(bad.sum())} path cells are {what}, first {tuple(path[k].tolist())} "
                f"at step {k}"
            )
    dr, dc = np.diff(path[:, 0]), np.diff(path[:, 1])
    adr, adc = np.abs(dr), np.abs(dc)
    # motion 4: |dr| + |dc| == 1; motion 8: max(|dr|, |dc|) == 1 (each by at most one, not
    # both by none)
    illegal = (adr + adc if mo == 4 else np.maximum(adr, adc)) != 1
    legal = not illegal.any()
    if not legal:
        k = int(np.argmax(illegal))
        reasons.append(
            f"{int(illegal.sum())} steps are not to {_NEIGHBOUR[mo]}, first at step {k + 1}: "
            f"{tuple(path[k].tolist())} -> {tuple(path[k + 1].tolist())}"
        )
    diagonal = (adr == 1) & (adc == 1) if mo == 8 else np.zeros(0, bool)
    del adr, adc
    if legal:  # every step 1 long, or √2 when diagonal
        n_diag = int(np.count_nonzero(diagonal))
        length = (len(dr) - n_diag) + n_diag * math.sqrt(2.0)
    else:
        length = float(np.hypot(dr, dc).sum())
    # sensed before entered: a cell entered at step k (other than the start) must lie in the
    # visible footprint of a cell first entered before k. For each cell, the earliest first
    # entry of another cell that sees it; the sensed cells are those with one, or entered.
    idx_t = np.int32 if len(path) < 2**31 - 1 and h * w < 2**31 else np.int64
    flat = path[:, 0].astype(idx_t) * w + path[:, 1]
    n = len(flat)
    never = np.iinfo(idx_t).max
    entered_cells, first_idx = np.unique(flat, return_index=True)
    first = np.full(h * w, never, idx_t)
    first[entered_cells] = first_idx
    first2 = first.reshape(h, w)
    inside = truth != OUTSIDE
    s0 = (int(path[0, 0]), int(path[0, 1]))
    enter = truth == FREE
    close = None
    if clearance > 0:  # the robot's centre keeps `clearance` cells from every obstacle
        enter = enter & (_obstacle_distance(truth) > clearance + 1e-9)
        close = ~enter[path[:, 0], path[:, 1]] & (kinds == FREE)
    if mo == 8 and diagonal.any():  # no corner cutting: both cells beside a diagonal step
        k_diag = np.flatnonzero(diagonal)
        fr, to = path[k_diag], path[k_diag + 1]
        side_a = np.stack([to[:, 0], fr[:, 1]], axis=1)  # (r + dr, c)
        side_b = np.stack([fr[:, 0], to[:, 1]], axis=1)  # (r, c + dc)
        ok_a = enter[side_a[:, 0], side_a[:, 1]]
        ok_b = enter[side_b[:, 0], side_b[:, 1]]
        cut = ~(ok_a & ok_b)
        if cut.any():
            j = int(np.argmax(cut))
            k = int(k_diag[j])
            side = side_a[j] if not ok_a[j] else side_b[j]
            kind = int(truth[side[0], side[1]])
            what = {OBSTACLE: "an obstacle", OUTSIDE: "outside the area"}.get(
                kind, f"within the clearance of {clearance:g} cells"
            )
            reasons.append(
                f"{int(cut.sum())} diagonal steps cut a corner, first at step {k + 1}: "
                f"{tuple(path[k].tolist())} -> {tuple(path[k + 1].tolist())} passes "
                f"{tuple(side.tolist())}, {what}"
            )
    # The start's component is 4-connected for both motions: without corner cutting, a
    # diagonal step a -> b between enterable cells has both cells beside it enterable, and
    # each is a 4-neighbour of a and of b, so a -> side -> b is a 4-connected way round;
    # every 4-step is an 8-step. Motion 8 reaches exactly the cells motion 4 does.
    lab, _ = ndimage.label(enter, _CROSS)
    comp = (lab == lab[s0]) if enter[s0] else np.zeros((h, w), bool)
    del lab
    if sens.kind == "cross":  # the cross (line of sight changes nothing): the fast path
        nb = np.full((h, w), never, idx_t)  # earliest first entry among the 4 neighbours
        np.minimum(nb[1:], first2[:-1], out=nb[1:])
        np.minimum(nb[:-1], first2[1:], out=nb[:-1])
        np.minimum(nb[:, 1:], first2[:, :-1], out=nb[:, 1:])
        np.minimum(nb[:, :-1], first2[:, 1:], out=nb[:, :-1])
        sensed = (first2 != never) | (nb != never)
        sensable = ndimage.binary_dilation(comp, _CROSS) & inside
    else:
        nb, sensed, sensable = _sense_footprint(truth, sens, first2, never, comp)
        sensable &= inside
    early = (first2 != never) & (nb >= first2)
    early.reshape(-1)[flat[0]] = False
    if early.any():
        k = int(first2[early].min())
        reasons.append(f"cell {tuple(path[k].tolist())} entered at step {k} before it was sensed")
    del first, first2, nb, early
    if close is not None and close.any():
        k = int(np.argmax(close))
        reasons.append(
            f"{int(close.sum())} path cells lie within the clearance of {clearance:g} cells "
            f"of an obstacle, first {tuple(path[k].tolist())} at step {k}"
        )
    n_sensable = int(sensable.sum())
    covered = int((sensed & sensable).sum())
    coverage = covered / n_sensable if n_sensable else 1.0
    found = sensed & (truth == OBSTACLE)
    # not scanned: the free cells and the sensable cells that were not sensed; an obstacle
    # cell that no reachable cell touches (inside a solid wall) could not be sensed by anyone
    unsensed = inside & ~sensed & ((truth == FREE) | sensable)
    # the result's claims
    metrics = _get(result, "metrics") or {}
    if "moves" in metrics and int(metrics["moves"]) != n - 1:
        reasons.append(f"metrics.moves is {metrics['moves']} but the path has {n - 1} moves")
    n_sensed = int((sensed & inside).sum())
    if "sensed" in metrics and int(metrics["sensed"]) != n_sensed:
        reasons.append(f"metrics.sensed is {metrics['sensed']} but the path senses {n_sensed}")
    if "coverage" in metrics and abs(float(metrics["coverage"]) - coverage) > 1e-9:
        reasons.append(f"metrics.coverage is {metrics['coverage']} but the path gives {coverage}")
    if legal:  # turns and length are defined on legal steps
        turns = _turns(dr, dc, w, mo)
        if "turns" in metrics and int(metrics["turns"]) != turns:
            reasons.append(
                f"metrics.turns is {metrics['turns']} but the path has {turns} "
                f"(motion {mo}: {_TURN_UNIT[mo]})"
            )
        if "length" in metrics and abs(float(metrics["length"]) - length) > 1e-9 * max(1.0, length):
            reasons.append(f"metrics.length is {metrics['length']} but the path is {length}")
    for key, mask in (("obstacles_found", found), ("unsensed", unsensed)):
        claim = _get(result, key)
        if claim is None:
            continue
        why = _compare_cells(np.asarray(claim), mask)
        if why:
            reasons.append(f"{key} differs from what the path senses: {why}")
    status = _get(result, "status")
    if status == "complete" and covered != n_sensable:
        reasons.append(
            f"status is complete but {n_sensable - covered} sensable cells were not sensed"
        )
    if require_complete and covered != n_sensable:
        miss = [tuple(x) for x in np.argwhere(sensable & ~sensed)[:5].tolist()]
        reasons.append(f"{n_sensable - covered} sensable cells never sensed, e.g. {miss}")
    return Verdict(
        ok=not reasons,
        reasons=reasons,
        moves=n - 1,
        sensed=n_sensed,
        sensable=n_sensable,
        coverage=coverage,
        obstacles_found=int(found.sum()),
        unsensed=int(unsensed.sum()),
        sensor=sens.name,
        motion=mo,
        length=length,
    )


@dataclass
class FaultCost:
    """What a run's sensor faults cost (:func:`fault_cost`): the faulty run against the
    fault-free run on the same grid, both recomputed by :func:`verify`."""

    verdict: Verdict  #: the faulty run's own certificate
    extra_moves: int  #: its moves over the fault-free run's (negative: fewer, cut short)
    lost_coverage: float  #: the fault-free run's coverage minus the faulty run's
    extra_unsensed: int  #: cells unsensed in the faulty run over the fault-free run's
    #: the faulty run's fault counters (``stats``: ``faults_*``, ``contradictions``,
    #: ``failed_moves``), as the run reported them
    counters: dict[str, int] = field(default_factory=dict)

    def __str__(self) -> str:
        c = self.counters
        return (
            f"faults cost {self.extra_moves:+d} moves, {self.extra_unsensed:+d} cells unsensed "
            f"({self.lost_coverage:.4%} coverage) against the fault-free run; readings missed "
            f"{c.get('faults_missed', 0)} (asked again), flipped {c.get('faults_flipped', 0)}, "
            f"re-read {c.get('faults_reread', 0)}, contradictions {c.get('contradictions', 0)}, "
            f"failed moves {c.get('failed_moves', 0)}; faulty run "
            + ("verified" if self.verdict.ok else "NOT verified")
        )


def fault_cost(grid: Grid | ArrayLike, faulty: Any, clean: Any) -> FaultCost:
    """What the faults of ``faulty`` (a run with ``cover(..., faults=...)``) cost against
    ``clean``, the fault-free run of the same planner on ``grid``: both paths verified here
    from the truth (:func:`verify`), the difference in moves, coverage and unsensed cells,
    and the counters the faulty run reported. The faulty run is not required complete."""
    v = verify(grid, faulty)
    base = verify(grid, clean)
    stats = _get(faulty, "stats") or {}
    keys = ("contradictions", "failed_moves")
    counters = {
        str(k): int(val) for k, val in stats.items() if str(k).startswith("faults_") or k in keys
    }
    return FaultCost(
        verdict=v,
        extra_moves=v.moves - base.moves,
        lost_coverage=base.coverage - v.coverage,
        extra_unsensed=v.unsensed - base.unsensed,
        counters=counters,
    )
