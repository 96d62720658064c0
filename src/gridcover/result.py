"""The result of a run: the trace, what was found, the metrics, and its JSON form.

JSON contract ``gridcover.result/1`` (documented in ``docs/formats.md``)::

    {"schema": "gridcover.result/1", "planner": str, "params": {...}, "start": [r, c],
     "grid": {"height": H, "width": W}, "sensor": spec, "motion": 4 | 8,
     "clearance": cells,
     "end_point": [r, c] | null,
     "path": [[r, c], ...], "step_kinds": [k, ...],
     "obstacles_found": [[r, c], ...], "unsensed": [[r, c], ...], "blocked": [[r, c], ...],
     "status": "complete" | "incomplete" | "budget_exhausted" | "illegal_move"
               | "budget" | "battery_return",
     "metrics": {...}}
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np
from numpy.typing import NDArray

from gridcover._jit import jit
from gridcover.grid import Cell, Grid
from gridcover.metrics import summarise
from gridcover.trace import RUN_BUDGET, RUN_ILLEGAL, RUN_PAUSE, RawTrace

__all__ = ["SCHEMA", "STATUSES", "CoverageResult", "build_result", "read_result"]

SCHEMA = "gridcover.result/1"
#: ``budget`` and ``battery_return``: a :class:`~gridcover.mission.Mission` stopped by its
#: move or time budget, or turned back to the start by its battery
STATUSES = (
    "complete",
    "incomplete",
    "budget_exhausted",
    "illegal_move",
    "budget",
    "battery_return",
)
RESULT_SUFFIXES = (".json", ".npz")  #: the result files write_json / write_npz make


@dataclass(frozen=True, eq=False)
class CoverageResult:
    """What a coverage run produced.

    Attributes
    ----------
    planner, params
        The planner's registry name and the parameter values it ran with.
    grid
        The ground truth it ran on.
    start
        The start cell ``(row, col)``.
    path
        ``(n, 2)`` ``int32`` array of every cell occupied, in order, start first.
    step_kinds
        ``(n,)`` ``uint8``: how each path cell was reached — see ``gridcover.trace.STEP_*``
        (0 start, 1 flow path, 2 diverted path, 3 final sweep).
    obstacles_found
        ``(k, 2)`` obstacle cells the agent sensed.
    unsensed
        ``(m, 2)`` cells inside the area that were never sensed.
    blocked
        The unsensed cells all of whose neighbours are obstacles, outside or off the grid:
        the paper's *blocked* cells (e.g. C41 in Fig. 4).
    status
        ``complete`` (every sensable cell sensed), ``incomplete``, ``budget_exhausted`` or
        ``illegal_move`` (the planner tried a move the simulator refused; the trace stops
        there); a mission's also ``budget`` (its move or time budget spent) or
        ``battery_return`` (turned back to the start by its battery).
    metrics
        See :mod:`gridcover.metrics`.
    stats
        The planner's counters.
    clearance
        The robot's clearance in cells (:mod:`gridcover.clearance`): no path cell's centre
        lies within it of an obstacle's. 0: none.
    sensor
        The sensor's spec (:func:`gridcover.sensors.parse_sensor`), ``cross`` by default.
    motion
        The motion model (:mod:`gridcover.motion`): 4 (cardinal steps, the default) or 8
        (diagonal steps too, never cutting a corner).
    end_point
        The end point the path was asked to finish on (``cover(..., end=)``), or ``None``;
        ``stats["end_reached"]`` says whether it did.
    """

    planner: str
    params: dict[str, Any]
    grid: Grid
    start: Cell
    path: NDArray[np.int32]
    step_kinds: NDArray[np.uint8]
    obstacles_found: NDArray[np.int64]
    unsensed: NDArray[np.int64]
    blocked: NDArray[np.int64]
    status: str
    metrics: dict[str, Any]
    stats: dict[str, Any] = field(default_factory=dict)
    clearance: float = 0.0
    end_point: Cell | None = None
    sensor: str = "cross"
    motion: int = 4

    @property
    def end(self) -> Cell:
        """The last cell of the path."""
        return int(self.path[-1, 0]), int(self.path[-1, 1])

    def ids(self, cells: NDArray[Any] | None = None) -> list[str]:
        """Paper ids ``Cn`` of ``cells`` (default: the path)."""
        a = self.path if cells is None else cells
        w = self.grid.width
        return [f"C{int(r) * w + int(c) + 1}" for r, c in a]

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready dict of the ``gridcover.result/1`` contract (small results: it
        builds Python lists; :meth:`write_json` streams instead)."""
        return {
            "schema": SCHEMA,
            "planner": self.planner,
            "params": dict(self.params),
            "start": [int(self.start[0]), int(self.start[1])],
            "grid": {"height": self.grid.height, "width": self.grid.width},
            "sensor": self.sensor,
            "motion": self.motion,
            "clearance": self.clearance,
            "end_point": None if self.end_point is None else list(map(int, self.end_point)),
            "path": self.path.tolist(),
            "step_kinds": self.step_kinds.tolist(),
            "obstacles_found": self.obstacles_found.tolist(),
            "unsensed": self.unsensed.tolist(),
            "blocked": self.blocked.tolist(),
            "status": self.status,
            "metrics": dict(self.metrics),
        }

    def write_json(self, dest: str | Path | IO[str]) -> None:
        """Write the JSON contract to a path or an open text stream.

        Streamed: the cell arrays are formatted in compiled chunks, never as Python lists,
        so a 10⁸-cell run's path is written at tens of MB/s in bounded memory.
        """
        if isinstance(dest, (str, Path)):
            with open(dest, "w", encoding="utf-8") as f:
                self._stream_json(f)
        else:
            self._stream_json(dest)

    def _stream_json(self, f: IO[str]) -> None:
        head = {k: v for k, v in self.to_dict_meta().items() if k != "metrics"}
        f.write(json.dumps(head)[:-1])
        for key in ("path", "step_kinds", "obstacles_found", "unsensed", "blocked"):
            f.write(f', "{key}": ')
            _write_array(f, getattr(self, key))
        f.write(', "metrics": ' + json.dumps(self.metrics) + "}\n")

    def to_dict_meta(self) -> dict[str, Any]:
        """The contract's fields other than the cell arrays."""
        return {
            "schema": SCHEMA,
            "planner": self.planner,
            "params": dict(self.params),
            "start": [int(self.start[0]), int(self.start[1])],
            "grid": {"height": self.grid.height, "width": self.grid.width},
            "sensor": self.sensor,
            "motion": self.motion,
            "clearance": self.clearance,
            "end_point": None if self.end_point is None else list(map(int, self.end_point)),
            "status": self.status,
            "metrics": dict(self.metrics),
        }

    def write_npz(self, dest: str | Path) -> None:
        """Write the compact binary form (``.npz``, see ``docs/formats.md``)."""
        np.savez(
            dest,
            meta=np.array(json.dumps(self.to_dict_meta())),
            path=self.path,
            step_kinds=self.step_kinds,
            obstacles_found=self.obstacles_found.astype(np.int32),
            unsensed=self.unsensed.astype(np.int32),
            blocked=self.blocked.astype(np.int32),
        )


_CHUNK = 1 << 20


@jit
def _format_ints(a: NDArray[np.int64], pairs: bool, out: NDArray[np.uint8]) -> int:
    """Write ``a`` (flat) as JSON numbers into ``out``: ``[r,c],[r,c]`` or ``k,k``."""
    p = 0
    digits = np.empty(20, np.uint8)
    n = a.shape[0]
    for q in range(n):
        if q > 0:
            out[p] = 44  # ,
            p += 1
        if pairs and q % 2 == 0:
            out[p] = 91  # [
            p += 1
        v = a[q]
        if v < 0:
            out[p] = 45  # -
            p += 1
            v = -v
        k = 0
        while True:
            digits[k] = 48 + v % 10
            k += 1
            v //= 10
            if v == 0:
                break
        for t in range(k - 1, -1, -1):
            out[p] = digits[t]
            p += 1
        if pairs and q % 2 == 1:
            out[p] = 93  # ]
            p += 1
    return p


def _write_array(f: IO[str], a: NDArray[Any]) -> None:
    pairs = a.ndim == 2
    flat = np.ascontiguousarray(a, dtype=np.int64).reshape(-1)
    f.write("[")
    step = _CHUNK * (2 if pairs else 1)
    buf = np.empty(step * 24, np.uint8)
    for i in range(0, len(flat), step):
        if i:
            f.write(",")
        m = _format_ints(flat[i : i + step], pairs, buf)
        f.write(buf[:m].tobytes().decode("ascii"))
    f.write("]")


def build_result(
    grid: Grid,
    start: Cell,
    planner: str,
    params: dict[str, Any],
    raw: RawTrace,
    seconds: float,
    *,
    passable: NDArray[np.bool_] | None = None,
    clearance: float = 0.0,
    end: Cell | None = None,
    sensor: Any = None,
    motion: int = 4,
) -> CoverageResult:
    """Turn a planner's raw trace into a :class:`CoverageResult` (the simulator's side).

    ``passable``: the cells the robot's centre may enter when it keeps a ``clearance``.
    ``motion``: the run's motion model (4 or 8), for the length and turn metrics."""
    w = grid.width
    flat = np.ascontiguousarray(raw.path, dtype=np.int32)
    path = np.empty((flat.shape[0], 2), np.int32)
    np.divmod(flat, w, out=(path[:, 0], path[:, 1]))
    summary = summarise(grid.cells, start, flat, seconds, passable, sensor=sensor, motion=motion)
    metrics = summary.metrics
    if raw.status == RUN_BUDGET:
        status = "budget_exhausted"
    elif raw.status == RUN_ILLEGAL:
        status = "illegal_move"
    elif raw.status == RUN_PAUSE:
        raise ValueError("a run stopped before a move (paused) has no result yet")
    else:
        status = "complete" if metrics["coverage"] >= 1.0 else "incomplete"
    return CoverageResult(
        planner=planner,
        params=params,
        grid=grid,
        start=start,
        path=path,
        step_kinds=np.ascontiguousarray(raw.kinds, dtype=np.uint8),
        obstacles_found=summary.obstacles_found,
        unsensed=summary.unsensed,
        blocked=summary.blocked,
        status=status,
        metrics=metrics,
        stats=dict(raw.extras),
        clearance=float(clearance),
        end_point=end,
        sensor="cross" if sensor is None else str(sensor),
        motion=int(motion),
    )


def read_result(path: str | Path) -> dict[str, Any]:
    """Read a result written by ``--json`` (``.json``) or ``--out`` (``.npz``) as a dict.

    The cell arrays come back as numpy arrays; the dict is what :func:`gridcover.verify`
    takes. Raises :class:`~gridcover.errors.GridcoverError` on a file that is not one.
    """
    from gridcover.errors import GridcoverError

    p = Path(path)
    try:
        if p.suffix == ".npz":
            with np.load(p, allow_pickle=False) as z:
                out: dict[str, Any] = json.loads(str(z["meta"]))
                for key in ("path", "step_kinds", "obstacles_found", "unsensed", "blocked"):
                    out[key] = z[key]
        else:
            with open(p, encoding="utf-8") as f:
                out = json.load(f)
    except (OSError, ValueError, KeyError, EOFError) as e:
        raise GridcoverError(f"{p}: not a gridcover result: {e}") from None
    if not isinstance(out, dict) or out.get("schema") != SCHEMA:
        raise GridcoverError(f"{p}: not a {SCHEMA} result")
    return out
