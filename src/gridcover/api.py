"""The top-level entry point :func:`cover`: a planner from the registry, run by the engine."""

from __future__ import annotations

from typing import Any

from numpy.typing import ArrayLike

from gridcover.engine import simulate
from gridcover.grid import Cell, Grid, as_grid
from gridcover.planners.registry import get_planner
from gridcover.result import CoverageResult
from gridcover.sim import Progress

__all__ = ["cover", "resolve_ends", "warmup"]


def cover(
    grid: Grid | ArrayLike,
    start: Cell | None = None,
    planner: str = "tracc",
    *,
    budget: int | None = None,
    progress: Progress | None = None,
    robot_radius: float | None = None,
    start_xy: tuple[float, float] | None = None,
    end: Cell | None = None,
    end_xy: tuple[float, float] | None = None,
    sensor: str | None = None,
    motion: int | str | None = None,
    faults: str | None = None,
    **params: Any,
) -> CoverageResult:
    """Cover ``grid`` from ``start`` with ``planner`` and return the result.

    Parameters
    ----------
    grid
        A :class:`~gridcover.grid.Grid`, or a 2-D array read as occupancy (0/False free,
        nonzero obstacle).
    start
        ``(row, col)``; default :meth:`Grid.default_start` (C1 if free, else the free cell
        nearest the top-left in the largest free component).
    planner
        A registry name (``gridcover.planner_names()``).
    budget
        Largest number of moves; a run that reaches it stops with status
        ``"budget_exhausted"``. ``None`` means no limit.
    progress
        ``progress(phase, done, total)``, called about ten times a second from the thread
        that called :func:`cover` while the compiled run goes on in another (``total`` may
        be ``None``). For progress bars; ``None`` (default) runs in the calling thread.
    robot_radius
        Keep the robot's centre this far from every obstacle (centre to centre, as nav2's
        inscribed inflation): metres when the grid has a resolution, cells otherwise. See
        :mod:`gridcover.clearance`. The start and the end must keep it too; the default start
        is then chosen among the cells that do.
    start_xy, end_xy
        The start, or the end point, in world coordinates ``(x, y)`` (ROS map_server's frame,
        :func:`gridcover.grid.world_to_cell`) instead of a cell.
    sensor
        The sensor model (:func:`gridcover.sensors.parse_sensor`): ``cross`` (default, the
        paper's), ``square``, ``square:R``, ``disc:R``, each with an optional ``:los``.
    motion
        The motion model (:mod:`gridcover.motion`): ``4`` (default, the paper's cardinal
        steps) or ``8`` (diagonal steps too, never cutting a corner; planned walks take
        diagonal shortcuts through known free cells).
    end
        An end point (a dock): once the planner is done, the path goes on to it by the
        shortest known-safe path (step kind :data:`~gridcover.trace.STEP_DOCK`).
    faults
        A sensor fault model, ``"miss=P, flip=P, seed=S"`` (:mod:`gridcover.faults`): the
        planner runs as a :class:`~gridcover.mission.Mission` fed by a seeded faulty sensor
        over ``grid`` — readings missed (asked again), flipped (an obstacle read free is
        re-read when the robot is beside it again, or the robot fails to enter it) — and
        ``stats`` counts what happened (``faults_*``, ``contradictions``, ``failed_moves``);
        ``gridcover.verify.fault_cost`` (in the module) says what it cost. Either motion
        and a move budget work (the mission's); an end point or a clearance is refused (a
        mission has neither); ``progress`` is not called. ``None`` (default): the plain
        simulation.
    **params
        The planner's declared parameters (``gridcover planners`` lists them).

    Examples
    --------
    >>> import numpy as np, gridcover
    >>> r = gridcover.cover(np.zeros((11, 11), bool))
    >>> r.metrics["moves"], r.status, r.ids()[-1]
    (70, 'complete', 'C111')
    """
    g = as_grid(grid)
    spec = get_planner(planner)
    values = spec.resolve_params(params)
    sens = spec.check_sensor(sensor)
    mot = spec.check_motion(motion)
    s, e, r = resolve_ends(g, start, start_xy, end, end_xy, robot_radius)
    if faults is not None:
        return _cover_faulty(g, s, e, r, spec.name, values, sens, mot, budget, faults)
    return simulate(
        spec.load(),
        spec.name,
        g,
        s,
        values,
        budget,
        progress,
        clearance=r,
        end=e,
        sensor=sens,
        motion=mot,
    )


def _cover_faulty(
    g: Grid,
    s: Cell,
    e: Cell | None,
    r: float,
    name: str,
    values: dict[str, Any],
    sens: Any,
    mot: int,
    budget: int | None,
    faults: str,
) -> CoverageResult:
    """``cover()`` with a fault model: :func:`gridcover.faults.run_faulty` (no progress
    reports: a mission runs step by step from Python)."""
    from gridcover.errors import InvalidParameterError
    from gridcover.faults import parse_faults, run_faulty

    model = parse_faults(faults)  # a bad spec first: its own one-line error
    for bad, what in ((e is not None, "an end point"), (r > 0, "a robot radius")):
        if bad:  # a Mission has neither: it ends where the planner ends, on the map's cells
            raise InvalidParameterError(f"faults= runs without {what} (a mission has none)")
    result, _ = run_faulty(g, s, name, values, sens.name, model, motion=mot, max_moves=budget)
    return result


def resolve_ends(
    g: Grid,
    start: Cell | None = None,
    start_xy: tuple[float, float] | None = None,
    end: Cell | None = None,
    end_xy: tuple[float, float] | None = None,
    robot_radius: float | None = None,
) -> tuple[Cell, Cell | None, float]:
    """The start cell, the end cell (or ``None``) and the clearance in cells of a run, checked
    as :func:`cover` takes them: one-line :class:`~gridcover.errors.InvalidStartError`
    for a start or end point off the grid, in an obstacle, in the clearance band (naming the
    nearest valid cell) or, for the end, not reachable from the start."""
    from gridcover.errors import InvalidStartError

    if start is not None and start_xy is not None:
        raise InvalidStartError("give a start cell or a start in world coordinates, not both")
    if end is not None and end_xy is not None:
        raise InvalidStartError("give an end cell or an end in world coordinates, not both")
    if start_xy is not None:
        start = _world_cell(g, start_xy, "start")
    if end_xy is not None:
        end = _world_cell(g, end_xy, "end point")
    r = 0.0
    if robot_radius is not None:
        from gridcover.clearance import radius_cells

        r = radius_cells(g, robot_radius)
    if r <= 0:
        s = g.default_start() if start is None else g.check_start(start)
        e = None if end is None else g.check_start(end)
        if e is not None:
            _check_reachable(g.cells == 0, s, e)
        return s, e, r
    from gridcover.clearance import check_cell, cspace, enterable

    ok = enterable(g.cells, r)
    if start is None:
        c_grid = Grid(cspace(g.cells, r), start=g.start if g.start and ok[g.start] else None)
        s0 = c_grid.default_start()
    else:
        s0 = (int(start[0]), int(start[1]))
        g.check_start(s0)
        check_cell(g, s0, r, "start", ok)
    e = None
    if end is not None:
        e = (int(end[0]), int(end[1]))
        g.check_start(e)
        check_cell(g, e, r, "end point", ok)
        _check_reachable(ok, s0, e)
    return s0, e, r


def _world_cell(g: Grid, xy: tuple[float, float], what: str) -> Cell:
    from gridcover.errors import InvalidStartError
    from gridcover.grid import world_to_cell

    try:
        x, y = (float(v) for v in xy)
    except (TypeError, ValueError):
        raise InvalidStartError(f"{what} {xy!r}: expected world coordinates X,Y") from None
    r, c = (int(v) for v in world_to_cell([(x, y)], g)[0])
    if not (0 <= r < g.height and 0 <= c < g.width):
        raise InvalidStartError(
            f"{what} ({x:g}, {y:g}) is off the map: it falls on cell ({r}, {c}) of the "
            f"{g.height}x{g.width} grid"
        )
    return r, c


def _check_reachable(ok: Any, s: Cell, e: Cell) -> None:
    from scipy import ndimage

    from gridcover.errors import InvalidStartError

    lab, _ = ndimage.label(ok)
    if lab[s] != lab[e]:
        raise InvalidStartError(f"end point {e} cannot be reached from the start {s}")


def warmup(
    planners: list[str] | None = None,
    progress: Progress | None = None,
    *,
    sensor: str | None = None,
) -> dict[str, float]:
    """Compile (or load from numba's disk cache) every kernel a run of each of ``planners``
    uses — the planner's, the metrics', the result's JSON writer — so later runs time the
    planning, not the compiler. ``None`` means every registered planner. With a ``sensor``
    other than the cross, also the kernels' variant for sensors with a footprint (one
    variant serves them all: :func:`gridcover.sensors.sense`) and its metrics.

    Returns the seconds each planner took here (about 0.1 s once cached; 5-15 s the first
    time on a machine). ``progress(phase, done, total)`` is called before each planner.
    """
    import io
    import time

    import numpy as np

    from gridcover.planners.registry import planner_names
    from gridcover.sensors import parse_sensor

    names = planner_names() if planners is None else list(planners)
    field = np.zeros((3, 3), np.uint8)
    took: dict[str, float] = {}
    for k, name in enumerate(names):
        if progress is not None:
            progress(f"compiling {name}", k, len(names))
        t0 = time.perf_counter()
        r = cover(field, start=(0, 0), planner=name)
        r.write_json(io.StringIO())
        if sensor is not None and parse_sensor(sensor).kind != "cross":
            cover(field, start=(0, 0), planner=name, sensor=sensor)
        took[name] = time.perf_counter() - t0
    if progress is not None:
        progress("compiled", len(names), len(names))
    return took
