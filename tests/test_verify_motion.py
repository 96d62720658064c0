"""The verifier under the motion models (issue 13): diagonal steps, corner cutting, knight's
moves, sensing before entering along a diagonal, turns and length claims per motion, a bad
motion, and the sensable set under motion 8 against motion 4 by brute force."""

from __future__ import annotations

import math
from collections import deque
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gridcover
from gridcover import OBSTACLE, OUTSIDE, Grid
from gridcover.errors import InvalidParameterError
from gridcover.generate import maze, random_field, rooms
from gridcover.metrics import summarise

SQ2 = math.sqrt(2)
STEPS4 = [(-1, 0), (0, -1), (0, 1), (1, 0)]
DIAG = [(-1, -1), (-1, 1), (1, -1), (1, 1)]
STEPS8 = [*STEPS4, *DIAG]


def grid(rows: list[str]) -> Grid:
    """'.' free, '#' obstacle, '~' outside."""
    code = {".": 0, "#": OBSTACLE, "~": OUTSIDE}
    return Grid(np.array([[code[ch] for ch in row] for row in rows], np.uint8))


def run(path, motion=8, **extra):
    return {"start": list(path[0]), "path": [list(p) for p in path], "motion": motion, **extra}


# --- hand-made paths -------------------------------------------------------------------------


def test_a_legal_diagonal_path_verifies():
    g = grid(["...", "...", "..."])
    # east, east, south-west into (1, 1), which (0, 1) sensed, past the free (1, 2) and
    # (0, 1); then west into (1, 0), which (0, 0) sensed
    path = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 0)]
    v = gridcover.verify(g, run(path))
    assert v.ok, str(v)
    assert v.motion == 8 and v.moves == 4 and v.length == pytest.approx(3 + SQ2)
    assert "motion 8" in str(v)


def test_the_motion_is_read_from_an_attribute_too():
    g = grid(["...", "...", "..."])
    path = [(0, 0), (0, 1), (0, 2), (1, 1)]
    obj = SimpleNamespace(path=path, start=(0, 0), motion=8)
    assert gridcover.verify(g, obj).ok
    obj.motion = None  # missing: motion 4
    v = gridcover.verify(g, obj)
    assert v.reasons == ["1 steps are not to a 4-neighbour, first at step 3: (0, 2) -> (1, 1)"]


def test_without_a_motion_a_diagonal_step_is_refused_as_before():
    g = grid(["...", "...", "..."])
    path = [(0, 0), (0, 1), (0, 2), (1, 1)]
    d = run(path)
    del d["motion"]
    want = ["1 steps are not to a 4-neighbour, first at step 3: (0, 2) -> (1, 1)"]
    assert gridcover.verify(g, d).reasons == want
    # the argument overrides the result's motion, both ways
    assert gridcover.verify(g, run(path, motion=8), motion=4).reasons == want
    assert gridcover.verify(g, d, motion=8).ok


def test_a_corner_cutting_diagonal_is_refused():
    g = grid(["...", ".#.", "..."])
    # round the obstacle, then (2, 1) -> (1, 0) past (1, 1): (1, 0) was sensed from (0, 0)
    path = [(0, 0), (0, 1), (0, 2), (1, 2), (2, 2), (2, 1), (1, 0)]
    v = gridcover.verify(g, run(path))
    assert v.reasons == [
        "1 diagonal steps cut a corner, first at step 6: (2, 1) -> (1, 0) passes (1, 1), "
        "an obstacle"
    ]
    # the same path without the cut, round by (2, 0), verifies
    assert gridcover.verify(g, run([*path[:-1], (2, 0), (1, 0)])).ok


def test_a_diagonal_past_an_outside_cell_is_refused_by_the_other_side_too():
    g = grid(["..~", "...", "..."])
    # (0, 1) -> (1, 2) has (1, 1) free beside it but (0, 2) outside
    path = [(0, 0), (0, 1), (1, 2)]
    v = gridcover.verify(g, run(path), sensor="square")
    assert v.reasons == [
        "1 diagonal steps cut a corner, first at step 2: (0, 1) -> (1, 2) passes (0, 2), "
        "outside the area"
    ]


def test_a_diagonal_past_a_clearance_band_cell_is_refused():
    g = grid([".....", ".....", "#....", ".....", "....."])
    # clearance 1: (1, 0), (3, 0), (2, 1) are band; (1, 1) and (2, 2) are √2 and 2 away
    v = gridcover.verify(g, run([(1, 1), (2, 2)]), sensor="square", clearance=1.0)
    assert v.reasons == [
        "1 diagonal steps cut a corner, first at step 1: (1, 1) -> (2, 2) passes (2, 1), "
        "within the clearance of 1 cells"
    ]
    assert gridcover.verify(g, run([(1, 1), (2, 2)]), sensor="square").ok  # no clearance


def test_a_knight_move_and_staying_put_are_refused():
    g = grid(["....", "....", "...."])
    v = gridcover.verify(g, run([(0, 0), (0, 1), (1, 3)]), sensor="square:2")
    assert v.reasons == ["1 steps are not to an 8-neighbour, first at step 2: (0, 1) -> (1, 3)"]
    v = gridcover.verify(g, run([(0, 0), (0, 1), (0, 1), (1, 1)]))
    assert v.reasons == ["1 steps are not to an 8-neighbour, first at step 2: (0, 1) -> (0, 1)"]


def test_entering_an_unsensed_cell_by_a_diagonal_is_refused():
    g = grid(["...", "...", "..."])
    v = gridcover.verify(g, run([(0, 0), (1, 1)]))  # the cross never sensed (1, 1)
    assert v.reasons == ["cell (1, 1) entered at step 1 before it was sensed"]
    # with the square sensor the diagonal neighbour is in the footprint
    assert gridcover.verify(g, run([(0, 0), (1, 1)]), sensor="square").ok


# --- turns and length claims -----------------------------------------------------------------


@pytest.mark.parametrize(
    ("path", "turns4", "turns8"),
    [
        ([(0, 0), (0, 1), (0, 2), (0, 1)], 1, 4),  # a U-turn
        ([(0, 0), (0, 1), (1, 1), (1, 2)], 2, 4),  # right then left
        ([(0, 0), (0, 1), (0, 2), (1, 2), (2, 2)], 1, 2),
    ],
)
def test_turns_claims_are_checked_per_motion(path, turns4, turns8):
    g = grid(["...", "...", "..."])
    for motion, turns in ((4, turns4), (8, turns8)):
        assert gridcover.verify(g, run(path, motion, metrics={"turns": turns})).ok
        other = turns8 if motion == 4 else turns4
        v = gridcover.verify(g, run(path, motion, metrics={"turns": other}))
        unit = "heading changes" if motion == 4 else "45-degree units"
        assert v.reasons == [
            f"metrics.turns is {other} but the path has {turns} (motion {motion}: {unit})"
        ]


def test_diagonal_turns_and_length_claims():
    g = grid(["...", "...", "..."])
    path = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 0)]  # E, E, SW, W: 135° then 45°
    ok = run(path, metrics={"turns": 4, "length": 3 + SQ2, "moves": 4})
    assert gridcover.verify(g, ok).ok
    bad = run(path, metrics={"turns": 4, "length": 4.0})
    assert gridcover.verify(g, bad).reasons == [f"metrics.length is 4.0 but the path is {3 + SQ2}"]


def test_turns_and_length_are_not_checked_on_illegal_steps():
    """An illegal step has its own reason; no turns or length reason is added to it."""
    g = grid(["....", "....", "...."])
    v = gridcover.verify(g, run([(0, 0), (0, 1), (1, 3)], metrics={"turns": 99, "length": 0}))
    assert len(v.reasons) == 2 and all("metrics" not in r for r in v.reasons)


# --- a bad motion ----------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [6, 0, 16, "diagonal", 4.5, True])
def test_a_bad_motion_raises_one_line_naming_the_valid_values(bad):
    g = grid(["..", ".."])
    for kw, d in (({"motion": bad}, run([(0, 0)])), ({}, run([(0, 0)], motion=bad))):
        with pytest.raises(InvalidParameterError, match=r"use 4 .* or 8 ") as e:
            gridcover.verify(g, d, **kw)
        assert "\n" not in str(e.value) and repr(bad) in str(e.value)


# --- the sensable set: motion 8 without corner cutting reaches what motion 4 does ------------


def reach(enter: np.ndarray, start: tuple[int, int], steps, cut_corners=False):
    """Breadth-first search over ``enter`` cells along ``steps``; a diagonal step needs both
    cells beside it enterable unless ``cut_corners``."""
    h, w = enter.shape
    seen = {start}
    todo = deque([start])
    while todo:
        r, c = todo.popleft()
        for dr, dc in steps:
            a, b = r + dr, c + dc
            if not (0 <= a < h and 0 <= b < w) or not enter[a, b] or (a, b) in seen:
                continue
            if dr and dc and not cut_corners and not (enter[r + dr, c] and enter[r, c + dc]):
                continue
            seen.add((a, b))
            todo.append((a, b))
    return seen


@settings(max_examples=120, deadline=None)
@given(
    st.integers(1, 12),
    st.integers(1, 12),
    st.floats(0.0, 0.6),
    st.integers(0, 2**31 - 1),
)
def test_motion_8_without_corner_cutting_reaches_the_motion_4_cells(h, w, density, seed):
    rng = np.random.default_rng(seed)
    enter = rng.random((h, w)) >= density
    starts = np.argwhere(enter)
    if len(starts) == 0:
        return
    start = tuple(int(x) for x in starts[int(rng.integers(len(starts)))])
    assert reach(enter, start, STEPS8) == reach(enter, start, STEPS4)


def test_corner_cutting_would_reach_more():
    """The comparison can fail: through a diagonal gap, cutting corners reaches a cell that
    motion 4 (and motion 8 without corner cutting) cannot."""
    enter = np.array([[1, 0, 1], [0, 1, 0]], bool)
    assert reach(enter, (0, 0), STEPS4) == reach(enter, (0, 0), STEPS8) == {(0, 0)}
    assert reach(enter, (0, 0), STEPS8, cut_corners=True) == {(0, 0), (1, 1), (0, 2)}


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 12), st.integers(2, 12), st.integers(0, 2**31 - 1))
def test_the_verifiers_sensable_cells_are_the_same_for_both_motions(h, w, seed):
    rng = np.random.default_rng(seed)
    u = rng.random((h, w))
    cells = np.where(u < 0.25, OBSTACLE, np.where(u < 0.32, OUTSIDE, 0)).astype(np.uint8)
    g = Grid(cells)
    free = np.argwhere(cells == 0)
    if len(free) == 0:
        return
    s = tuple(int(x) for x in free[int(rng.integers(len(free)))])
    comp = reach(cells == 0, s, STEPS8)
    want = {
        (r + dr, c + dc)
        for r, c in comp
        for dr, dc in [(0, 0), *STEPS4]
        if 0 <= r + dr < h and 0 <= c + dc < w and cells[r + dr, c + dc] != OUTSIDE
    }
    v4 = gridcover.verify(g, run([s], motion=4))
    v8 = gridcover.verify(g, run([s], motion=8))
    assert v4.sensable == v8.sensable == len(want)


# --- random legal and illegal diagonal walks -------------------------------------------------


@st.composite
def walks8(draw):
    """A random field and a random 8-connected walk over its free cells without corner
    cutting (any cell, sensed or not)."""
    h = draw(st.integers(2, 10))
    w = draw(st.integers(2, 10))
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    cells = np.where(rng.random((h, w)) < 0.2, OBSTACLE, 0).astype(np.uint8)
    free = np.argwhere(cells == 0)
    if len(free) == 0:
        cells[0, 0] = 0
        free = np.array([[0, 0]])
    path = [tuple(int(x) for x in free[int(rng.integers(len(free)))])]
    enter = cells == 0
    for _ in range(draw(st.integers(0, 40))):
        r, c = path[-1]
        opts = [
            (r + dr, c + dc)
            for dr, dc in STEPS8
            if 0 <= r + dr < h
            and 0 <= c + dc < w
            and enter[r + dr, c + dc]
            and (not (dr and dc) or (enter[r + dr, c] and enter[r, c + dc]))
        ]
        if not opts:
            break
        path.append(opts[int(rng.integers(len(opts)))])
    return Grid(cells), path


def first_entered_unsensed(path, sensor_offsets):
    sensed: set[tuple[int, int]] = set()
    entered: set[tuple[int, int]] = set()
    for k, (r, c) in enumerate(path):
        if k > 0 and (r, c) not in entered and (r, c) not in sensed:
            return k, (r, c)
        entered.add((r, c))
        sensed |= {(r + a, c + b) for a, b in sensor_offsets}
    return None


@settings(max_examples=80, deadline=None)
@given(walks8())
def test_random_diagonal_walks_with_the_square_verify_and_agree_with_the_metrics(case):
    """With the square every neighbour is sensed before it is entered: every such walk is
    legal, and the verifier agrees with gridcover.metrics on every claim (two codes)."""
    g, path = case
    w = g.cells.shape[1]
    flat = np.array([r * w + c for r, c in path], np.int32)
    s = summarise(g.cells, path[0], flat, 0.0, sensor="square", motion=8)
    d = run(path, metrics=s.metrics, sensor="square")
    d["obstacles_found"] = s.obstacles_found.tolist()
    d["unsensed"] = s.unsensed.tolist()
    v = gridcover.verify(g, d)
    assert v.ok, str(v)
    assert v.length == pytest.approx(s.metrics["length"], rel=1e-12)


@settings(max_examples=80, deadline=None)
@given(walks8())
def test_random_diagonal_walks_with_the_cross_are_refused_exactly_when_they_enter_blind(case):
    g, path = case
    v = gridcover.verify(g, run(path))
    bad = first_entered_unsensed(path, [(0, 0), *STEPS4])
    if bad is None:
        assert v.ok, str(v)
    else:
        k, cell = bad
        assert v.reasons == [f"cell {cell} entered at step {k} before it was sensed"]


# --- real runs -------------------------------------------------------------------------------


@pytest.mark.parametrize("planner", ["tracc", "tracc-plus"])
@pytest.mark.parametrize("sensor", ["cross", "square"])
def test_motion_8_runs_verify_and_are_refused_as_motion_4(planner, sensor):
    fields = [random_field(20, 24, seed=3), maze(15, 21, seed=2), rooms(30, 30, seed=1)]
    diagonal_runs = 0
    for g in fields:
        r = gridcover.cover(g, planner=planner, sensor=sensor, motion=8)
        assert r.motion == 8
        v = gridcover.verify(g, r.to_dict(), require_complete=True)
        assert v.ok, str(v)
        assert v.length == pytest.approx(r.metrics["length"], rel=1e-12)
        steps = np.abs(np.diff(np.asarray(r.path), axis=0))
        if (steps.sum(axis=1) == 2).any():
            diagonal_runs += 1
            v4 = gridcover.verify(g, r, motion=4)
            assert not v4.ok and "not to a 4-neighbour" in v4.reasons[0]
    assert diagonal_runs  # the runs did take diagonal steps
