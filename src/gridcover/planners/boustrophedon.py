"""Boustrophedon coverage with critical-point backtracking, online.

After: E. U. Acar and H. Choset (2002), *Sensor-based coverage of unknown environments:
incremental construction of Morse decompositions*, Int. J. Robotics Research 21:345-366;
and E. Garcia and P. Gonzalez de Santos (2004), *Mobile-robot navigation with complete
coverage of unstructured environments*, Robotics and Autonomous Systems 46:195-204 — the
"complete coverage algorithm with critical points" the TRACC paper measures itself against.

Capabilities: online (senses as it goes), sensor = the cardinal cross, goal = *visit* every
reachable free cell (which also senses every sensable cell), complete.

The agent sweeps back and forth along rows: it keeps going in its row direction while the
next cell is free and not yet visited; when it cannot, it steps to the row below (else the
row above) if that cell is free and unvisited, and reverses. When neither works it is at a
*critical point* — the end of a cell of the decomposition — and it travels by the shortest
path through known-free cells to the nearest free cell not yet visited (an "open" cell),
and resumes there.

On the empty 11x11 region from C1 it takes 120 moves (11 rows of 10 moves and 10 steps
down), against TRACC's 70: the paper's "1.71 times faster".

Deviations from the papers
--------------------------
* The papers decompose the free space into cells bounded by critical points of a Morse
  function (slices along a sweep line) and cover cell by cell, planning the order of cells
  on a Reeb graph. Here the decomposition is implicit: a critical point is wherever the
  row-by-row motion gets stuck, and the next cell is the nearest open cell by path length —
  the greedy order that their online variants fall back to. On grids the covered set is the
  same; the order, and so the moves, can differ from a planner that reasons on the graph.
* Tie-breaks: rows are swept starting eastwards; the vertical step prefers down, then up;
  the nearest open cell is the smallest id among equally near ones, reached by the
  lexicographically smallest shortest path (the same rule as TRACC's searches).
* Lanes are every row: the sensor footprint's side cells are not used to skip rows (that
  is what TRACC does and this planner, by design, does not).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit
from gridcover.planners._search import nearest_unvisited_path, new_scratch
from gridcover.sensors import sense_cross
from gridcover.sim import (
    RUN_BUDGET,
    RUN_ILLEGAL,
    RUN_OK,
    STEP_DETOUR,
    STEP_FLOW,
    STEP_START,
    Progress,
    RawTrace,
    enter,
    grow_trace,
    new_trace,
    run_kernel,
)

__all__ = ["run"]

_FREE = K.FREE


@jit
def _open(know: NDArray[np.uint8], visited: NDArray[np.uint8], i: int) -> bool:
    return bool(know[i] == _FREE and visited[i] == 0)


@jit
def _kernel(
    truth: NDArray[np.uint8], h: int, w: int, start: int, budget: int, st: NDArray[np.int64]
) -> tuple[NDArray[np.int32], NDArray[np.uint8], int, int, NDArray[np.int64]]:
    n_cells = h * w
    know = np.zeros(n_cells, np.uint8)
    visited = np.zeros(n_cells, np.uint8)
    lab, queue, ctr = new_scratch(n_cells)
    path, kinds = new_trace(n_cells + 16)
    path[0] = start
    kinds[0] = STEP_START
    n = 1
    cur = start
    visited[cur] = 1
    sense_cross(truth, know, h, w, cur)
    east = True
    status = RUN_OK
    while status == RUN_OK:
        st[0] = n
        r = cur // w
        c = cur - r * w
        nxt = -1
        if east and c < w - 1 and _open(know, visited, cur + 1):
            nxt = cur + 1
        elif not east and c > 0 and _open(know, visited, cur - 1):
            nxt = cur - 1
        elif r < h - 1 and _open(know, visited, cur + w):
            nxt = cur + w
            east = not east
        elif r > 0 and _open(know, visited, cur - w):
            nxt = cur - w
            east = not east
        if nxt >= 0:
            m = 1
            queue[0] = nxt
            kind = STEP_FLOW
        else:  # a critical point: travel to the nearest open cell
            goal, m = nearest_unvisited_path(know, visited, h, w, cur, lab, queue, ctr)
            if goal < 0:
                break
            kind = STEP_DETOUR
        if n + m > path.shape[0]:
            path, kinds = grow_trace(path, kinds, n, n + m)
        for q in range(m):
            if budget >= 0 and n - 1 >= budget:
                status = RUN_BUDGET
                break
            n2 = enter(know, w, path, kinds, n, queue[q], kind)
            if n2 < 0:
                status = RUN_ILLEGAL
                break
            n = n2
            cur = queue[q]
            visited[cur] = 1
            sense_cross(truth, know, h, w, cur)
    st[0] = n
    return path, kinds, n, status, ctr


def run(
    truth: NDArray[np.uint8],
    h: int,
    w: int,
    start: int,
    params: dict[str, Any],
    budget: int,
    progress: Progress | None = None,
) -> RawTrace:
    """Run the boustrophedon planner; ``truth`` is only handed to the simulator's sensor."""
    st = np.zeros(2, np.int64)
    free_guess = h * w

    def report() -> None:
        if progress is not None:
            progress("boustrophedon", int(st[0]), free_guess)

    path, kinds, n, status, ctr = run_kernel(
        _kernel, (truth, h, w, start, budget, st), report if progress else None
    )
    return RawTrace(path[:n], kinds[:n], status, {"searches": int(ctr[1])})
