"""One planner run on one grid: make sure its kernel is compiled, drive it, build the result.

The layer between the registry's front door (:func:`gridcover.cover`, which looks the planner
up by name and checks its parameters) and the simulator (:func:`gridcover.sim.drive`). It
knows kernels, not the registry, so the planner contract (:mod:`gridcover.planners.check`)
can run planners through it too.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from gridcover.grid import FREE, OBSTACLE, OUTSIDE, Cell, Grid
from gridcover.result import CoverageResult, build_result
from gridcover.sensors import parse_sensor
from gridcover.sim import Agent, Kernel, Progress, drive, grow, new_agent

__all__ = ["simulate", "warm"]

_WARMED: set[str] = set()


def warm(name: str, kernel: Kernel, params: dict[str, Any], footprint: bool = False) -> None:
    """Compile (or load from the disk cache) ``kernel`` on a 1x1 field, once per process and
    ``name``, so that the ``seconds`` metric times the run and not the compiler. With
    ``footprint``, the kernel's variant for sensors other than the cross (a writable truth:
    :func:`gridcover.sensors.sense`)."""
    key = name + (" <footprint>" if footprint else "")
    if key in _WARMED:
        return
    if kernel.warm is not None and not footprint:  # may compile on both cores
        from gridcover.metrics import precompile

        kernel.warm(precompile)
    truth = np.zeros(1, np.uint8)
    if not footprint:
        truth.setflags(write=False)  # as a Grid's cells are: numba types read-only arrays apart
    drive(kernel, truth, 1, 1, 0, params, -1, sensor="square" if footprint else None)
    grow(new_agent(1, 1, -1, 16))  # the trace's growth too, which a 1x1 run never needs
    _WARMED.add(key)


def simulate(
    kernel: Kernel,
    name: str,
    grid: Grid,
    start: Cell,
    params: dict[str, Any],
    budget: int | None = None,
    progress: Progress | None = None,
    *,
    on_pause: Callable[[Agent], bool] | None = None,
    clearance: float = 0.0,
    end: Cell | None = None,
    sensor: Any = None,
    motion: int = 4,
) -> CoverageResult:
    """Run ``kernel`` (the planner called ``name``, with its resolved ``params``) on ``grid``
    from ``start`` and build the result.

    The planner gets the truth only as an opaque argument for the simulator's sensor.
    ``on_pause(agent) -> bool``, if given, is called before every move (see
    :func:`gridcover.sim.drive`); a run it stops raises, as it has no result yet.
    ``clearance`` (cells, :mod:`gridcover.clearance`): the robot's centre keeps this far from
    every obstacle. ``end``: once the planner is done, the agent goes on to this cell by the
    shortest known-safe path (:mod:`gridcover.planners._dock`). ``sensor``: a
    :class:`~gridcover.sensors.Sensor` or its spec (``None``: the cross). ``motion``: 4 or 8
    (:mod:`gridcover.motion`).
    """
    h, w = grid.shape
    sens = parse_sensor(sensor).capped(h, w)
    passable = None
    if clearance > 0:  # the run senses configuration space: band cells read as obstacles
        from gridcover.clearance import cspace

        cells = cspace(grid.cells, clearance, OUTSIDE if sens.los else OBSTACLE)
        passable = cells == FREE
        cells.setflags(write=False)
    else:
        cells = grid.cells
    wide = sens.kind != "cross"
    truth = np.ascontiguousarray(cells).reshape(-1)
    if wide:  # a writable truth: the kernels' variant that senses with the footprint
        truth = truth.copy()
    lim = -1 if budget is None else int(budget)
    warm(name, kernel, params, wide)
    then = []
    if wide:  # what the wider sensor can still see, whatever the planner
        from gridcover.planners._footsweep import KERNEL as FOOTSWEEP

        warm("<footprint sweep>", FOOTSWEEP, {}, wide)
        then.append((FOOTSWEEP, 0))
    if end is not None:
        from gridcover.planners._dock import KERNEL as DOCK

        warm("<dock>", DOCK, {}, wide)
        then.append((DOCK, end[0] * w + end[1]))
    # what a planner may know of its sensor: how many rows (and columns) it reaches
    run_params = params | {"_reach": int(np.abs(sens.offsets).max(initial=1))}
    t0 = time.perf_counter()
    s = start[0] * w + start[1]
    raw = drive(
        kernel,
        truth,
        h,
        w,
        s,
        run_params,
        lim,
        progress,
        on_pause=on_pause,
        then=then,
        sensor=sens,
        motion=motion,
    )
    seconds = time.perf_counter() - t0
    if progress is not None:
        progress("metrics", 0, None)
    return build_result(
        grid,
        start,
        name,
        params,
        raw,
        seconds,
        passable=passable,
        clearance=clearance,
        end=end,
        sensor=sens,
        motion=motion,
    )
