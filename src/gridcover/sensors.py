"""Sensor footprints, and the compiled sensing step of the simulator.

The only sensor so far is the paper's: on entering a cell the agent senses that cell and its
four cardinal neighbours (front, back, left, right). :func:`sense_cross` is the one place in
the package where a run's ground truth is read; planners hand the truth array to it without
reading it themselves (a test in ``tests/test_architecture.py`` checks this).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit

__all__ = ["CROSS_OFFSETS", "sense_cross"]

#: ``(drow, dcol)`` offsets of the cardinal-cross footprint, the cell itself first.
CROSS_OFFSETS: tuple[tuple[int, int], ...] = ((0, 0), (-1, 0), (0, -1), (0, 1), (1, 0))

_K_UNKNOWN = K.UNKNOWN
_K_FREE = K.FREE


@jit
def _sense_one(truth: NDArray[np.uint8], know: NDArray[np.uint8], i: int) -> int:
    if know[i] == _K_UNKNOWN:
        t = truth[i]
        know[i] = _K_FREE + t  # FREE=0 -> 1, OBSTACLE=1 -> 2, OUTSIDE=2 -> 3
        return 1 if t != 0 else 0
    return 0


@jit
def sense_cross(truth: NDArray[np.uint8], know: NDArray[np.uint8], h: int, w: int, i: int) -> int:
    """Sense cell ``i`` (flat index) and its in-bounds cardinal neighbours.

    Writes the newly sensed cells into ``know`` and returns how many of them are unsafe
    (obstacle or outside), so a planner knows when to replan.
    """
    r = i // w
    c = i - r * w
    new_unsafe = _sense_one(truth, know, i)
    if r > 0:
        new_unsafe += _sense_one(truth, know, i - w)
    if c > 0:
        new_unsafe += _sense_one(truth, know, i - 1)
    if c < w - 1:
        new_unsafe += _sense_one(truth, know, i + 1)
    if r < h - 1:
        new_unsafe += _sense_one(truth, know, i + w)
    return new_unsafe
