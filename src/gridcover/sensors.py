"""Sensor footprints, and the compiled sensing step of the simulator.

The only sensor so far is the paper's: on entering a cell the agent senses that cell and its
four cardinal neighbours (front, back, left, right). :func:`sense_cross` is the one place in
the package where a run's ground truth is read, and only the simulator's step
(:mod:`gridcover.sim`) calls it; planners hand the truth array on without reading it (a test
in ``tests/test_architecture.py`` checks both).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gridcover import knowledge as K
from gridcover._jit import jit_noalloc

__all__ = ["CROSS_OFFSETS", "sense_cross"]

#: ``(drow, dcol)`` offsets of the cardinal-cross footprint, the cell itself first.
CROSS_OFFSETS: tuple[tuple[int, int], ...] = ((0, 0), (-1, 0), (0, -1), (0, 1), (1, 0))

_UNKNOWN = K.UNKNOWN
_FREE = K.FREE


@jit_noalloc
def _sense_one(truth: NDArray[np.uint8], know: NDArray[np.uint8], i: int) -> int:
    if know[i] == _UNKNOWN:
        t = truth[i]
        know[i] = t  # the knowledge array uses the truth's own codes (gridcover.knowledge)
        return 1 if t != _FREE else 0
    return 0


@jit_noalloc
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
