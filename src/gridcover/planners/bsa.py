"""BSA — the Backtracking Spiral Algorithm, online.

E. González, M. Alarcón, P. Aristizábal and C. Parra (2003), *BSA: a coverage algorithm*,
IROS 2003: 1679-1684; E. González, O. Álvarez, Y. Díaz, C. Parra and C. Bustacara (2005),
*BSA: a complete coverage algorithm*, ICRA 2005: 2040-2044.

Capabilities: online, sensor = the cardinal cross, goal = *visit* every reachable free
cell, complete.

The robot covers the area in spiral paths. It keeps a *reference lateral side* — here the
left — against obstacles or covered cells: at each step it turns left if the cell there is
free and not covered, else goes ahead, else turns right. When no free uncovered cell is
around it, the spiral ends; every covered cell with a free uncovered neighbour is a
*backtracking point*, and the robot travels by the shortest path over known-free cells to
the nearest one's uncovered neighbour and starts a new spiral there.

Deviations from the papers
--------------------------
* The papers' robot covers a cell of its own size and senses obstacles around it with range
  sensors; here it is the grid's one-cell agent with the cardinal-cross sensor, like every
  planner in gridcover.
* Backtracking: the papers keep a list of backtracking points and pick the closest. Here the
  closest is found by a search over known-free cells for the nearest uncovered free cell —
  the same cell the list would give, since a backtracking point's uncovered neighbour is
  exactly such a cell — with ties to the smallest id and the lexicographically smallest
  shortest path (the rule all gridcover planners share). The new spiral heads along the
  trip's last move.
* The first spiral starts heading east (the grid's +column direction), left reference.
"""

from __future__ import annotations

from gridcover.planners._local import RULE_SPIRAL_LEFT, local_kernel

__all__ = ["KERNEL"]

#: BSA: the left-reference spiral, linked to the nearest open cell.
KERNEL = local_kernel("bsa", RULE_SPIRAL_LEFT)
