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

from gridcover.planners._local import RULE_BOUSTROPHEDON, local_kernel

__all__ = ["KERNEL"]

#: Boustrophedon rows, linked to the nearest open cell at a critical point.
KERNEL = local_kernel("boustrophedon", RULE_BOUSTROPHEDON)
