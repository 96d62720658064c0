"""The step API: a planner run by a robot, one move at a time, with the simulation's kernels.

:func:`gridcover.cover` needs the ground truth up front; a robot has a sensor instead. A
:class:`Mission` runs the same compiled planner kernel as ``cover()`` — the same
:class:`~gridcover.sim.Kernel`, the same step primitive, the same footprint sweep after it
for a wider sensor — but the truth it senses is a buffer of the readings the robot reported::

    m = gridcover.Mission((h, w), start=(r, c), planner="tracc", journal="mission.db")
    while not m.done:
        cells = m.to_sense()                  # cells the planner needs readings of now
        m.observe({cell: reading(cell) for cell in cells})   # True = obstacle
        nxt = m.next_move()                   # a neighbour (row, col), or None when done
        if nxt is not None:
            drive_to(nxt)
            m.arrived(nxt)                    # or m.failed(nxt): it could not get there
    result = m.result()                       # a CoverageResult, as cover() returns

**How.** The kernel runs with a pausing agent (:func:`gridcover.sim.new_agent` with
``pause=True``): it stops before every move, :func:`~gridcover.sim.wanted` names the cell,
and after :func:`~gridcover.sim.grant` its next ``resume`` makes the move and senses from
the new cell. The mission owns the truth buffer: a cell not observed holds a filler that
is no cell code, and the sensing never reaches one — :meth:`Mission.to_sense` lists every
cell the sensing at the robot's cell may read that has not been observed (the footprint's
cells not sensed yet and, with line of sight, the cells on their rays, up to a ray's first
obstacle already known), and :meth:`Mission.next_move` refuses to go on while one the
sensing *will* read is missing. So a Mission fed by a simulated sensor over a grid makes
``cover()``'s run on that grid, cell for cell (``tests/test_mission.py`` checks every
registered planner). The buffer is a read-only view for the cross and a writable array for
the other sensors, as the engine hands the truth (:func:`gridcover.sensors.sense` picks the
sensing by that type), so the kernels are the ones ``cover()`` compiled.

**A map.** ``outside`` (cells outside the area) and ``walls`` (obstacles the map already
shows), boolean ``(h, w)`` masks, are readings given in advance: never asked for, and the
planner learns each when it comes into its sensor's footprint — as ``cover()`` on that map
would — so the path is ``cover()``'s on the map.

**The result.** :meth:`Mission.result` is a :class:`~gridcover.result.CoverageResult` over
the mission's own map (:meth:`Mission.observed`): observed cells as read, the cells never
observed counted free — a mission cannot tell an unscanned wall from an unscanned floor, so
every cell not scanned is listed in ``unsensed`` and ``interior_obstacles`` counts only
observed ones; for a complete run the other metrics are ``cover()``'s. Given the ground
truth afterwards (``result(grid=...)``), it is exactly the result ``cover()`` builds (the
planner's work counters in ``stats`` aside: a search may be redone after a pause).

**The journal.** With ``journal="mission.db"`` every reading, move and arrival is written to
a SQLite file (:mod:`gridcover.journal`) before the mission acts on it: one transaction a
step, committed before :meth:`~Mission.next_move` hands the move out.
:meth:`Mission.resume` replays a journal through the deterministic kernel and carries on
from its last record: the readings it holds are not asked for again, and a move handed out
but not confirmed by :meth:`~Mission.arrived` is handed out again by ``next_move()``.
"""

from __future__ import annotations

import base64
import dataclasses
import time
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gridcover import knowledge as K
from gridcover._jit import jit_noalloc
from gridcover.engine import warm
from gridcover.errors import GridcoverError, InvalidParameterError, InvalidStartError
from gridcover.grid import FREE, OBSTACLE, OUTSIDE, Cell, Grid, as_grid
from gridcover.journal import (
    ARRIVED,
    DONE,
    FAILED,
    GAVE_UP,
    MOVE,
    READING,
    Contents,
    Journal,
    JournalError,
    read,
)
from gridcover.motion import parse_motion
from gridcover.planners import _home
from gridcover.planners.registry import get_planner
from gridcover.result import CoverageResult, build_result
from gridcover.sensors import parse_sensor, table_layout
from gridcover.sim import Kernel, begin, grant, grow, new_agent, plan_walk, wanted
from gridcover.trace import RUN_FULL, RUN_OK, RUN_PAUSE, RawTrace

__all__ = ["Mission", "RecordRow", "record"]

#: What the truth buffer holds for a cell not observed: no cell code, so that a reading the
#: sensing took of it would show in the knowledge (the tests fill it otherwise too).
_FILL = 0xEE
_UNKNOWN = K.UNKNOWN
_OBSTACLE = K.OBSTACLE

# the mission's phases
_SENSE = 0  # on a cell (the start, or arrived): its readings, then next_move()
_MOVE = 1  # a move handed out, not yet confirmed
_DONE = 2

#: The mission parameters a journal records and :meth:`Mission.resume` may be asked to check.
KEYS = (
    "shape",
    "start",
    "planner",
    "params",
    "sensor",
    "motion",
    "outside",
    "walls",
    "max_moves",
    "max_seconds",
    "battery",
    "give_up",
)

#: A journal's DONE record for a mission a budget ended (its value; the kernels' run codes
#: are below 8).
_END_BUDGET = 8
_END_BATTERY = 9
_WHY = {_END_BUDGET: "budget", _END_BATTERY: "battery_return"}


def _count(value: Any, what: str, unit: str = "moves") -> int | None:
    """``value`` as a count of ``unit`` (an integer >= 0), or ``None``."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InvalidParameterError(f"{what} {value!r}: expected a whole number of {unit}")
    if value < 0:
        raise InvalidParameterError(f"{what} {value}: must be at least 0")
    return int(value)


def _secs(value: Any) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidParameterError(f"max_seconds {value!r}: expected a number of seconds")
    v = float(value)
    if not v >= 0.0:  # also NaN
        raise InvalidParameterError(f"max_seconds {value!r}: must be at least 0")
    return v


@jit_noalloc
def _reads(
    seen: NDArray[np.uint8],
    buf: NDArray[np.uint8],
    know: NDArray[np.uint8],
    h: int,
    w: int,
    i: int,
    tab: NDArray[np.int64],
    los: bool,
    exact: bool,
    mark: NDArray[np.uint8],
    out: NDArray[np.int64],
) -> int:
    """The cells not observed (``seen`` 0) that the sensing from cell ``i`` may read, into
    ``out``; how many. A footprint cell not sensed yet is read; with ``los`` so is its ray up
    to the first obstacle (:func:`gridcover.sensors.ray_blocked`), and the cell itself only
    if there is none. ``exact``: only the cells that the readings so far do not let the
    sensing pass by — a ray stops at its first cell not observed (whether it blocks is not
    known) — so none means the sensing reads only observed cells. Otherwise every cell on a
    ray up to an obstacle already observed (the cells :meth:`Mission.to_sense` asks for).
    ``mark`` is all zero on entry and on return."""
    r = i // w
    c = i - r * w
    k, offs, ptr, cells = table_layout(tab, 0)
    m = 0
    for q in range(k):
        rr = r + tab[offs + 2 * q]
        cc = c + tab[offs + 2 * q + 1]
        if rr < 0 or rr >= h or cc < 0 or cc >= w:
            continue
        j = rr * w + cc
        if know[j] < _UNKNOWN:  # sensed already: the sensing passes it by
            continue
        blocked = False
        if los:
            for p in range(tab[ptr + q], tab[ptr + q + 1]):
                br = r + tab[cells + 2 * p]
                bc = c + tab[cells + 2 * p + 1]
                if br < 0 or br >= h or bc < 0 or bc >= w:
                    continue
                b = br * w + bc
                if seen[b] == 0:
                    if mark[b] == 0:
                        mark[b] = 1
                        out[m] = b
                        m += 1
                    if exact:
                        blocked = True  # not known whether the ray goes on
                        break
                elif buf[b] == _OBSTACLE:
                    blocked = True
                    break
        if not blocked and seen[j] == 0 and mark[j] == 0:
            mark[j] = 1
            out[m] = j
            m += 1
    for t in range(m):
        mark[out[t]] = 0
    return m


def _entry(fn: Any, args: tuple[Any, ...]) -> Any:
    """The compiled entry point of the numba dispatcher ``fn`` for ``args``' types, or ``fn``
    itself when it has none compiled (or numba hides it). Calling the entry point skips the
    dispatcher's type resolution: 4 µs of the 12 a kernel's resume costs from Python, at the
    scale of a step (``benchmarks/mission.py``)."""
    try:
        sig = tuple(fn.typeof_pyval(a) for a in args)
        return fn.overloads[sig].entry_point
    except Exception:  # any numba internals that differ: take the dispatcher
        return fn


def _pack(mask: NDArray[np.bool_] | None) -> str | None:
    if mask is None:
        return None
    return base64.b64encode(zlib.compress(np.packbits(mask.reshape(-1)).tobytes(), 9)).decode()


def _unpack(text: Any, h: int, w: int) -> NDArray[np.bool_] | None:
    if text is None:
        return None
    bits = np.frombuffer(zlib.decompress(base64.b64decode(str(text), validate=True)), np.uint8)
    flat = np.unpackbits(bits)
    if flat.shape[0] < h * w or flat[h * w :].any():
        raise ValueError("a mask of the wrong size")
    out: NDArray[np.bool_] = flat[: h * w].astype(bool).reshape(h, w)
    return out


def _mask(value: ArrayLike | None, h: int, w: int, what: str) -> NDArray[np.bool_] | None:
    if value is None:
        return None
    a = np.asarray(value)
    if a.shape != (h, w):
        raise InvalidParameterError(f"{what}: a mask of shape {a.shape}, the mission is {h}x{w}")
    out: NDArray[np.bool_] = a.astype(bool)
    return out if out.any() else None


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("gridcover")
    except PackageNotFoundError:  # pragma: no cover - a source tree never installed
        return "unknown"


class _Setup:
    """A mission's parameters, checked and normalised: what a journal records."""

    def __init__(
        self,
        shape: tuple[int, int],
        start: Cell,
        planner: str,
        params: Mapping[str, Any] | None,
        outside: ArrayLike | None,
        walls: ArrayLike | None,
        sensor: Any,
        motion: Any,
        max_moves: Any = None,
        max_seconds: Any = None,
        battery: Any = None,
        give_up: Any = None,
    ) -> None:
        self.max_moves = _count(max_moves, "max_moves")
        self.give_up = _count(give_up, "give_up", "asks")
        if self.give_up == 0:
            raise InvalidParameterError("give_up 0: must be at least 1 ask, or None")
        self.max_seconds = _secs(max_seconds)
        self.battery = _count(battery, "battery")
        try:
            h, w = (int(v) for v in shape)
        except (TypeError, ValueError):
            raise InvalidParameterError(f"shape {shape!r}: expected (height, width)") from None
        if h < 1 or w < 1:
            raise InvalidParameterError(f"shape {shape!r}: both sides must be at least 1")
        self.h, self.w = h, w
        spec = get_planner(planner)
        self.planner = spec.name
        self.params = spec.resolve_params(dict(params or {}))
        self.sensor = spec.check_sensor(sensor).name
        self.motion = spec.check_motion(motion)
        self.outside = _mask(outside, h, w, "outside")
        self.walls = _mask(walls, h, w, "walls")
        if (
            self.outside is not None
            and self.walls is not None
            and (self.outside & self.walls).any()
        ):
            raise InvalidParameterError("outside and walls: a cell may not be both")
        try:
            r, c = (int(v) for v in start)
        except (TypeError, ValueError):
            raise InvalidStartError(f"start {start!r}: expected (row, col)") from None
        if not (0 <= r < h and 0 <= c < w):
            raise InvalidStartError(f"start ({r}, {c}) is outside the {h}x{w} grid")
        for mask, what in ((self.outside, "outside the area"), (self.walls, "on a wall")):
            if mask is not None and mask[r, c]:
                raise InvalidStartError(f"start ({r}, {c}) is {what}")
        self.start = (r, c)

    def to_json(self) -> dict[str, Any]:
        return {
            "shape": [self.h, self.w],
            "start": list(self.start),
            "planner": self.planner,
            "params": dict(self.params),
            "sensor": self.sensor,
            "motion": self.motion,
            "outside": _pack(self.outside),
            "walls": _pack(self.walls),
            "max_moves": self.max_moves,
            "max_seconds": self.max_seconds,
            "battery": self.battery,
            "give_up": self.give_up,
        }

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> _Setup:
        h, w = d["shape"]
        return cls(
            (h, w),
            tuple(d["start"]),
            d["planner"],
            d["params"],
            _unpack(d["outside"], h, w),
            _unpack(d["walls"], h, w),
            d["sensor"],
            d["motion"],
            d.get("max_moves"),  # a journal from before the budgets: none
            d.get("max_seconds"),
            d.get("battery"),
            d.get("give_up"),
        )

    def disagreement(self, key: str, given: Any) -> str | None:
        """Why ``given`` (a :data:`KEYS` value as a caller gives it) disagrees with this
        setup, or ``None``."""
        mine: Any = getattr(self, key, None)
        other: Any
        if key == "shape":
            mine, other = (self.h, self.w), tuple(int(v) for v in given)
        elif key == "start":
            other = tuple(int(v) for v in given)
        elif key == "planner":
            other = get_planner(given).name
        elif key == "params":
            spec = get_planner(self.planner)
            resolved = spec.resolve_params(dict(given))
            for k in dict(given):
                if resolved[k] != self.params[k]:
                    return f"parameter {k} is {self.params[k]!r}, not {resolved[k]!r}"
            return None
        elif key == "sensor":
            other = parse_sensor(given).name
        elif key == "motion":
            other = parse_motion(given)
        elif key in ("max_moves", "battery", "give_up"):
            other = _count(given, key)
        elif key == "max_seconds":
            other = _secs(given)
        elif key in ("outside", "walls"):
            other = _mask(given, self.h, self.w, key)
            same = (mine is None and other is None) or (
                mine is not None and other is not None and np.array_equal(mine, other)
            )
            return None if same else f"its {key} mask is not the one given"
        else:
            raise InvalidParameterError(
                f"resume: unknown mission parameter {key!r} (one of {', '.join(KEYS)})"
            )
        if mine != other:
            return f"{key} is {_show(mine)}, not {_show(other)}"
        return None


def _show(v: Any) -> str:
    if isinstance(v, tuple):
        return "(" + ", ".join(map(str, v)) + ")"
    return str(v)


class Mission:
    """A coverage mission driven by the outside world: see the module docstring.

    Parameters
    ----------
    shape
        ``(height, width)`` of the grid.
    start
        ``(row, col)`` the robot starts on; it must read free.
    planner, params
        A registry name (:func:`gridcover.planner_names`) and its parameters, as
        :func:`gridcover.cover` takes them.
    outside, walls
        Optional boolean ``(h, w)`` masks from a map: the cells outside the area, and the
        obstacles it shows. Given readings: never asked for.
    journal
        A path: record the mission in a new SQLite journal there (the file must not exist;
        carry an old one on with :meth:`resume`). ``None``: no journal.
    sensor, motion
        The sensor model (``cross``, ``square``, ``disc:2:los``, …) and the motion model (4
        or 8), as :func:`gridcover.cover` takes them.
    durable
        With a journal: ``synchronous=FULL`` (safe against a power loss) instead of
        ``NORMAL`` (safe against a crash of the process).
    max_moves, max_seconds
        Budgets: once the robot has made ``max_moves`` moves, or ``max_seconds`` of wall
        time have passed since the mission began (a resumed mission counts from the
        journal's beginning), the mission is done with status ``budget``.
    battery
        The robot can make at most this many moves in all and must end on the start: a
        move is handed out only if the shortest known-free way back from its cell still
        fits; else (and when the planner is done elsewhere) the mission hands out that way
        back, then is done — with status ``battery_return`` if the battery cut the
        coverage short (docs/mission.md, Budgets).
    give_up
        A reading left out for good: a cell asked for this many times (by :meth:`to_sense`
        or :meth:`missing`) and left out of each :meth:`observe` after it is given up — never
        entered, sensed as a wall (the planner goes round it), reported not scanned with
        the reason ``no reading`` (docs/mission.md, "A reading left out for good").
        ``None`` (the default): asked for until it comes. Never the robot's own cell.
    """

    _journal: Journal | None
    #: the journal's rows of this step, written before the move is handed out (no journal:
    #: ``None``)
    _pending: list[tuple[int, int, int, int, float]] | None

    def __init__(
        self,
        shape: tuple[int, int],
        start: Cell,
        planner: str = "tracc",
        params: Mapping[str, Any] | None = None,
        outside: ArrayLike | None = None,
        journal: str | Path | None = None,
        sensor: str | None = "cross",
        motion: int | str = 4,
        *,
        walls: ArrayLike | None = None,
        durable: bool = False,
        max_moves: int | None = None,
        max_seconds: float | None = None,
        battery: int | None = None,
        give_up: int | None = None,
    ) -> None:
        setup = _Setup(
            shape, start, planner, params, outside, walls, sensor, motion,
            max_moves, max_seconds, battery, give_up,
        )  # fmt: skip
        self._open(setup)
        self._began = time.time()
        if journal is not None:
            mission = setup.to_json() | {"began": self._began}
            self._journal = Journal.create(journal, mission, _version(), durable)
            self._pending = []

    # -- set-up -----------------------------------------------------------------------------

    def _open(self, s: _Setup) -> None:
        self._setup = s
        h, w = s.h, s.w
        n = h * w
        spec = get_planner(s.planner)
        kernel: Kernel = spec.load()
        sens = parse_sensor(s.sensor).capped(h, w)
        wide = sens.kind != "cross"
        warm(spec.name, kernel, s.params, wide)
        self._legs: list[tuple[Kernel, int]] = []
        if wide:  # as the engine runs it: what the wider sensor can still see, after
            from gridcover.planners._footsweep import KERNEL as FOOTSWEEP

            warm("<footprint sweep>", FOOTSWEEP, {}, wide)
            self._legs.append((FOOTSWEEP, 0))
        self._sens = sens
        self._h, self._w = h, w
        # the readings: bytearrays (quick from Python), numpy views of them for the kernels
        self._seen = bytearray(n)
        self._buf = bytearray([_FILL]) * n
        self._seen_np = np.frombuffer(self._seen, np.uint8)
        self._buf_np = np.frombuffer(self._buf, np.uint8)
        for mask, code in ((s.outside, OUTSIDE), (s.walls, OBSTACLE)):
            if mask is not None:
                flat = mask.reshape(-1)
                self._buf_np[flat] = code
                self._seen_np[flat] = 1
        if wide:
            self._truth = self._buf_np
        else:  # a read-only view: the kernels' variant that senses with the cross
            view = self._buf_np.view()
            view.setflags(write=False)
            self._truth = view
        self._tab = sens.table()
        self._los = bool(wide and sens.los)
        self._mark = np.zeros(n, np.uint8)
        self._out = np.empty(max(1, min(n, len(self._tab))), np.int64)  # distinct cells read
        s0 = s.start[0] * w + s.start[1]
        reach = int(np.abs(sens.offsets).max(initial=1))
        self._kernel = kernel
        self._resume: Any = None  # the kernel's compiled resume (_entry)
        self._reads_fn: Any = None  # _reads compiled (_entry)
        self._asked: list[int] | None = None  # what to_sense() listed on this cell
        self._state = kernel.init(h, w, s0, s.params | {"_reach": reach})
        self._ag = new_agent(
            h, w, -1, kernel.capacity(h, w, self._state), pause=True, sensor=sens, motion=s.motion
        )
        self._stats: dict[str, Any] = {}
        self._begun = False
        self._regrant = True  # False after a failed move: the next advance grants nothing
        self._failures = 0
        self._contra: list[int] = []  # cells sensed free, read as obstacles since
        self._contradicted: set[int] = set()
        self._phase = _SENSE
        self._start = s0
        self._at = s0  # the cell the robot stands on (confirmed)
        self._want = -1  # the move handed out (phase _MOVE)
        self._code = RUN_OK
        self._end = RUN_OK  # what the DONE record holds: the run code, or _END_*
        self._seconds = 0.0
        self._journal = None
        self._pending = None
        self._began = time.time()
        # the battery: an upper bound on the known-free way back from the robot's cell
        # (None: not known, search), the bound for the move handed out, and whether the
        # mission is on its way back
        self._bound: int | None = 0
        self._next_bound: int | None = None
        self._returning = False
        self._short = False  # the battery cut the coverage short
        self._scratch: Any = None
        # a reading left out for good: the cells of the robot's last request (to_sense,
        # missing), how many times each cell was left out of an answer, those given up
        self._request: list[int] | None = None
        self._left_out: dict[int, int] = {}
        self._given_up: dict[int, int] = {}

    # -- the robot's loop ---------------------------------------------------------------------

    @property
    def done(self) -> bool:
        """Whether the mission is over (:meth:`result` may be called)."""
        return self._phase == _DONE

    def to_sense(self) -> list[Cell]:
        """The cells whose readings the planner needs before its next move: the cells not
        observed yet that the sensing from the robot's cell may read (the module docstring).
        Empty while a move is pending (handed out, not confirmed) or once done."""
        if self._phase != _SENSE:
            return []
        w = self._w
        flat = self._read_cells(False)
        self._asked = flat
        self._request = flat
        return [divmod(i, w) for i in flat]

    def observe(self, readings: Mapping[Cell, Any]) -> None:
        """Take ``{(row, col): reading}``: ``True`` (or 1) for an obstacle, ``False`` (0)
        for free. A cell read again as before changes nothing; read as an obstacle where
        free was read before, the obstacle wins — and if the planner had sensed it free,
        the mission replans at the next move (:meth:`failed` tells how; counted in
        ``stats["contradictions"]``). Not on the robot's own cell or the cell it is moving
        to: a one-line error (the robot says :meth:`failed` for a cell it cannot enter).
        A free reading of a known obstacle changes nothing. Cells the map gives
        (``outside``, ``walls``) keep the map's code."""
        h, w = self._h, self._w
        seen = self._seen
        buf = self._buf
        pend = self._pending
        now = time.time() if pend is not None else 0.0
        at = self._at
        for cell, value in readings.items():
            try:
                r, c = cell
                r, c = int(r), int(c)
            except (TypeError, ValueError):
                raise InvalidParameterError(f"reading of {cell!r}: not a (row, col) cell") from None
            if not (0 <= r < h and 0 <= c < w):
                raise InvalidParameterError(f"reading of cell ({r}, {c}): not on the {h}x{w} grid")
            if value is True or value is False:
                v = 1 if value else 0
            elif value in (0, 1):
                v = int(value)
            else:
                raise InvalidParameterError(
                    f"reading of cell ({r}, {c}): {value!r}, expected True (obstacle) or False"
                )
            i = r * w + c
            if v == 1 and i == self._start and not self._begun:
                raise InvalidStartError(f"the start ({r}, {c}) reads as an obstacle")
            if seen[i]:
                if not (v == 1 and buf[i] == FREE):
                    continue  # the same reading again, or free where an obstacle is known
                if self._ag.know[i] < _UNKNOWN:  # sensed free: the planner replans
                    if i == at or (self._phase == _MOVE and i == self._want):
                        where = "stands on" if i == at else "is moving to"
                        raise GridcoverError(
                            f"cell ({r}, {c}) reads as an obstacle, but the robot {where} "
                            "it (a move the robot cannot make: failed())"
                        )
                    self._contra.append(i)
            buf[i] = v
            seen[i] = 1
            if pend is not None:
                pend.append((READING, i, v, at, now))
        if self._request is not None and self._setup.give_up is not None:
            self._count_left_out(now)

    def _count_left_out(self, now: float) -> None:
        """After an answer: each cell of the request still needed counts a miss; a cell left
        out of ``give_up`` answers is given up."""
        request, self._request = self._request, None
        if self._phase != _SENSE or not request:
            return
        still = set(self._read_cells(True))
        limit = self._setup.give_up
        assert limit is not None
        for i in request:
            if i in still and i != self._at:
                n = self._left_out.get(i, 0) + 1
                self._left_out[i] = n
                if n >= limit:
                    self._give_up(i, n, now)

    def _give_up(self, i: int, asks: int, now: float) -> None:
        """Cell ``i`` is never read: the sensing takes it for a wall (never entered, no way
        through it), the record and the result say it was not scanned."""
        self._buf[i] = OBSTACLE
        self._seen[i] = 1
        self._given_up[i] = asks
        self._left_out.pop(i, None)
        if self._pending is not None:
            self._pending.append((GAVE_UP, i, asks, self._at, now))

    def next_move(self) -> Cell | None:
        """The cell to drive to next — a 4-neighbour of the robot's cell, or with motion 8
        maybe a diagonal one — or ``None`` once the mission is done. Hands the same move
        out again until :meth:`arrived` confirms it. Raises
        :class:`~gridcover.errors.GridcoverError` if a reading the sensing needs is missing
        (:meth:`to_sense`)."""
        if self._phase == _MOVE:
            return divmod(self._want, self._w)
        if self._phase == _DONE:
            return None
        missing = self._missing()
        if missing:
            more = f" and {len(missing) - 5} more" if len(missing) > 5 else ""
            cells = ", ".join(f"({r}, {c})" for r, c in missing[:5])
            raise GridcoverError(f"missing readings: {cells}{more} (see to_sense())")
        now = time.time()
        self._step()
        self._budgets(now)
        if self._pending is not None:
            self._flush(now)
        return divmod(self._want, self._w) if self._phase == _MOVE else None

    def arrived(self, cell: Cell) -> None:
        """Confirm the robot stands on ``cell``, the move :meth:`next_move` handed out."""
        i = self._pending_move("arrived", cell)
        self._phase = _SENSE
        self._at = i
        self._asked = None
        self._request = None
        self._bound = self._next_bound
        if self._pending is not None:
            self._pending.append((ARRIVED, i, 0, i, time.time()))

    def failed(self, cell: Cell) -> None:
        """The robot could not enter ``cell``, the move :meth:`next_move` handed out: it
        stays where it was, the cell becomes an obstacle (whatever was read there), and
        the mission replans. The planner's own plan is given up — it cannot take back a
        cell it knows free — and the footprint sweep finishes the coverage from what is
        known (the sweep every planner is followed by with a wider sensor,
        :mod:`gridcover.planners._footsweep`: to the nearest cell not stood on whose
        footprint holds a cell not sensed yet, by the shortest known free way, until there
        is none), so every cell still sensable is sensed."""
        i = self._pending_move("failed", cell)
        self._buf[i] = OBSTACLE
        self._seen[i] = 1
        self._ag.know[i] = OBSTACLE  # the knowledge learns it: no way plans through it
        self._bound = None  # the way back may have gone through it
        self._replan()
        self._failures += 1
        self._stats["failed_moves"] = self._failures
        self._phase = _SENSE
        self._asked = None
        self._request = None
        if self._pending is not None:
            self._pending.append((FAILED, i, 0, self._at, time.time()))

    def _pending_move(self, what: str, cell: Cell) -> int:
        """The flat index of ``cell``, checked to be the move handed out."""
        if self._phase != _MOVE:
            raise GridcoverError(f"{what}({tuple(cell)!r}): no move is pending")
        try:
            r, c = cell
            i = int(r) * self._w + int(c)
        except (TypeError, ValueError):
            raise InvalidParameterError(f"{what}({cell!r}): not a (row, col) cell") from None
        if i != self._want:
            wr, wc = divmod(self._want, self._w)
            raise GridcoverError(f"{what} ({r}, {c}), but the move is to ({wr}, {wc})")
        return i

    def _replan(self) -> None:
        """Give the planner up for the footprint sweep, from where the agent stands (on the
        battery's way back: a new way back)."""
        from gridcover.planners._footsweep import KERNEL as FOOTSWEEP

        self._stats.update(self._kernel.stats(self._state))
        if self._returning:
            self._head_back(self._at)
            return
        warm("<footprint sweep>", FOOTSWEEP, {}, self._sens.kind != "cross")
        plan_walk(self._ag, 0, 0, -1, False)  # no pending walk of the planner's
        self._kernel = FOOTSWEEP
        self._state = FOOTSWEEP.init(self._h, self._w, 0, {})
        self._resume = None
        self._legs = []
        self._regrant = False

    def missing(self) -> list[Cell]:
        """The cells :meth:`next_move` still needs readings of (empty when it can go on):
        among :meth:`to_sense`'s cells, those the readings so far do not let the sensing
        pass by — with line of sight, a cell behind a wall the robot reported is not
        needed, so a robot may leave out what it cannot see."""
        if self._phase != _SENSE:
            return []
        out = self._missing()
        self._request = [r * self._w + c for r, c in out]
        return out

    @property
    def given_up(self) -> dict[Cell, int]:
        """The cells given up (``give_up``): never read, each with the asks it went
        unanswered."""
        return {divmod(i, self._w): n for i, n in sorted(self._given_up.items())}

    # -- inside ---------------------------------------------------------------------------------

    def _read_cells(self, exact: bool) -> list[int]:
        """The flat cells :func:`_reads` finds from the robot's cell."""
        args = (
            self._seen_np,
            self._buf_np,
            self._ag.know,
            self._h,
            self._w,
            self._at,
            self._tab,
            self._los,
            exact,
            self._mark,
            self._out,
        )
        if self._reads_fn is None:
            _reads(*args)  # compiled (or loaded) on the first call
            self._reads_fn = _entry(_reads, args)
        m = self._reads_fn(*args)
        out: list[int] = self._out[:m].tolist()
        return out

    def _missing(self) -> list[Cell]:
        """The cells not observed that the sensing from the robot's cell will read. None
        when every cell :meth:`to_sense` listed since the robot got there is observed: what
        it lists holds them all (the knowledge does not change in between)."""
        asked = self._asked
        if asked is not None:
            seen = self._seen
            if all(seen[i] for i in asked):
                return []
        return [divmod(i, self._w) for i in self._read_cells(True)]

    def _step(self) -> None:
        """Make the granted move (sensing there) and plan to the next; then, if readings
        contradicted cells the planner had sensed free, the obstacles win: the knowledge
        learns them and the mission replans from where the agent stands (as after a failed
        move)."""
        self._advance()
        if self._contra:
            know = self._ag.know
            for i in self._contra:
                know[i] = OBSTACLE
                self._contradicted.add(i)
            self._contra.clear()
            self._bound = None
            self._replan()
            self._stats["contradictions"] = len(self._contradicted)
            self._advance()

    def _advance(self) -> None:
        """Sense from the robot's cell (the first time: begin there; later: the granted
        move) and run the kernel to its next pause or its end."""
        ag = self._ag
        truth = self._truth
        self._asked = None
        if not self._regrant:  # after a failed move: no move to grant, a new plan
            expect = int(ag.ctl[0])
            self._regrant = True
        elif self._begun:
            expect = int(ag.ctl[0]) + 1
            grant(ag)
        else:
            expect = 1
            begin(ag, truth, self._at)
            self._begun = True
        kernel = self._kernel
        state = self._state
        resume = self._resume
        t0 = time.perf_counter()
        while True:
            if resume is None:
                resume = self._resume = _entry(kernel.resume, (truth, ag, state))
            code, state = resume(truth, ag, state)
            if code == RUN_FULL:  # the trace buffers are full: grow them and go on
                ag = self._ag = grow(ag)
                continue
            if code == RUN_OK:
                self._stats.update(kernel.stats(state))
                if self._legs:
                    kernel, cell = self._legs.pop(0)
                    state = kernel.init(self._h, self._w, cell, {})
                    self._kernel = kernel
                    resume = None
                    continue
            break
        self._seconds += time.perf_counter() - t0
        self._state = state
        if int(ag.ctl[0]) != expect:  # pragma: no cover - the pause handshake's promise
            raise GridcoverError("internal error: the planner did not make the granted move")
        if code == RUN_PAUSE:
            self._want = wanted(ag)
            self._phase = _MOVE
        else:  # done: finished, or stopped (an illegal move)
            self._code = int(code)
            self._phase = _DONE

    # -- budgets ------------------------------------------------------------------------------

    def _budgets(self, now: float) -> None:
        """After the planner ran to its next move (or its end), at Unix time ``now``: stop
        for a spent budget, or turn back for the battery."""
        s = self._setup
        if self._phase == _DONE:
            if self._returning:  # back at the start (or stranded: no way back)
                self._end = _END_BATTERY if self._short else self._code
            elif s.battery is not None and self._code == RUN_OK and self._at != self._start:
                self._head_back(self._at)  # the planner is done: home, the coverage whole
                self._advance()
                self._budgets(now)
            else:
                self._end = self._code
            return
        k = self.moves
        if (s.max_moves is not None and k >= s.max_moves) or (
            s.max_seconds is not None and now - self._began >= s.max_seconds
        ):
            self._stop(_END_BUDGET)
            return
        battery = s.battery
        if battery is None:
            return
        if self._returning:
            if k + 1 > battery:  # a failed move made the way back too long: stranded
                self._stop(_END_BATTERY)
            return
        bound = self._bound
        if bound is not None and k + 2 + bound <= battery:
            self._next_bound = bound + 1  # the way back grows by at most a move
            return
        d = self._way_back(self._want)
        if d is not None and k + 1 + len(d) <= battery:
            self._next_bound = len(d)
            return
        self._short = True
        self._head_back(self._at)
        self._advance()  # to the first move of the way back, or done on the start
        self._budgets(now)

    def _stop(self, end: int) -> None:
        self._stats.update(self._kernel.stats(self._state))
        self._phase = _DONE
        self._end = end

    def _way_back(self, frm: int) -> list[int] | None:
        """The cells of the shortest known-free way (4-neighbour steps, the package's search
        with its tie-break) from ``frm`` to the start, after ``frm``; ``None``: there is
        none."""
        if self._scratch is None:
            self._scratch = _home.new_home_scratch(self._h * self._w)
        if frm != self._start:
            self._stats["battery_searches"] = self._stats.get("battery_searches", 0) + 1
        return _home.way_home(self._ag.know, self._h, self._w, frm, self._start, self._scratch)

    def _head_back(self, frm: int) -> None:
        """Give the planner up for the way back to the start from ``frm``; the next
        :meth:`_advance` (granting nothing) runs it."""
        plan = self._way_back(frm) or []
        self._returning = True
        self._legs = []
        plan_walk(self._ag, 0, 0, -1, False)
        self._kernel = _home.KERNEL
        self._state = _home.KERNEL.init(self._h, self._w, frm, {"plan": plan})
        self._resume = None
        self._regrant = False

    def _flush(self, now: float) -> None:
        assert self._journal is not None and self._pending is not None
        if self._phase == _MOVE:
            self._pending.append((MOVE, self._want, 0, self._at, now))
        else:
            self._pending.append((DONE, 0, self._end, self._at, now))
        self._journal.write(self._pending)
        self._pending.clear()
        if self._phase == _DONE:
            self.close()

    # -- afterwards --------------------------------------------------------------------------

    def observed(self) -> Grid:
        """The mission's map: each cell as observed (the map's ``outside`` and ``walls``
        included), the cells never observed as free."""
        seen = self._seen_np.astype(bool)
        cells = np.where(seen, self._buf_np, FREE).astype(np.uint8).reshape(self._h, self._w)
        return Grid(cells, start=self._setup.start, name="<mission>")

    def result(self, grid: Grid | ArrayLike | None = None) -> CoverageResult:
        """The mission's :class:`~gridcover.result.CoverageResult`, as ``cover()`` builds it:
        over :meth:`observed` (the module docstring), or over ``grid``, the ground truth
        when it is known afterwards. ``metrics["seconds"]`` is the planner's time."""
        if self._phase != _DONE:
            raise GridcoverError("the mission is not done: no result yet")
        s = self._setup
        if grid is None:
            g = self.observed()
        else:
            g = as_grid(grid)
            if g.shape != (s.h, s.w):
                raise InvalidParameterError(
                    f"result(grid=): a {g.height}x{g.width} grid, the mission is {s.h}x{s.w}"
                )
        ag = self._ag
        n = int(ag.ctl[0])
        raw = RawTrace(ag.path[:n].copy(), ag.kinds[:n].copy(), self._code, dict(self._stats))
        res = build_result(
            g, s.start, s.planner, s.params, raw, self._seconds, sensor=self._sens, motion=s.motion
        )
        if grid is None and self._given_up:
            res = self._not_scanned(res)
        why = _WHY.get(self._end)
        return res if why is None else dataclasses.replace(res, status=why)

    def _not_scanned(self, res: CoverageResult) -> CoverageResult:
        """``res`` over :meth:`observed`, where the cells given up (``give_up``) are walls,
        with those it counts as sensed obstacles counted instead as not scanned: out of
        ``obstacles_found`` and ``sensed``, into ``unsensed``; the coverage counts them
        sensable, not covered."""
        w = self._w
        found = res.obstacles_found
        flat = found[:, 0] * w + found[:, 1] if found.shape[0] else np.zeros(0, np.int64)
        gone = np.isin(flat, np.fromiter(self._given_up, np.int64))
        n = int(gone.sum())
        if n == 0:
            return res
        unsensed = np.concatenate([res.unsensed, found[gone]]).astype(res.unsensed.dtype)
        order = np.lexsort((unsensed[:, 1], unsensed[:, 0]))
        metrics = dict(res.metrics)
        sensable = int(metrics["sensable"])
        covered = round(float(metrics["coverage"]) * sensable)
        metrics["sensed"] = int(metrics["sensed"]) - n
        metrics["coverage"] = (covered - n) / sensable if sensable else 1.0
        status = "incomplete" if res.status == "complete" else res.status
        return dataclasses.replace(
            res,
            obstacles_found=found[~gone],
            unsensed=unsensed[order],
            metrics=metrics,
            status=status,
        )

    @property
    def shape(self) -> tuple[int, int]:
        return self._h, self._w

    @property
    def start(self) -> Cell:
        return self._setup.start

    @property
    def planner(self) -> str:
        return self._setup.planner

    @property
    def params(self) -> dict[str, Any]:
        return dict(self._setup.params)

    @property
    def sensor(self) -> str:
        return str(self._setup.sensor)

    @property
    def motion(self) -> int:
        return self._setup.motion

    @property
    def position(self) -> Cell:
        """The cell the robot stands on, as last confirmed (the start at first)."""
        return divmod(self._at, self._w)

    @property
    def pending(self) -> Cell | None:
        """The move handed out and not confirmed yet, or ``None``."""
        return divmod(self._want, self._w) if self._phase == _MOVE else None

    @property
    def moves(self) -> int:
        """Moves made so far (confirmed and sensed from)."""
        return max(0, int(self._ag.ctl[0]) - 1)

    @property
    def path(self) -> NDArray[np.int32]:
        """``(n, 2)`` the cells the planner has stood on, in order (the start first)."""
        n = int(self._ag.ctl[0]) if self._begun else 0
        flat = self._ag.path[:n] if n else np.array([self._at], np.int32)
        out = np.empty((flat.shape[0], 2), np.int32)
        np.divmod(flat, self._w, out=(out[:, 0], out[:, 1]))
        return out

    @property
    def journal(self) -> Path | None:
        """The journal's path, or ``None``."""
        return None if self._journal is None else self._journal.path

    def close(self) -> None:
        """Close the journal (if any); the mission can be resumed from it later."""
        if self._journal is not None:
            self._journal.close()
            self._journal = None
            self._pending = None

    def __enter__(self) -> Mission:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = ("sensing", "moving", "done")[self._phase]
        return (
            f"<Mission {self._setup.planner} {self._h}x{self._w} at {self.position}, "
            f"{self.moves} moves, {state}>"
        )

    # -- the journal -----------------------------------------------------------------------

    @classmethod
    def resume(cls, path: str | Path, *, durable: bool | None = None, **expect: Any) -> Mission:
        """Carry on the mission journalled at ``path``: replay its records through the
        planner and go on writing after them.

        Readings the journal holds are not asked for again; a move it handed out but that
        was not confirmed is handed out again by :meth:`next_move`. ``expect``: mission
        parameters (``shape``, ``start``, ``planner``, ``params``, ``sensor``, ``motion``,
        ``outside``, ``walls``) the journal must agree with. ``durable``: as in the
        constructor; ``None`` keeps the journal's. A journal that is missing, of another
        format or gridcover version, damaged, disagreeing with ``expect`` or that does not
        replay raises a one-line :class:`~gridcover.errors.GridcoverError` and is left as it
        was."""
        p = Path(path)
        m, contents = cls._load(p, expect)
        if m._phase != _DONE:
            keep = contents.durable if durable is None else durable
            m._journal = Journal.reopen(p, contents.seq, contents.crc, keep)
            m._pending = []
        return m

    @classmethod
    def _load(cls, p: Path, expect: dict[str, Any]) -> tuple[Mission, Contents]:
        """The mission journalled at ``p``, replayed (not open for writing), and what the
        journal holds."""
        contents = read(p)
        here = _version()
        if contents.version != here:
            raise JournalError(
                f"journal {p} was written by gridcover {contents.version}; this is {here}, "
                "whose planners may move otherwise"
            )
        try:
            setup = _Setup.from_json(contents.mission)
        except (GridcoverError, KeyError, TypeError, ValueError) as e:
            raise JournalError(f"journal {p}: its mission parameters are damaged ({e})") from None
        for key, value in expect.items():
            why = setup.disagreement(key, value)
            if why is not None:
                raise JournalError(f"journal {p} disagrees: {why}")
        m = cls.__new__(cls)
        m._open(setup)
        began = contents.mission.get("began")
        if isinstance(began, (int, float)) and not isinstance(began, bool):
            m._began = float(began)  # the clock goes on from the mission's beginning
        elif setup.max_seconds is not None:
            raise JournalError(f"journal {p}: its mission parameters are damaged (no began)")
        try:
            m._replay(contents.events)
        except GridcoverError as e:
            raise JournalError(f"journal {p} does not replay: {e}") from None
        return m, contents

    def _replay(self, events: list[Any]) -> None:
        w = self._w
        for ev in events:
            if self._phase == _DONE:
                raise GridcoverError(f"record {ev.seq} follows the end of the mission")
            if ev.kind == READING:
                self.observe({divmod(ev.cell, w): ev.value})
            elif ev.kind == ARRIVED:
                self.arrived(divmod(ev.cell, w))
            elif ev.kind == FAILED:
                self.failed(divmod(ev.cell, w))
            elif ev.kind == GAVE_UP:
                if self._seen[ev.cell] or self._phase != _SENSE:
                    raise GridcoverError(f"record {ev.seq} gives up a cell read or not asked for")
                self._give_up(ev.cell, ev.value, ev.t)
            elif ev.kind == MOVE or ev.kind == DONE:
                if self._phase != _SENSE:
                    raise GridcoverError(f"record {ev.seq}: a move while one is pending")
                missing = self._missing()
                if missing:
                    raise GridcoverError(f"record {ev.seq}: readings missing for {missing[0]}")
                self._step()
                self._budgets(ev.t)  # the time the decision was taken at, as journalled
                if ev.kind == MOVE and (self._phase != _MOVE or self._want != ev.cell):
                    raise GridcoverError(
                        f"record {ev.seq} moves to {divmod(ev.cell, w)}, the planner to "
                        f"{self.pending}"
                    )
                if ev.kind == DONE and (self._phase != _DONE or self._end != ev.value):
                    raise GridcoverError(f"record {ev.seq} ends the mission, the planner does not")


# -- the mission record ------------------------------------------------------------------------


@dataclass(frozen=True)
class RecordRow:
    """One cell of the mission record (:func:`record`)."""

    row: int
    col: int
    #: ``scanned`` (sensed free), ``obstacle`` (sensed, or a wall the map gives) or
    #: ``unscanned``
    status: str
    #: ``sensor`` (the robot read it), ``map`` (the map gave it), ``failed`` (an obstacle
    #: because the robot could not enter it), ``contradicted`` (read free, then an
    #: obstacle) or empty (never read)
    source: str
    first_read: float | None  #: Unix time of the robot's first reading of the cell
    read_from: Cell | None  #: where the robot stood then
    reason: str  #: why an unscanned cell was not scanned; empty otherwise


def record(path: str | Path) -> tuple[Mission, list[RecordRow]]:
    """The record of the mission journalled at ``path`` (which is only read): the mission
    replayed, and a row for every cell of the area (cells outside it are left out) —
    each cell scanned with the time it was first read and from where, each obstacle found
    (and the map's walls), each cell not scanned with the reason. Raises what
    :meth:`Mission.resume` raises for a journal it cannot use."""
    m, contents = Mission._load(Path(path), {})
    first: dict[int, tuple[float, int]] = {}
    failed = set()
    for ev in contents.events:
        if ev.kind == READING and ev.cell not in first:
            first[ev.cell] = (ev.t, ev.at)
        elif ev.kind == FAILED:
            failed.add(ev.cell)
    w = m._w
    know = m._ag.know
    s = m._setup
    prior = np.zeros(m._h * w, bool)
    if s.walls is not None:
        prior |= s.walls.reshape(-1)
    outside = s.outside.reshape(-1) if s.outside is not None else np.zeros(m._h * w, bool)
    why_default = "not reached yet: the mission is not finished"
    blocked: set[int] = set()
    if m.done:
        res = m.result()
        blocked = {int(r) * w + int(c) for r, c in res.blocked.tolist()}
        if res.status == "complete":
            why_default = "out of reach: in view of no cell the robot can reach"
        elif res.status in ("budget_exhausted", "budget"):
            why_default = "not reached: the move budget ran out"
        elif res.status == "battery_return":
            why_default = "not reached: the battery was needed for the way back"
        else:
            why_default = f"not reached: the planner's run ended {res.status}"
    rows = []
    for i in range(m._h * w):
        if outside[i]:
            continue
        k = int(know[i])
        got = first.get(i)
        when, at = (got[0], divmod(got[1], w)) if got is not None else (None, None)
        if prior[i]:
            source = "map"
        elif i in failed:
            source = "failed"  # an obstacle because the robot could not enter it
        elif i in m._contradicted:
            source = "contradicted"  # read free, then an obstacle: the obstacle won
        else:
            source = "sensor" if got is not None else ""
        if prior[i]:
            status, reason = "obstacle", ""
        elif i in m._given_up:
            status = "unscanned"
            reason = f"no reading: asked for {m._given_up[i]} times, never read"
        elif k < _UNKNOWN:
            status, reason = ("obstacle" if k == OBSTACLE else "scanned"), ""
        else:
            status = "unscanned"
            reason = (
                "enclosed: every neighbour is an obstacle or outside the area"
                if i in blocked
                else why_default
            )
        r, c = divmod(i, w)
        rows.append(RecordRow(r, c, status, source, when, at, reason))
    return m, rows
