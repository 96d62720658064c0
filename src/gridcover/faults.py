"""The simulator's sensor fault model: a :class:`~gridcover.mission.Mission` fed by a seeded
faulty sensor over a known grid, as ``cover(grid, ..., faults="miss=0.05, flip=0.01, seed=S")``
runs it.

**The spec.** ``miss=P, flip=P, seed=S`` — each optional, in any order, separated by commas
(spaces allowed): ``miss`` the chance that a reading asked for is missed (``0 <= P < 1``: a
sensor that never reads cannot cover), ``flip`` the chance that a reading taken is wrong
(``0 <= P <= 1``), ``seed`` a whole number (default 0). :func:`parse_faults` gives a
one-line :class:`~gridcover.errors.InvalidParameterError` naming the valid form otherwise.

**What the faulty sensor does.** Each time the mission asks for readings
(:meth:`~gridcover.mission.Mission.to_sense`), each cell asked for is, with two independent
draws of a :class:`random.Random` seeded with ``seed`` (so a seed gives the same run):

* *missed* with probability ``miss``: left out of ``observe()``. The mission asks for it again
  next time, and ``next_move()`` is not called while a reading it needs is missing, so the
  robot never enters a cell not read;
* else *flipped* with probability ``flip``: a free cell read as an obstacle, an obstacle read
  as free. The robot's own cell is never flipped (it stands on it: it is free).

What a flip costs:

* **free read as an obstacle.** The mission's rule is that an obstacle wins (a free reading of
  a known obstacle changes nothing), so the cell stays an obstacle for the mission: the robot
  never enters it, and the cells it alone gives access to may be left unsensed. This costs
  moves (a way round) or coverage; ``stats["faults_false_obstacles"]`` counts those cells.
* **an obstacle read as free** is the dangerous one: the planner believes it can enter. It is
  corrected in one of two ways, whichever comes first:

  - *re-read*: the faulty sensor re-reads such a cell (correctly: a re-read is a second look,
    not a new random reading) when the robot stands, at a later stop, on a cell whose sensor
    footprint holds it — "the next time it is beside it". The obstacle reading contradicts the
    free one: the mission replans (``stats["contradictions"]`` when the planner had sensed it);
  - *failed move*: if the planner sends the robot into it before that, the robot cannot enter
    (the simulator knows the truth) and reports :meth:`~gridcover.mission.Mission.failed`:
    the cell becomes an obstacle, the mission replans, and the path never holds the obstacle.

  A cell corrected neither way by the end (read free, never again beside the robot, never
  tried) stays wrong in the mission's map; ``stats["faults_uncorrected"]`` counts them.

The counters (in the result's ``stats``) add up: ``faults_asked = faults_missed +
faults_delivered``; ``faults_flipped = faults_flipped_free + faults_false_obstacles``;
``faults_flipped_free = faults_reread + faults_failed_moves + faults_uncorrected``.

**Scope.** Motion 4 only (a diagonal move past a misread corner has no clean failure), no end
point, clearance or move budget; :func:`gridcover.cover` refuses those with ``faults=``.
A line-of-sight sensor reads the cells behind a wall it misread as free (the mission asks for
them): the model's one shortcut.
"""

from __future__ import annotations

import random
import re
from dataclasses import dataclass, field, replace
from typing import Any

from gridcover.errors import InvalidParameterError
from gridcover.grid import FREE, OUTSIDE, Cell, Grid
from gridcover.mission import Mission
from gridcover.result import CoverageResult

__all__ = ["FaultModel", "FaultySensor", "parse_faults", "run_faulty"]

FORM = "miss=P, flip=P, seed=S (each optional; 0 <= miss < 1, 0 <= flip <= 1, S a whole number)"

#: The counters a faulty run adds to ``stats``.
COUNTERS = (
    "faults_asked",
    "faults_missed",
    "faults_delivered",
    "faults_flipped",
    "faults_flipped_free",
    "faults_false_obstacles",
    "faults_reread",
    "faults_failed_moves",
    "faults_uncorrected",
)


@dataclass(frozen=True)
class FaultModel:
    """A parsed fault spec (:func:`parse_faults`)."""

    miss: float = 0.0
    flip: float = 0.0
    seed: int = 0

    def __str__(self) -> str:
        return f"miss={self.miss:g}, flip={self.flip:g}, seed={self.seed}"


_ITEM = re.compile(r"\s*(miss|flip|seed)\s*=\s*([^,\s]+)\s*")


def parse_faults(spec: str | FaultModel) -> FaultModel:
    """The :class:`FaultModel` of ``"miss=P, flip=P, seed=S"``; a one-line
    :class:`~gridcover.errors.InvalidParameterError` naming the valid form otherwise."""
    if isinstance(spec, FaultModel):
        return spec
    if not isinstance(spec, str):
        raise InvalidParameterError(f"faults {spec!r}: expected {FORM}")
    values: dict[str, str] = {}
    text = spec.strip()
    for part in text.split(",") if text else []:
        m = _ITEM.fullmatch(part)
        if m is None:
            raise InvalidParameterError(
                f"faults {spec!r}: bad item {part.strip()!r}; expected {FORM}"
            )
        key, value = m.group(1), m.group(2)
        if key in values:
            raise InvalidParameterError(f"faults {spec!r}: {key} given twice; expected {FORM}")
        values[key] = value
    out: dict[str, Any] = {}
    for key in ("miss", "flip"):
        if key in values:
            try:
                p = float(values[key])
            except ValueError:
                p = float("nan")
            top_ok = p < 1.0 if key == "miss" else p <= 1.0
            if not (p >= 0.0 and top_ok):
                raise InvalidParameterError(
                    f"faults {spec!r}: {key}={values[key]} is out of range; expected {FORM}"
                )
            out[key] = p
    if "seed" in values:
        try:
            out["seed"] = int(values["seed"])
        except ValueError:
            raise InvalidParameterError(
                f"faults {spec!r}: seed={values['seed']} is not a whole number; expected {FORM}"
            ) from None
    return FaultModel(**out)


@dataclass
class FaultySensor:
    """A seeded faulty sensor over a known grid (the module docstring), and what it did."""

    truth: Grid
    model: FaultModel
    offsets: list[tuple[int, int]]
    rng: random.Random = field(init=False)
    counts: dict[str, int] = field(init=False)
    #: cell -> the number of the stop (:meth:`stop`) at which it was first delivered
    first_read: dict[Cell, int] = field(init=False, default_factory=dict)
    #: obstacles read as free, not corrected yet: cell -> the stop it was read at
    wrong_free: dict[Cell, int] = field(init=False, default_factory=dict)
    #: free cells read as obstacles
    false_obstacles: set[Cell] = field(init=False, default_factory=set)
    stops: int = field(init=False, default=0)

    def __post_init__(self) -> None:
        self.rng = random.Random(self.model.seed)
        self.counts = dict.fromkeys(COUNTERS, 0)

    def stop(self) -> None:
        """The robot stands on a cell, to sense (the start, an arrival, after a failed move)."""
        self.stops += 1

    def read(self, cells: list[Cell], at: Cell) -> dict[Cell, bool]:
        """The readings of ``cells`` (``True`` = obstacle) from ``at``, with the faults."""
        rng = self.rng
        miss, flip = self.model.miss, self.model.flip
        cells_np = self.truth.cells
        c = self.counts
        out: dict[Cell, bool] = {}
        for cell in cells:
            c["faults_asked"] += 1
            if miss and rng.random() < miss:
                c["faults_missed"] += 1
                continue
            c["faults_delivered"] += 1
            value = bool(cells_np[cell] != FREE)
            if flip and cell != at and rng.random() < flip:
                c["faults_flipped"] += 1
                value = not value
                if value:
                    self.false_obstacles.add(cell)
                else:
                    c["faults_flipped_free"] += 1
                    self.wrong_free[cell] = self.stops
            self.first_read.setdefault(cell, self.stops)
            out[cell] = value
        return out

    def reread(self, at: Cell) -> dict[Cell, bool]:
        """The obstacles read as free, read at an earlier stop, that the footprint at ``at``
        holds: read again (correctly, as obstacles)."""
        if not self.wrong_free:
            return {}
        r, c = at
        near = {(r + dr, c + dc) for dr, dc in self.offsets}
        out = {}
        for cell, when in list(self.wrong_free.items()):
            if when < self.stops and cell in near:
                del self.wrong_free[cell]
                self.counts["faults_reread"] += 1
                out[cell] = True
        return out

    def enter(self, cell: Cell) -> bool:
        """Whether the robot can enter ``cell`` (the truth); a failed move is counted."""
        if self.truth.cells[cell] == FREE:
            return True
        self.wrong_free.pop(cell, None)
        self.counts["faults_failed_moves"] += 1
        return False

    def finish(self) -> dict[str, int]:
        """The counters, the uncorrected ones included."""
        self.counts["faults_uncorrected"] = len(self.wrong_free)
        self.counts["faults_false_obstacles"] = len(self.false_obstacles)
        return dict(self.counts)


def run_faulty(
    grid: Grid,
    start: Cell,
    planner: str,
    params: dict[str, Any],
    sensor: str | None,
    faults: str | FaultModel,
    motion: int = 4,
    max_moves: int | None = None,
) -> tuple[CoverageResult, FaultySensor]:
    """Run ``planner`` as a :class:`~gridcover.mission.Mission` fed by a
    :class:`FaultySensor` over ``grid``: the result over the ground truth (its ``stats``
    with the fault counters and ``faults``, the spec) and the sensor (what it read when).

    ``motion`` is the mission's motion model; ``max_moves`` its move budget (a run stopped by
    it has ``cover()``'s status ``budget_exhausted``)."""
    model = parse_faults(faults)
    outside = grid.cells == OUTSIDE
    m = Mission(
        grid.shape,
        start,
        planner,
        params,
        outside=outside if outside.any() else None,
        sensor=sensor if sensor is not None else "cross",
        motion=motion,
        max_moves=max_moves,
    )
    from gridcover.sensors import parse_sensor

    offs = [(int(a), int(b)) for a, b in parse_sensor(m.sensor).offsets.tolist()]
    fs = FaultySensor(grid, model, offs)
    fs.stop()
    limit = 1000 * (grid.height * grid.width + 10)  # far above any run; a guard, not a rule
    asks = 0
    while not m.done:
        at = m.position
        again = fs.reread(at)
        if again:
            m.observe(again)
        while True:
            cells = m.to_sense()
            if cells:
                m.observe(fs.read(cells, at))
            if not m.missing():
                break
            asks += 1
            if asks > limit:  # pragma: no cover - miss < 1 makes this vanishingly unlikely
                raise InvalidParameterError(f"faults {model}: the sensor never delivered")
        nxt = m.next_move()
        if nxt is None:
            break
        if fs.enter(nxt):
            m.arrived(nxt)
        else:
            m.failed(nxt)
        fs.stop()
    r = m.result(grid=grid)
    if r.status == "budget":  # the mission's name for cover()'s budget_exhausted
        r = replace(r, status="budget_exhausted")
    r.stats.update(fs.finish())
    r.stats["faults"] = str(model)
    return r, fs
