"""Metrics of a coverage run, computed from the path and the ground truth.

All of them are computed in one compiled pass or two, with at most a byte of scratch per
cell, so they scale with the grid like the run itself.

* ``moves`` — steps taken (path cells − 1).
* ``turns`` — changes of heading between consecutive moves (a U-turn counts once).
* ``visited`` — distinct cells entered; ``revisits`` = path cells − visited.
* ``sensed`` — cells inside the area (not *outside*) in the sensor footprint of the path.
* ``sensable`` — cells inside the area in the footprint of the start's 4-connected free
  component: everything an agent could sense from where it can go.
* ``coverage`` — sensed ∩ sensable ÷ sensable.
* ``flow_redundancy`` — the paper's Rr: the share of sensed cells lying in the footprint of
  two or more *lanes*, a lane being a maximal run of two or more path cells moving
  horizontally in one direction. See ``docs/metrics.md`` for why this reading of
  Rr = Uc/Cc gives the paper's 45.45 %.
* ``seconds`` — wall time of the planner's run (not of metrics or output).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from gridcover.grid import OUTSIDE

__all__ = ["compute_metrics", "footprint_mask", "sensable_mask"]

_OUTSIDE = OUTSIDE


@njit(cache=True)
def _footprint(path: NDArray[np.int32], h: int, w: int, mask: NDArray[np.uint8]) -> None:
    for q in range(path.shape[0]):
        i = path[q]
        r = i // w
        c = i - r * w
        mask[i] = 1
        if r > 0:
            mask[i - w] = 1
        if c > 0:
            mask[i - 1] = 1
        if c < w - 1:
            mask[i + 1] = 1
        if r < h - 1:
            mask[i + w] = 1


@njit(cache=True)
def _bump(cnt: NDArray[np.uint8], i: int) -> None:
    if cnt[i] < 2:
        cnt[i] += 1


@njit(cache=True)
def _path_stats(
    path: NDArray[np.int32], h: int, w: int, truth: NDArray[np.uint8], comp: NDArray[np.uint8]
) -> tuple[int, int, int, int, int, int]:
    """``(turns, visited, sensed, sensed_in_sensable, redundant, sensable)``."""
    n = path.shape[0]
    n_cells = h * w
    scratch = np.zeros(n_cells, np.uint8)
    # visited
    visited = 0
    for q in range(n):
        if scratch[path[q]] == 0:
            scratch[path[q]] = 1
            visited += 1
    # turns
    turns = 0
    for q in range(2, n):
        if path[q] - path[q - 1] != path[q - 1] - path[q - 2]:
            turns += 1
    # lanes: maximal runs of horizontal moves in one direction (>= 2 cells)
    scratch[:] = 0
    q = 0
    while q < n - 1:
        d = path[q + 1] - path[q]
        if d != 1 and d != -1:
            q += 1
            continue
        e = q + 1
        while e < n - 1 and path[e + 1] - path[e] == d:
            e += 1
        lo = min(path[q], path[e])
        hi = max(path[q], path[e])
        r = lo // w
        c_lo = lo - r * w
        c_hi = hi - r * w
        for i in range(lo, hi + 1):
            _bump(scratch, i)
            if r > 0:
                _bump(scratch, i - w)
            if r < h - 1:
                _bump(scratch, i + w)
        if c_lo > 0:
            _bump(scratch, lo - 1)
        if c_hi < w - 1:
            _bump(scratch, hi + 1)
        q = e
    redundant = 0
    for i in range(n_cells):
        if scratch[i] >= 2 and truth[i] != _OUTSIDE:
            redundant += 1
    # sensed, and sensed within the sensable set
    scratch[:] = 0
    _footprint(path, h, w, scratch)
    sensed = 0
    covered = 0
    sensable = 0
    for i in range(n_cells):
        if truth[i] == _OUTSIDE:
            continue
        if scratch[i]:
            sensed += 1
        # sensable: in the footprint of the start's free component
        r = i // w
        c = i - r * w
        s = comp[i] == 1
        if not s and r > 0 and comp[i - w] == 1:
            s = True
        if not s and c > 0 and comp[i - 1] == 1:
            s = True
        if not s and c < w - 1 and comp[i + 1] == 1:
            s = True
        if not s and r < h - 1 and comp[i + w] == 1:
            s = True
        if s:
            sensable += 1
            if scratch[i]:
                covered += 1
    return turns, visited, sensed, covered, redundant, sensable


@njit(cache=True)
def _component(truth: NDArray[np.uint8], h: int, w: int, start: int) -> NDArray[np.uint8]:
    """1 on the 4-connected free component of ``start`` (truth code 0 = free)."""
    comp = np.zeros(h * w, np.uint8)
    if truth[start] != 0:
        return comp
    queue = np.empty(h * w, np.int32)
    queue[0] = start
    comp[start] = 1
    head = 0
    tail = 1
    while head < tail:
        i = queue[head]
        head += 1
        r = i // w
        c = i - r * w
        if r > 0 and comp[i - w] == 0 and truth[i - w] == 0:
            comp[i - w] = 1
            queue[tail] = i - w
            tail += 1
        if c > 0 and comp[i - 1] == 0 and truth[i - 1] == 0:
            comp[i - 1] = 1
            queue[tail] = i - 1
            tail += 1
        if c < w - 1 and comp[i + 1] == 0 and truth[i + 1] == 0:
            comp[i + 1] = 1
            queue[tail] = i + 1
            tail += 1
        if r < h - 1 and comp[i + w] == 0 and truth[i + w] == 0:
            comp[i + w] = 1
            queue[tail] = i + w
            tail += 1
    return comp


def footprint_mask(flat_path: NDArray[np.int32], shape: tuple[int, int]) -> NDArray[np.bool_]:
    """Boolean ``shape`` mask of the cells sensed from ``flat_path`` (cross sensor)."""
    h, w = shape
    m = np.zeros(h * w, np.uint8)
    _footprint(np.ascontiguousarray(flat_path, dtype=np.int32), h, w, m)
    return m.reshape(h, w).view(np.bool_)


def sensable_mask(truth: NDArray[np.uint8], start: tuple[int, int]) -> NDArray[np.bool_]:
    """Cells inside the area in the footprint of ``start``'s free component."""
    h, w = truth.shape
    flat = np.ascontiguousarray(truth).reshape(-1)
    comp = _component(flat, h, w, start[0] * w + start[1])
    fp = footprint_mask(np.flatnonzero(comp).astype(np.int32), (h, w))
    out: NDArray[np.bool_] = fp & (truth != OUTSIDE)
    return out


def compute_metrics(
    truth: NDArray[np.uint8], start: tuple[int, int], flat_path: NDArray[np.int32], seconds: float
) -> dict[str, Any]:
    """The metrics dict of a run (see the module docstring for each key)."""
    h, w = truth.shape
    flat_truth = np.ascontiguousarray(truth).reshape(-1)
    path = np.ascontiguousarray(flat_path, dtype=np.int32)
    comp = _component(flat_truth, h, w, start[0] * w + start[1])
    turns, visited, sensed, covered, redundant, sensable = _path_stats(path, h, w, flat_truth, comp)
    n = int(path.shape[0])
    free_in_comp = int(np.count_nonzero(comp))
    return {
        "moves": n - 1,
        "turns": int(turns),
        "visited": int(visited),
        "revisits": n - int(visited),
        "sensed": int(sensed),
        "sensable": int(sensable),
        "coverage": covered / sensable if sensable else 1.0,
        "visit_coverage": visited / free_in_comp if free_in_comp else 1.0,
        "flow_redundancy": redundant / sensed if sensed else 0.0,
        "seconds": float(seconds),
    }
