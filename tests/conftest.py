"""Shared fixtures and helpers for the gridcover tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import gridcover
from gridcover import Grid

DATA = Path(__file__).parent / "data"
W11 = 11


def ids(cells, w: int = W11) -> list[str]:
    return [f"C{int(r) * w + int(c) + 1}" for r, c in cells]


def unchecked_when_reaching(path, cell, shape) -> set[tuple[int, int]]:
    """Cells not yet sensed (cross sensor) when ``path`` first reaches ``cell``."""
    h, w = shape
    seen: set[tuple[int, int]] = set()
    for r, c in np.asarray(path).tolist():
        seen |= {(r, c), (r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)}
        if (r, c) == tuple(cell):
            break
    return {(r, c) for r in range(h) for c in range(w)} - seen


def run_checked(grid, start=None, planner="tracc", **params):
    """Run ``planner`` and assert the independent verifier passes with full coverage."""
    g = gridcover.as_grid(grid)
    r = gridcover.cover(g, start=start, planner=planner, **params)
    v = gridcover.verify(g, r, require_complete=True)
    assert v.ok, str(v)
    return r


@pytest.fixture
def empty11() -> Grid:
    return Grid(np.zeros((11, 11), np.uint8), name="empty11")
