"""Metrics under the motion models (issue 13): ``length``, ``turns`` per motion, lanes and
sensed marks on paths with diagonal steps, and the motion-8 sensing bound — against small
hand-computed paths and a reference written here from the definitions (cell coordinates,
angles by ``atan2``), not from the compiled passes."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gridcover.errors import InvalidParameterError
from gridcover.grid import OBSTACLE, OUTSIDE
from gridcover.metrics import sensing_bound, summarise
from gridcover.sensors import parse_sensor

SQ2 = math.sqrt(2)
STEPS4 = [(-1, 0), (0, -1), (0, 1), (1, 0)]
STEPS8 = [*STEPS4, (-1, -1), (-1, 1), (1, -1), (1, 1)]


def flat(cells, w):
    return np.array([r * w + c for r, c in cells], np.int32)


def metrics(truth, cells, motion=None, sensor=None):
    w = truth.shape[1]
    kw = {} if motion is None else {"motion": motion}
    return summarise(truth, tuple(cells[0]), flat(cells, w), 0.0, sensor=sensor, **kw).metrics


# --- the reference ---------------------------------------------------------------------------


def ref_turns(cells, motion, w):
    """motion 4: the number of changes of flat step (as the metrics always counted them);
    motion 8: the heading change between consecutive steps, in degrees by atan2, over 45°."""
    if motion == 4:
        d = [(r1 * w + c1) - (r0 * w + c0) for (r0, c0), (r1, c1) in itertools.pairwise(cells)]
        return sum(a != b for a, b in itertools.pairwise(d))
    heads = []
    for (r0, c0), (r1, c1) in itertools.pairwise(cells):
        dr, dc = np.sign(r1 - r0), np.sign(c1 - c0)
        if dr or dc:
            heads.append(math.degrees(math.atan2(dr, dc)))
    total = 0.0
    for a, b in itertools.pairwise(heads):
        total += abs((b - a + 180) % 360 - 180) / 45
    assert total == round(total)
    return round(total)


def ref_lanes(cells):
    """Maximal runs of steps along a row (row unchanged, column ±1) in one direction, each as
    its list of cells."""
    lanes, run, prev = [], [], None
    for a, b in itertools.pairwise(cells):
        s = (b[1] - a[1]) if b[0] == a[0] and abs(b[1] - a[1]) == 1 else 0
        if s and s == prev:
            run.append(b)
        else:
            if len(run) >= 2:
                lanes.append(run)
            run = [a, b] if s else []
        prev = s
    if len(run) >= 2:
        lanes.append(run)
    return lanes


def cross(cells, h, w):
    out = set()
    for r, c in cells:
        for dr, dc in [(0, 0), *STEPS4]:
            if 0 <= r + dr < h and 0 <= c + dc < w:
                out.add((r + dr, c + dc))
    return out


def reference(truth, cells, motion):
    h, w = truth.shape
    inside = {(r, c) for r in range(h) for c in range(w) if truth[r, c] != OUTSIDE}
    sensed = cross(cells, h, w) & inside
    count: dict[tuple[int, int], int] = {}
    for lane in ref_lanes(cells):
        for cell in cross(lane, h, w):
            count[cell] = count.get(cell, 0) + 1
    redundant = sum(1 for cell, k in count.items() if k >= 2 and cell in inside)
    length = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in itertools.pairwise(cells))
    return {
        "moves": len(cells) - 1,
        "length": length,
        "turns": ref_turns(cells, motion, w),
        "visited": len(set(cells)),
        "sensed": len(sensed),
        "flow_redundancy": redundant / len(sensed) if sensed else 0.0,
    }


def assert_matches_reference(truth, cells, motion):
    got = metrics(truth, cells, motion)
    want = reference(truth, cells, motion)
    for k, v in want.items():
        assert got[k] == pytest.approx(v, rel=1e-12, abs=1e-12), (k, got[k], v, cells)


@st.composite
def walks(draw, steps, max_side=7, max_len=40):
    """A grid (some cells outside) and a random walk on it along ``steps``."""
    h = draw(st.integers(1, max_side))
    w = draw(st.integers(1, max_side))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    truth = np.where(rng.random((h, w)) < 0.15, OUTSIDE, 0).astype(np.uint8)
    cells = [(int(rng.integers(h)), int(rng.integers(w)))]
    for _ in range(draw(st.integers(0, max_len))):
        r, c = cells[-1]
        opts = [(r + a, c + b) for a, b in steps if 0 <= r + a < h and 0 <= c + b < w]
        if not opts:
            break
        cells.append(opts[int(rng.integers(len(opts)))])
    return truth, cells


# --- hand-computed paths ---------------------------------------------------------------------


@pytest.mark.parametrize(
    ("cells", "turns4", "turns8", "length"),
    [
        ([(0, 0), (1, 1), (2, 2)], 0, 0, 2 * SQ2),  # straight along the diagonal
        ([(0, 0), (0, 1), (1, 2)], 1, 1, 1 + SQ2),  # east, then south-east: 45°
        ([(0, 0), (0, 1), (1, 1)], 1, 2, 2.0),  # east, then south: 90°
        ([(0, 1), (1, 2), (2, 1)], 1, 2, 2 * SQ2),  # south-east, then south-west: 90°
        ([(0, 0), (0, 1), (1, 0)], 1, 3, 1 + SQ2),  # east, then south-west: 135°
        ([(0, 0), (0, 1), (0, 0)], 1, 4, 2.0),  # a U-turn
        ([(0, 0), (1, 1), (0, 0)], 1, 4, 2 * SQ2),  # a diagonal U-turn
        # east, south-east, south, south-west: three 45° turns, one heading change each
        ([(0, 1), (0, 2), (1, 3), (2, 3), (3, 2)], 3, 3, 2 + 2 * SQ2),
        # a right turn then a left turn of 90° each: 2 + 2, not a net 0
        ([(0, 0), (0, 1), (1, 1), (1, 2)], 2, 4, 3.0),
    ],
)
def test_length_and_turns_on_hand_made_paths(cells, turns4, turns8, length):
    truth = np.zeros((4, 4), np.uint8)
    m4 = metrics(truth, cells, 4)
    m8 = metrics(truth, cells, 8)
    assert m4["turns"] == turns4 and m8["turns"] == turns8
    assert m4["length"] == pytest.approx(length) and m8["length"] == pytest.approx(length)
    assert m4["moves"] == m8["moves"] == len(cells) - 1
    assert {k: v for k, v in m4.items() if k != "turns"} == {
        k: v for k, v in m8.items() if k != "turns"
    }  # the motion changes how turns count, nothing else


def test_a_u_turn_counts_once_with_motion_4_and_four_with_motion_8():
    """The unit of motion 4's turns is not 360°/4: a U-turn is one heading change there."""
    truth = np.zeros((1, 3), np.uint8)
    cells = [(0, 0), (0, 1), (0, 2), (0, 1), (0, 0)]
    assert metrics(truth, cells, 4)["turns"] == 1
    assert metrics(truth, cells, 8)["turns"] == 4
    assert metrics(truth, cells)["turns"] == 1  # the default is motion 4


def test_length_is_a_float_equal_to_moves_for_a_4_connected_path():
    truth = np.zeros((3, 3), np.uint8)
    m = metrics(truth, [(0, 0), (0, 1), (1, 1), (1, 0)])
    assert m["length"] == 3.0 and isinstance(m["length"], float)
    assert metrics(truth, [(1, 1)])["length"] == 0.0


def test_lanes_and_sensed_marks_on_a_two_column_grid():
    """On a grid two wide every step of (0,0) (0,1) (1,0) (1,1) is flat +1; the middle one is
    a diagonal step, so there are two lanes (rows 0 and 1), not one run over four cells."""
    truth = np.zeros((3, 2), np.uint8)
    cells = [(0, 0), (0, 1), (1, 0), (1, 1)]
    m = metrics(truth, cells, 8)
    assert m["sensed"] == 6 and m["visited"] == 4
    # lane 0 senses rows 0-1, lane 1 rows 0-2: the 4 cells of rows 0-1 lie in both
    assert m["flow_redundancy"] == pytest.approx(4 / 6)
    assert m["length"] == pytest.approx(2 + SQ2) and m["turns"] == 3 + 3
    assert_matches_reference(truth, cells, 8)


def test_a_wrap_to_the_next_row_is_not_a_lane_step():
    """A flat +1 from the last column is a jump to the next row's first cell (the verifier
    rejects it); its row, column and sensed marks are the true ones."""
    truth = np.zeros((3, 5), np.uint8)
    cells = [(0, 3), (0, 4), (1, 0), (1, 1)]
    m = metrics(truth, cells)
    assert m["sensed"] == len(cross(cells, 3, 5))  # (0, 4)'s right: none; (1, 0)'s left: none
    assert_matches_reference(truth, cells, 4)
    assert m["length"] == pytest.approx(2 + math.hypot(1, 4))


def test_a_diagonal_step_ends_a_lane():
    truth = np.zeros((3, 6), np.uint8)
    # east, east, south-east, east, east: the diagonal splits the row runs into two lanes
    cells = [(0, 0), (0, 1), (0, 2), (1, 3), (1, 4), (1, 5)]
    assert_matches_reference(truth, cells, 8)
    m = metrics(truth, cells, 8)
    assert m["turns"] == 2 and m["length"] == pytest.approx(4 + SQ2)


# --- properties ------------------------------------------------------------------------------


@settings(max_examples=150, deadline=None)
@given(walks(STEPS4))
def test_motion_4_explicitly_changes_nothing_and_length_is_moves(case):
    truth, cells = case
    default = metrics(truth, cells)
    explicit = metrics(truth, cells, 4)
    assert default == explicit
    assert explicit["length"] == explicit["moves"]
    assert_matches_reference(truth, cells, 4)


@settings(max_examples=150, deadline=None)
@given(walks(STEPS8))
def test_8_connected_walks_match_the_reference(case):
    truth, cells = case
    assert_matches_reference(truth, cells, 8)
    assert_matches_reference(truth, cells, 4)


@settings(max_examples=60, deadline=None)
@given(walks([(a, b) for a in range(-2, 3) for b in range(-3, 4)]))
def test_any_steps_match_the_reference(case):
    """Steps to no neighbour (a knight's move, a wrap, staying put) keep the row and column
    right: sensed marks, lanes and length follow the true cells."""
    truth, cells = case
    assert_matches_reference(truth, cells, 8)
    assert_matches_reference(truth, cells, 4)


def test_the_sensed_cells_are_the_footprints_of_the_entered_cells_whatever_the_steps():
    """With a general sensor too: motion 8 changes only length and turns."""
    rng = np.random.default_rng(5)
    truth = np.where(rng.random((9, 9)) < 0.2, OBSTACLE, 0).astype(np.uint8)
    cells = [(4, 4), (3, 3), (2, 4), (2, 5), (3, 6), (4, 6)]
    for spec in ("square", "disc:2:los"):
        m4 = metrics(truth, cells, 4, sensor=spec)
        m8 = metrics(truth, cells, 8, sensor=spec)
        assert {k: v for k, v in m4.items() if k != "turns"} == {
            k: v for k, v in m8.items() if k != "turns"
        }


# --- bad motions -----------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [6, 0, "8", 8.0, True, None])
def test_a_bad_motion_is_refused_naming_the_valid_values(bad):
    truth = np.zeros((2, 2), np.uint8)
    with pytest.raises(InvalidParameterError, match=r"use 4 .* or 8 ") as e:
        summarise(truth, (0, 0), flat([(0, 0)], 2), 0.0, motion=bad)
    assert "\n" not in str(e.value)
    with pytest.raises(InvalidParameterError, match=r"use 4 .* or 8 "):
        sensing_bound(10, "cross", bad)


# --- the sensing bound -----------------------------------------------------------------------


def most_new_by_brute_force(spec, steps):
    """max over the steps d of |F(p + d) ∖ F(p)|, F the footprint by its definition."""
    s = parse_sensor(spec)
    r = math.floor(s.radius + 1e-9) if s.kind != "cross" else 1
    f = set()
    for dr in range(-r, r + 1):
        for dc in range(-r, r + 1):
            if s.kind == "cross":
                ok = abs(dr) + abs(dc) <= 1
            elif s.kind == "square":
                ok = True
            else:
                ok = dr * dr + dc * dc <= s.radius**2 + 1e-9
            if ok:
                f.add((dr, dc))
    return len(f), max(len({(a + dr, b + dc) for a, b in f} - f) for dr, dc in steps)


@pytest.mark.parametrize("spec", ["cross", "square", "square:2", "disc:2", "disc:2.5", "disc:3"])
@pytest.mark.parametrize("motion", [4, 8])
def test_sensing_bound_uses_the_most_a_step_of_the_motion_reveals(spec, motion):
    size, m = most_new_by_brute_force(spec, STEPS4 if motion == 4 else STEPS8)
    for n in (0, size, size + 1, 1000, 12345):
        assert sensing_bound(n, spec, motion) == max(0, math.ceil((n - size) / m))


def test_the_cross_reveals_three_cells_on_a_diagonal_step_too():
    assert most_new_by_brute_force("cross", STEPS8) == (5, 3)
    assert sensing_bound(1000, "cross", 8) == sensing_bound(1000, "cross", 4) == 332


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(["cross", "square", "square:2", "disc:2.5"]), st.integers(0, 2**31 - 1))
def test_no_8_connected_walk_senses_more_than_the_bound_allows(spec, seed):
    """On an open field, moves ≥ sensing_bound(sensed, sensor, 8) for any 8-connected walk."""
    rng = np.random.default_rng(seed)
    h = w = 12
    cells = [(6, 6)]
    for _ in range(int(rng.integers(0, 30))):
        r, c = cells[-1]
        opts = [(r + a, c + b) for a, b in STEPS8 if 0 <= r + a < h and 0 <= c + b < w]
        cells.append(opts[int(rng.integers(len(opts)))])
    m = metrics(np.zeros((h, w), np.uint8), cells, 8, sensor=spec)
    assert m["moves"] >= sensing_bound(m["sensed"], spec, 8)


def test_the_motion_8_bound_is_reached_by_a_diagonal_line_of_the_square():
    """square: a diagonal step reveals 5 cells; a diagonal line in the open senses 9 + 5k."""
    truth = np.zeros((10, 10), np.uint8)
    cells = [(k + 1, k + 1) for k in range(7)]
    m = metrics(truth, cells, 8, sensor="square")
    assert m["sensed"] == 9 + 5 * 6
    assert m["moves"] == sensing_bound(m["sensed"], "square", 8)
