"""The simulator: runs a planner against a ground truth and records the trace.

Two layers:

* compiled primitives used inside planner kernels — :func:`enter` (the only way an agent
  moves: it checks the step is to a 4-neighbour already sensed free, records it, and
  senses on arrival) and the growable trace buffers;
* :func:`simulate`, the Python driver that prepares the arrays, calls the planner's kernel
  and turns its raw trace into a :class:`~gridcover.result.CoverageResult`.

The whole run stays inside compiled code: no Python object per cell or per step.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover.grid import Cell, Grid

__all__ = [
    "RUN_BUDGET",
    "RUN_ILLEGAL",
    "RUN_OK",
    "STEP_DETOUR",
    "STEP_FLOW",
    "STEP_START",
    "STEP_SWEEP",
    "RawTrace",
    "enter",
    "new_trace",
    "simulate",
]

#: Kinds of step recorded with each path cell (``CoverageResult.step_kinds``).
STEP_START = 0  #: the start cell
STEP_FLOW = 1  #: a move along the flow path, from one flow cell to the next
STEP_DETOUR = 2  #: a move of a diverted path (around an obstacle, or to a flow cell)
STEP_SWEEP = 3  #: a move of the final sweep to unchecked cells

#: Raw status codes a kernel returns.
RUN_OK = 0
RUN_BUDGET = 1
RUN_ILLEGAL = 2

_K_FREE = K.FREE


@njit(cache=True)
def new_trace(capacity: int) -> tuple[NDArray[np.int32], NDArray[np.uint8]]:
    """Empty path and step-kind buffers of ``capacity`` (at least 16)."""
    cap = max(16, capacity)
    return np.empty(cap, np.int32), np.empty(cap, np.uint8)


@njit(cache=True)
def _grow(
    path: NDArray[np.int32], kinds: NDArray[np.uint8], n: int
) -> tuple[NDArray[np.int32], NDArray[np.uint8]]:
    cap = 2 * path.shape[0]
    p2 = np.empty(cap, np.int32)
    k2 = np.empty(cap, np.uint8)
    p2[:n] = path[:n]
    k2[:n] = kinds[:n]
    return p2, k2


@njit(cache=True, inline="always")
def enter(
    know: NDArray[np.uint8],
    w: int,
    path: NDArray[np.int32],
    kinds: NDArray[np.uint8],
    n: int,
    nxt: int,
    kind: int,
) -> tuple[NDArray[np.int32], NDArray[np.uint8], int]:
    """Move the agent from ``path[n-1]`` into cell ``nxt`` and record the step.

    Returns the (possibly grown) buffers and the new length, or length ``-1`` if the move is
    illegal: not to a 4-neighbour, or into a cell not sensed free. The caller senses next.
    """
    cur = path[n - 1]
    d = nxt - cur
    if not (d == w or d == -w or (d == 1 and nxt % w != 0) or (d == -1 and cur % w != 0)):
        return path, kinds, -1
    if know[nxt] != _K_FREE:
        return path, kinds, -1
    if n == path.shape[0]:
        path, kinds = _grow(path, kinds, n)
    path[n] = nxt
    kinds[n] = kind
    return path, kinds, n + 1


class RawTrace:
    """What a planner kernel hands back: flat path, step kinds, raw status, and extras."""

    __slots__ = ("extras", "kinds", "path", "status")

    def __init__(
        self,
        path: NDArray[np.int32],
        kinds: NDArray[np.uint8],
        status: int,
        extras: dict[str, Any] | None = None,
    ) -> None:
        self.path = path
        self.kinds = kinds
        self.status = status
        self.extras = extras or {}


def simulate(
    grid: Grid,
    start: Cell,
    planner: str,
    params: dict[str, Any],
    budget: int | None = None,
) -> Any:
    """Run ``planner`` on ``grid`` from ``start``; return a :class:`CoverageResult`.

    The planner gets the truth only as an opaque argument for the simulator's sensor (or, if
    it declares itself offline, as a map it may read).
    """
    from gridcover.planners import get_planner
    from gridcover.result import build_result

    spec = get_planner(planner)
    values = spec.resolve_params(params)
    truth = np.ascontiguousarray(grid.cells).reshape(-1)
    h, w = grid.shape
    lim = -1 if budget is None else int(budget)
    t0 = time.perf_counter()
    raw: RawTrace = spec.load()(truth, h, w, start[0] * w + start[1], values, lim)
    seconds = time.perf_counter() - t0
    return build_result(grid, start, spec, values, raw, seconds)
