"""The compiled grid searches the planners share, one module per concern.

* :mod:`~gridcover.planners._search.scratch` — the rules (what is passable, the tie-break),
  the scratch arrays every search reuses, and reading a path off a search's labels;
* :mod:`~gridcover.planners._search.point` — point to point: A* and the plain BFS it equals;
* :mod:`~gridcover.planners._search.nearest` — the nearest cell of a kind (unknown, or not yet
  visited), the goal chosen at compile time;
* :mod:`~gridcover.planners._search.frontier` — the frontier index and the nearest unknown
  cell found through it (TRACC's final sweep).

LSP's constrained inverse distance transform lives beside LSP, in
:mod:`gridcover.planners._cidt`. Every search reads the agent's knowledge array only.
"""
