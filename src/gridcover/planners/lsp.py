"""LSP — Linked Spiral Paths, online.

Y.-H. Choi, T.-K. Lee, S.-H. Baek and S.-Y. Oh (2009), *Online complete coverage path
planning for mobile robots based on linked spiral paths using constrained inverse distance
transform*, IEEE/RSJ IROS 2009: 5788-5793.

Capabilities: online, sensor = the cardinal cross, goal = *visit* every reachable free
cell, complete.

The robot covers the area with spiral paths: it keeps covered cells or obstacles on its
reference side (the left) — turn left if that cell is free and uncovered, else ahead, else
right. When a spiral ends (no free uncovered neighbour) the next spiral's start is chosen
by a *constrained inverse distance transform* (CIDT): a distance transform grown from the
robot (not from a goal — hence *inverse*) through the covered region only (the constraint),
over which every uncovered free cell reached is valued by its distance plus ``enclosure``
steps per open side (a free or unknown, uncovered 4-neighbour). The cell of smallest value
is the next start, reached by the shortest path over covered cells; the new spiral heads
along the trip's last move. So an uncovered pocket or dead end next to the covered region
is taken before a slightly nearer cell in open space: a spiral started in open space would
cut such pockets off and leave them as *isolated uncovered regions*, each needing a long
trip back later — what the paper's linking is designed to avoid. With ``enclosure = 0`` the
link is BSA's nearest backtracking point.

What was read and what was inferred
-----------------------------------
The paper's full text was not available; its title and abstract name the parts: spiral
paths, linked by a constrained inverse distance transform that selects the next start so
that no isolated uncovered regions are left. The spiral rule (the left-reference spiral of
BSA, which the paper compares against) and the exact form of the CIDT value above are this
implementation's reading of that, not the paper's equations.

Deviations from the paper
-------------------------
* The paper's robot covers a cell of its own size with range sensors; here it is the
  grid's one-cell agent with the cardinal-cross sensor.
* The CIDT value ``d + enclosure * open`` (``--param enclosure``, default 2) is inferred, see
  above. Ties: the smaller distance, then the smallest id; the trip is the lexicographically
  smallest shortest path over covered cells (the rule all gridcover planners share).
* The first spiral starts heading east (the grid's +column direction), left reference; a
  linked spiral starts along the link's last move.
* The spiral and the trips share the compiled kernel of ``boustrophedon`` and ``bsa``
  (``planners/_local.py``, link :data:`~gridcover.planners._local.LINK_CIDT`).
"""

from __future__ import annotations

from gridcover.planners._local import LINK_CIDT, RULE_SPIRAL_LEFT, local_kernel

__all__ = ["KERNEL"]

#: LSP: the left-reference spiral, linked by the constrained inverse distance transform.
KERNEL = local_kernel("lsp", RULE_SPIRAL_LEFT, LINK_CIDT, lambda p: (int(p.get("enclosure", 2)), 0))
