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


def drive_robot(m, cells, steps=None, fails=None) -> int:
    """A robot with a perfect sensor over ``cells`` drives the mission ``m``: it reads what
    ``to_sense()`` asks, then enters each move — or reports it failed when
    ``fails(k, cell)`` says so, ``k`` the step — to the end or for ``steps`` steps.
    Returns how many moves failed."""
    k = failed = 0
    while not m.done and (steps is None or k < steps):
        m.observe({c: bool(cells[c] == gridcover.OBSTACLE) for c in m.to_sense()})
        nxt = m.next_move()
        if nxt is not None:
            if fails is not None and fails(k, nxt):
                m.failed(nxt)
                failed += 1
            else:
                m.arrived(nxt)
        k += 1
    return failed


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
