"""The top-level entry point :func:`cover`: a planner from the registry, run by the simulator."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from gridcover.grid import Cell, Grid, as_grid
from gridcover.planners import PlannerSpec, get_planner
from gridcover.result import CoverageResult, build_result
from gridcover.sim import Kernel, Progress, drive

__all__ = ["cover"]


def cover(
    grid: Grid | ArrayLike,
    start: Cell | None = None,
    planner: str = "tracc",
    *,
    budget: int | None = None,
    progress: Progress | None = None,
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
    s = g.default_start() if start is None else g.check_start(start)
    return simulate(g, s, planner, params, budget, progress)


def simulate(
    grid: Grid,
    start: Cell,
    planner: str,
    params: dict[str, Any],
    budget: int | None = None,
    progress: Progress | None = None,
) -> CoverageResult:
    """Run ``planner`` on ``grid`` from ``start`` (checked) and build its result.

    The planner gets the truth only as an opaque argument for the simulator's sensor (or, if
    it declares itself offline, as a map it may read).
    """
    spec = get_planner(planner)
    values = spec.resolve_params(params)
    truth = np.ascontiguousarray(grid.cells).reshape(-1)
    h, w = grid.shape
    lim = -1 if budget is None else int(budget)
    kernel = spec.load()
    _warm(spec, kernel, values)
    t0 = time.perf_counter()
    raw = drive(kernel, truth, h, w, start[0] * w + start[1], values, lim, progress)
    seconds = time.perf_counter() - t0
    if progress is not None:
        progress("metrics", 0, None)
    return build_result(grid, start, spec.name, values, raw, seconds)


_WARMED: set[str] = set()


def _warm(spec: PlannerSpec, kernel: Kernel, params: dict[str, Any]) -> None:
    """Compile (or load from the disk cache) the kernel on a 1x1 field, once per process,
    so that the ``seconds`` metric times the run and not the compiler."""
    if spec.name in _WARMED:
        return
    if kernel.warm is not None:  # a planner may compile on both cores when nothing is cached
        from gridcover.metrics import precompile

        kernel.warm(precompile)
    truth = np.zeros(1, np.uint8)
    truth.setflags(write=False)  # as a Grid's cells are: numba types read-only arrays apart
    drive(kernel, truth, 1, 1, 0, params, -1)
    _WARMED.add(spec.name)
