"""What the agent knows about each cell: the codes of the knowledge array.

The knowledge array is a flat ``uint8`` array with one entry per cell (``row * W + col``),
owned by a run. Only the simulator's sensor (:mod:`gridcover.sensors`) turns an
:data:`UNKNOWN` cell into a sensed one; planners read it and may mark unknown cells
:data:`UNREACHABLE` once a search has proved them so.
"""

from __future__ import annotations

__all__ = ["FREE", "OBSTACLE", "OUTSIDE", "UNKNOWN", "UNREACHABLE"]

UNKNOWN: int = 0
"""Not sensed yet (the paper's *unchecked* cell)."""
FREE: int = 1
"""Sensed, safe to enter."""
OBSTACLE: int = 2
"""Sensed, an obstacle (the paper's *unsafe* cell)."""
OUTSIDE: int = 3
"""Sensed, outside the area: never entered, not counted."""
UNREACHABLE: int = 4
"""Not sensed, and proved unreachable from the agent through cells not known unsafe.

Passable cells only ever become unsafe, never the reverse, so this mark is permanent.
"""
