"""The route a robot drives along a path: which cells become waypoints, its length and time.

A path is ``(n, 2)`` cells, consecutive cells 4-neighbours (``docs/coordinates.md``).

* **Waypoint modes** (:func:`keep_indices`): ``cells`` keeps every path cell; ``corners``
  keeps the start, the end, every cell where the heading changes (a U-turn included) and,
  on a straight longer than the spacing, one cell every ``spacing`` moves. Between two kept
  cells the path is a straight, axis-aligned run, so the polyline through the kept cells'
  centres passes through exactly the path's cells, in the same order.
* **Length**: moves × the cell size (metres when the map has a resolution, cells otherwise).
* **Turns**: each heading change between consecutive moves counts in quarter turns, 90° one
  and a U-turn (180°) two. The robot's heading before the first move is not known, so no
  turn is counted there.
* **Time**: ``length / speed + quarter_turns × turn_time``: driving at constant speed,
  turning on the spot. Accelerations and stops at waypoints are not modelled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gridcover.errors import GridcoverError
from gridcover.grid import Grid

__all__ = [
    "DEFAULT_SPACING",
    "MODES",
    "Route",
    "check_speed",
    "expand",
    "keep_indices",
    "plan_route",
    "quarter_turns",
    "spacing_moves",
]

MODES = ("cells", "corners")
#: ``--waypoint-spacing``'s default in metres: on maps with a resolution, corners mode keeps
#: a waypoint at least every 2 m of a straight. Maps without one: no limit.
DEFAULT_SPACING = 2.0


def _steps(path: NDArray[Any]) -> NDArray[np.int64]:
    return np.diff(np.asarray(path, dtype=np.int64).reshape(-1, 2), axis=0)


def keep_indices(path: NDArray[Any], mode: str = "cells", every: int = 0) -> NDArray[np.int64]:
    """The indices of ``path`` kept as waypoints, ascending, first and last included.

    ``mode`` is ``cells`` (all) or ``corners``; ``every`` > 0 (corners only) also keeps one
    cell every ``every`` moves along a straight, counted from the straight's start.

    >>> p = np.array([(0, 0), (0, 1), (0, 2), (0, 3), (1, 3), (2, 3), (2, 2)])
    >>> keep_indices(p, "corners").tolist()
    [0, 3, 5, 6]
    >>> keep_indices(p, "corners", every=2).tolist()
    [0, 2, 3, 5, 6]
    """
    n = len(path)
    if mode not in MODES:
        raise GridcoverError(f"waypoint mode {mode!r}: choose one of {', '.join(MODES)}")
    if mode == "cells" or n <= 2:
        return np.arange(n, dtype=np.int64)
    s = _steps(path)
    turn = np.flatnonzero(np.any(s[1:] != s[:-1], axis=1)) + 1
    kept = np.concatenate([[0], turn, [n - 1]]).astype(np.int64)
    if every > 0:
        gaps = np.diff(kept)
        extra = (gaps - 1) // every  # cells to add strictly inside each straight
        if extra.any():
            owner = np.repeat(np.arange(len(gaps)), extra)
            first = np.cumsum(extra) - extra  # where each straight's extras begin
            k = np.arange(len(owner)) - np.repeat(first, extra) + 1
            kept = np.sort(np.concatenate([kept, kept[owner] + k * every]))
    return kept


def expand(cells: NDArray[Any]) -> NDArray[np.int64]:
    """The cells a polyline through ``cells``' centres passes, in order, when every segment
    is axis-aligned or diagonal (45°, a run of diagonal steps): the inverse of thinning a
    path with :func:`keep_indices`. Raises ``ValueError`` on any other segment.

    >>> expand(np.array([(0, 0), (0, 3), (2, 3), (0, 5)])).tolist()
    [[0, 0], [0, 1], [0, 2], [0, 3], [1, 3], [2, 3], [1, 4], [0, 5]]
    """
    c = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    if len(c) < 2:
        return c.copy()
    d = np.diff(c, axis=0)
    a = np.abs(d)
    if np.any((a[:, 0] != 0) & (a[:, 1] != 0) & (a[:, 0] != a[:, 1])):
        raise ValueError("a segment is neither axis-aligned nor diagonal")
    n = a.max(axis=1)
    unit = np.sign(d)
    seg = np.repeat(np.arange(len(d)), n)
    k = np.arange(len(seg)) - np.repeat(np.cumsum(n) - n, n) + 1
    return np.concatenate([c[:1], c[seg] + unit[seg] * k[:, None]])


def spacing_moves(spacing: float, grid: Grid) -> int:
    """``spacing`` (metres on a map with a resolution, cells otherwise) as a number of moves:
    the most moves whose length is at most ``spacing``, at least 1; 0 for ``spacing`` 0 (no
    limit)."""
    if spacing == 0:
        return 0
    res = grid.resolution if grid.resolution is not None else 1.0
    return max(1, math.floor(spacing / res + 1e-9))


def quarter_turns(path: NDArray[Any]) -> int | float:
    """Heading changes between consecutive moves in quarter turns (90° one, U-turn two, a
    diagonal path's 45° a half): an int when whole.

    >>> quarter_turns(np.array([(0, 0), (0, 1), (1, 1), (1, 0), (1, 1)]))
    4
    >>> quarter_turns(np.array([(0, 0), (0, 1), (1, 2), (2, 2)]))
    1
    """
    s = _steps(path)
    s = s[np.any(s != 0, axis=1)]
    if len(s) < 2:
        return 0
    heading = np.round(np.degrees(np.arctan2(s[:, 0], s[:, 1])) / 45).astype(np.int64)
    change = np.abs((heading[1:] - heading[:-1] + 4) % 8 - 4)  # in 45° units, 0..4
    units = int(change.sum())
    return units // 2 if units % 2 == 0 else units / 2


def diagonal_moves(path: NDArray[Any]) -> int:
    """How many moves of ``path`` are diagonal steps (motion 8).

    >>> diagonal_moves(np.array([(0, 0), (1, 1), (1, 2)]))
    1
    """
    s = _steps(path)
    return int(np.count_nonzero((s[:, 0] != 0) & (s[:, 1] != 0)))


@dataclass(frozen=True)
class Route:
    """The length and estimated time of driving a path.

    ``cell`` is the length of a move (the map's resolution, or 1 without one: ``unit`` is
    then ``"cells"`` and ``speed`` is in cells per second).
    """

    moves: int
    cell: float
    unit: str
    quarter_turns: int | float
    speed: float | None = None
    turn_time: float = 0.0
    diagonals: int = 0  #: moves that are diagonal steps (√2 cells long)

    @property
    def length(self) -> float:
        return (self.moves - self.diagonals + math.sqrt(2) * self.diagonals) * self.cell

    @property
    def seconds(self) -> float | None:
        """``length / speed + quarter_turns × turn_time``; None without a speed."""
        if self.speed is None:
            return None
        return self.length / self.speed + self.quarter_turns * self.turn_time

    def to_dict(self) -> dict[str, Any]:
        return {
            "length": round(self.length, 6),
            "unit": self.unit,
            "moves": self.moves,
            "quarter_turns": self.quarter_turns,
            "diagonals": self.diagonals,
            "speed": self.speed,
            "turn_time": self.turn_time,
            "seconds": None if self.seconds is None else round(self.seconds, 3),
        }

    def describe(self) -> str:
        """One line for a person: the length, the turns, and the time if there is a speed."""
        diag = f", {self.diagonals} of them diagonal" if self.diagonals else ""
        if self.unit == "m":
            text = f"length {self.length:.2f} m ({self.moves} moves of {self.cell:g} m{diag})"
            rate = "m/s"
        elif self.diagonals:
            text = f"length {self.length:.2f} cells ({self.moves} moves{diag}; the map has no "
            text += "resolution)"
            rate = "cells/s"
        else:
            text = f"length {self.moves} cells ({self.moves} moves; the map has no resolution)"
            rate = "cells/s"
        text += f", {self.quarter_turns} quarter turns (90° each, a U-turn is 2)"
        if self.speed is None:
            return text + "; --speed gives an estimated time"
        assert self.seconds is not None
        return (
            text + f"; estimated {_duration(self.seconds)} at {self.speed:g} {rate}"
            f" + {self.turn_time:g} s a quarter turn"
        )


def _duration(seconds: float) -> str:
    """``45.2 s``, ``12 min 3 s``, ``2 h 05 min``."""
    if seconds < 60:
        return f"{seconds:.1f} s"
    s = round(seconds)
    if s < 3600:
        return f"{s // 60} min {s % 60} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"


def check_speed(speed: float | None, turn_time: float | None) -> None:
    """Refuse a ``--speed`` that is not above 0, a ``--turn-time`` below 0 or without a
    speed (it would estimate nothing)."""
    if speed is not None and not (math.isfinite(speed) and speed > 0):
        raise GridcoverError(f"--speed {speed}: expected metres per second above 0")
    if turn_time is not None:
        if speed is None:
            raise GridcoverError("--turn-time needs --speed: together they estimate the time")
        if not (math.isfinite(turn_time) and turn_time >= 0):
            raise GridcoverError(f"--turn-time {turn_time}: expected seconds >= 0")


def plan_route(
    path: NDArray[Any], grid: Grid, speed: float | None = None, turn_time: float = 0.0
) -> Route:
    """The :class:`Route` of ``path`` on ``grid``.

    >>> g = Grid(np.zeros((3, 4), np.uint8), resolution=0.5, origin=(0.0, 0.0, 0.0))
    >>> r = plan_route(np.array([(0, 0), (0, 1), (1, 1), (1, 0)]), g, speed=0.25, turn_time=2)
    >>> r.length, r.quarter_turns, r.seconds
    (1.5, 2, 10.0)
    """
    s = _steps(path)
    moves = int(np.count_nonzero(np.any(s != 0, axis=1)))
    metres = grid.resolution is not None
    return Route(
        moves=moves,
        cell=float(grid.resolution) if grid.resolution is not None else 1.0,
        unit="m" if metres else "cells",
        quarter_turns=quarter_turns(path),
        speed=None if speed is None else float(speed),
        turn_time=float(turn_time),
        diagonals=diagonal_moves(path),
    )
