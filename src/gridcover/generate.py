"""Seeded generators of test fields: open, random obstacles, mazes, rooms, tunnels, pockets.

Every generator takes its size and a ``seed`` and returns a :class:`~gridcover.grid.Grid`
whose cell (0, 0) is free (the paper's start C1). They are fast enough for 10⁸-cell fields.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gridcover._jit import jit
from gridcover.errors import InvalidParameterError
from gridcover.grid import FREE, OBSTACLE, Grid

__all__ = ["GENERATORS", "maze", "open_field", "pockets", "random_field", "rooms", "tunnels"]


def open_field(h: int, w: int, seed: int = 0) -> Grid:
    """An obstacle-free ``h`` x ``w`` field (``seed`` is ignored)."""
    return Grid(np.zeros((h, w), np.uint8), start=(0, 0), name=f"open-{h}x{w}")


def random_field(h: int, w: int, seed: int = 0, density: float = 0.2) -> Grid:
    """Each cell an obstacle with probability ``density`` (numpy's default_rng(seed))."""
    if not 0.0 <= density < 1.0:
        raise InvalidParameterError(f"density {density} must lie in [0, 1)")
    rng = np.random.default_rng(seed)
    cells = np.empty((h, w), np.uint8)
    step = max(1, (1 << 22) // max(1, w))  # in row blocks: the same numbers as one call,
    for r in range(0, h, step):  # without a float64 temporary of the whole field
        cells[r : r + step] = rng.random((min(step, h - r), w)) < density
    cells[0, 0] = FREE
    return Grid(cells, start=(0, 0), name=f"random-{h}x{w}-d{density:g}-s{seed}")


@jit
def _carve(cells: NDArray[np.uint8], hh: int, ww: int, order: NDArray[np.int64]) -> None:
    """Randomised depth-first maze on an ``hh`` x ``ww`` lattice of rooms (cells 2r+1, 2c+1)."""
    seen = np.zeros(hh * ww, np.uint8)
    stack = np.empty(hh * ww, np.int64)
    top = 1
    stack[0] = 0
    seen[0] = 1
    cells[1, 1] = 0
    k = 0
    while top > 0:
        cur = stack[top - 1]
        r = cur // ww
        c = cur - r * ww
        # try the four directions starting from a random one
        start = order[k % order.shape[0]]
        k += 1
        moved = False
        for t in range(4):
            d = (start + t) % 4
            nr = r + (d == 1) - (d == 3)
            nc = c + (d == 0) - (d == 2)
            if 0 <= nr < hh and 0 <= nc < ww and seen[nr * ww + nc] == 0:
                seen[nr * ww + nc] = 1
                cells[2 * nr + 1, 2 * nc + 1] = 0
                cells[r + nr + 1, c + nc + 1] = 0
                stack[top] = nr * ww + nc
                top += 1
                moved = True
                break
        if not moved:
            top -= 1


def maze(h: int, w: int, seed: int = 0) -> Grid:
    """A perfect maze of one-cell corridors (randomised depth-first search)."""
    cells = np.full((h, w), OBSTACLE, np.uint8)
    hh, ww = (h - 1) // 2, (w - 1) // 2
    if hh > 0 and ww > 0:
        order = np.random.default_rng(seed).integers(0, 4, size=max(1024, hh * ww)).astype(np.int64)
        _carve(cells, hh, ww, order)
    cells[0, 0] = FREE
    if h > 1:
        cells[1, 0] = FREE
    return Grid(cells, start=(0, 0), name=f"maze-{h}x{w}-s{seed}")


def rooms(h: int, w: int, seed: int = 0, room: int = 12, clutter: float = 0.03) -> Grid:
    """Rooms of about ``room`` cells with a door in each wall, plus scattered clutter."""
    rng = np.random.default_rng(seed)
    cells = np.zeros((h, w), np.uint8)
    cells[room - 1 :: room, :] = OBSTACLE
    cells[:, room + 2 :: room + 3] = OBSTACLE
    for r in range(room - 1, h, room):
        for c in range(0, w, room + 3):
            cells[r, min(w - 1, c + int(rng.integers(1, room + 1)))] = FREE
    for c in range(room + 2, w, room + 3):
        for r in range(0, h, room):
            cells[min(h - 1, r + int(rng.integers(0, room - 1))), c] = FREE
    cells[rng.random((h, w)) < clutter] = OBSTACLE
    cells[0, 0] = FREE
    return Grid(cells, start=(0, 0), name=f"rooms-{h}x{w}-s{seed}")


def tunnels(h: int, w: int, seed: int = 0, clutter: float = 0.05) -> Grid:
    """One-cell tunnels on the rows between TRACC's lanes (rows 2, 6, 10, …), walled above
    and below and closed at one end, over light clutter: what TRACC's lanes cannot see into."""
    rng = np.random.default_rng(seed)
    cells = (rng.random((h, w)) < clutter).astype(np.uint8)
    for r in range(2, h - 2, 4):
        length = min(10, w)
        c0 = int(rng.integers(0, max(1, w - length)))
        cells[r - 1, c0 : c0 + length] = OBSTACLE
        cells[r + 1, c0 : c0 + length] = OBSTACLE
        cells[r, c0 : c0 + length] = FREE
        if c0 > 0:
            cells[r, c0 - 1] = OBSTACLE
    cells[0, 0] = FREE
    return Grid(cells, start=(0, 0), name=f"tunnels-{h}x{w}-s{seed}")


def pockets(h: int, w: int, seed: int = 0, clutter: float = 0.1) -> Grid:
    """Walled 2x2 pockets (enclosed, so unreachable) scattered over random clutter."""
    rng = np.random.default_rng(seed)
    cells = (rng.random((h, w)) < clutter).astype(np.uint8)
    for _ in range(h * w // 60):
        if h < 5 or w < 5:
            break
        r, c = int(rng.integers(1, h - 3)), int(rng.integers(1, w - 3))
        cells[r - 1 : r + 3, c - 1 : c + 3] = OBSTACLE
        cells[r : r + 2, c : c + 2] = FREE
    cells[0, 0] = FREE
    return Grid(cells, start=(0, 0), name=f"pockets-{h}x{w}-s{seed}")


GENERATORS = {
    "open": open_field,
    "random": random_field,
    "maze": maze,
    "rooms": rooms,
    "tunnels": tunnels,
    "pockets": pockets,
}
