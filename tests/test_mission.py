"""The Mission API: the planner driven one move at a time by a robot's readings.

The contract: a Mission fed by a simulated sensor over a grid makes ``cover()``'s run on that
grid, cell for cell, for every registered planner, and never lets the sensing read a cell
the robot has not reported.
"""

from __future__ import annotations

import numpy as np
import pytest

import gridcover
import gridcover.generate as G
import gridcover.mission as M
from conftest import drive_robot
from gridcover import OBSTACLE, OUTSIDE, Grid, GridcoverError, Mission
from gridcover import knowledge as K
from gridcover.errors import InvalidParameterError, InvalidStartError, UnknownPlannerError


def _rooms_with_outside() -> Grid:
    cells = G.rooms(26, 30, 4).cells.copy()
    cells[18:, 21:] = OUTSIDE  # a corner outside the area, as a map's unknown cells
    cells[0, 10:14] = OUTSIDE
    return Grid(cells, name="rooms+outside")


def _grids() -> list[tuple[str, Grid]]:
    return [
        ("rooms+outside", _rooms_with_outside()),
        ("pockets", G.pockets(20, 22, 2)),  # enclosed pockets: cells nobody can sense
    ]


def _start(g: Grid) -> tuple[int, int]:
    return g.default_start()


def drive(m: Mission, cells: np.ndarray, check=None) -> list[list[tuple[int, int]]]:
    """Run ``m`` to its end with a sensor reading ``cells`` (the ground truth); the cells
    asked for at each step. ``check(m)`` after every step."""
    asked = []
    while not m.done:
        cs = m.to_sense()
        asked.append(cs)
        for c in cs:
            assert cells[c] != OUTSIDE or m._setup.outside is None, f"asked for outside {c}"
        m.observe({c: bool(cells[c] == OBSTACLE) for c in cs})
        nxt = m.next_move()
        if check is not None:
            check(m)
        if nxt is not None:
            m.arrived(nxt)
    return asked


def _mission_for(g: Grid, planner: str, **kw) -> Mission:
    outside = g.cells == OUTSIDE
    return Mission(g.shape, _start(g), planner, outside=outside if outside.any() else None, **kw)


def _without_seconds(r: gridcover.CoverageResult) -> dict:
    d = r.to_dict()
    d["metrics"].pop("seconds")
    return d


def _cases():
    out = []
    for planner in gridcover.planner_names():
        for sensor in ("cross", "square", "disc:2:los"):
            out.append((planner, sensor, 4, {}))
            if planner == "tracc":
                out.append((planner, sensor, 4, {"sweep": "list"}))
            if 8 in gridcover.get_planner(planner).motions:
                out.append((planner, sensor, 8, {}))
    return out


def _case_id(c) -> str:
    planner, sensor, motion, params = c
    extra = "".join(f"-{k}={v}" for k, v in params.items())
    return f"{planner}-{sensor}-m{motion}{extra}"


@pytest.mark.parametrize("case", _cases(), ids=_case_id)
@pytest.mark.parametrize("named", _grids(), ids=lambda n: n[0])
def test_a_mission_fed_by_a_simulated_sensor_is_cover(case, named):
    """For every registered planner, both TRACC sweep orders, three sensors and motion 8:
    the same path, step kinds and result as ``cover()`` on the grid (metrics aside from
    seconds), given the truth afterwards; over the mission's own map, the same too but for
    the cells it never observed, which it cannot tell walls from floor."""
    planner, sensor, motion, params = case
    _, g = named
    ref = gridcover.cover(g, _start(g), planner, sensor=sensor, motion=motion, **params)
    m = _mission_for(g, planner, params=params, sensor=sensor, motion=motion)
    drive(m, g.cells)
    assert np.array_equal(m.path, ref.path)
    assert _without_seconds(m.result(grid=g)) == _without_seconds(ref)

    own = m.result()
    assert np.array_equal(own.path, ref.path) and np.array_equal(own.step_kinds, ref.step_kinds)
    assert own.status == ref.status
    # the planner's work counters may differ (a search redone after a pause), not their names
    assert own.stats.keys() == ref.stats.keys()
    assert own.obstacles_found.tolist() == ref.obstacles_found.tolist()
    if ref.status != "complete":  # the unscanned cells the own map counts free are sensable
        assert own.metrics["coverage"] <= ref.metrics["coverage"]
        return
    skip = {"seconds", "interior_obstacles"}
    assert {k: v for k, v in own.metrics.items() if k not in skip} == {
        k: v for k, v in ref.metrics.items() if k not in skip
    }
    # every cell not scanned is unsensed: cover()'s unsensed ones and its interior obstacles
    sensed_obstacles = set(map(tuple, ref.obstacles_found.tolist()))
    unsensed = set(map(tuple, ref.unsensed.tolist()))
    interior = {
        (r, c)
        for r, c in np.argwhere(g.cells == OBSTACLE).tolist()
        if (r, c) not in sensed_obstacles and (r, c) not in unsensed
    }
    assert len(interior) == ref.metrics["interior_obstacles"]
    # (with line of sight the robot may have read one, on a ray: then it knows the wall)
    seen = m._seen_np.reshape(g.shape).astype(bool)
    unscanned = {c for c in interior if not seen[c]}
    assert set(map(tuple, own.unsensed.tolist())) == unsensed | unscanned
    assert own.metrics["interior_obstacles"] == len(interior) - len(unscanned)
    assert set(map(tuple, ref.blocked.tolist())) <= set(map(tuple, own.blocked.tolist()))


@pytest.mark.parametrize("fill", [K.FREE, K.OBSTACLE, M._FILL])
@pytest.mark.parametrize("sensor", ["cross", "square:2", "disc:3:los"])
@pytest.mark.parametrize("planner", ["tracc", "tracc-plus", "bsa", "lssp"])
def test_the_sensing_never_reads_a_cell_not_observed(planner, sensor, fill, monkeypatch):
    """The truth buffer's cells not observed hold a filler: whatever it is (free, an
    obstacle, no code at all), the run is cover()'s, the filler never reaches the knowledge,
    and every cell the planner knows was reported (or given by the map) before."""
    monkeypatch.setattr(M, "_FILL", fill)
    g = _rooms_with_outside()
    ref = gridcover.cover(g, _start(g), planner, sensor=sensor)
    m = _mission_for(g, planner, sensor=sensor)
    assert bytes(m._buf).count(bytes([fill])) >= np.count_nonzero(g.cells != OUTSIDE)

    def check(m: Mission) -> None:
        know = m._ag.know
        assert not (know == M._FILL).any() or fill in (K.FREE, K.OBSTACLE)
        sensed = know < K.UNKNOWN
        assert m._seen_np[sensed].all(), "the knowledge holds a cell never observed"

    drive(m, g.cells, check)
    assert np.array_equal(m.path, ref.path)


def test_the_kernel_reads_the_readings_through_the_read_only_view():
    """For the cross the kernel gets a read-only view of the mission's buffer (numba then
    compiles the cross's sensing); readings written into the buffer after the view was
    made are what it senses."""
    m = Mission((3, 3), (1, 1), "tracc")
    assert not m._truth.flags.writeable and np.shares_memory(m._truth, m._buf_np)
    m.observe({c: c == (0, 1) for c in m.to_sense()})
    m.next_move()
    assert m._ag.know[[1, 3, 4, 5, 7]].tolist() == [OBSTACLE, 0, 0, 0, 0]
    wide = Mission((3, 3), (1, 1), "tracc", sensor="square")
    assert wide._truth.flags.writeable  # the footprint's variant


def test_to_sense_lists_the_footprint_cells_not_observed():
    g = Grid(np.zeros((4, 5), np.uint8))
    m = Mission(g.shape, (0, 0), "tracc")
    assert m.to_sense() == [(0, 0), (0, 1), (1, 0)]  # the cross, in id order, on the grid
    m.observe({(0, 0): False, (1, 0): False, (0, 1): False})
    assert m.to_sense() == []
    nxt = m.next_move()
    assert m.to_sense() == [] and m.pending == nxt  # a move is pending: nothing to read
    m.arrived(nxt)
    r, c = nxt
    expect = [(r + dr, c + dc) for dr, dc in ((-1, 0), (0, -1), (0, 1), (1, 0))]
    expect = [x for x in expect if 0 <= x[0] < 4 and 0 <= x[1] < 5 and x not in ((0, 0),)]
    assert m.to_sense() == [x for x in expect if x not in ((1, 0), (0, 1))]


def test_a_wide_sensor_asks_for_its_footprint_and_the_rays_up_to_a_known_wall():
    g = Grid(np.zeros((7, 7), np.uint8))
    m = Mission(g.shape, (3, 3), "tracc", sensor="square:2:los")
    asked = set(m.to_sense())
    assert asked == {(r, c) for r in range(1, 6) for c in range(1, 6)}  # rays lie inside
    walls = np.zeros((7, 7), bool)
    walls[3, 4] = True  # a known wall hides (3, 5) from (3, 3)
    m = Mission(g.shape, (3, 3), "tracc", sensor="square:2:los", walls=walls)
    asked = set(m.to_sense())
    sens = gridcover.sensors.parse_sensor("square:2:los")
    ptr, ray = sens.rays
    expect = set()
    for q, (dr, dc) in enumerate(sens.offsets.tolist()):
        on_ray = {(3 + a, 3 + b) for a, b in ray[ptr[q] : ptr[q + 1]].tolist()}
        if (3, 4) not in on_ray | {(3 + dr, 3 + dc)}:
            expect.add((3 + dr, 3 + dc))
    assert asked == expect
    assert (3, 5) not in asked and (2, 5) not in asked and (1, 5) in asked


def test_the_map_prior_is_never_asked_for_and_gives_covers_path():
    g = G.rooms(24, 24, 5)
    walls = g.cells == OBSTACLE
    ref = gridcover.cover(g, _start(g), "tracc-plus")
    m = Mission(g.shape, _start(g), "tracc-plus", walls=walls)
    asked = drive(m, g.cells)
    assert not any(walls[c] for cs in asked for c in cs)
    assert np.array_equal(m.path, ref.path)
    assert _without_seconds(m.result()) == _without_seconds(ref)  # the map knows every wall


def test_next_move_refuses_to_go_on_with_a_reading_missing():
    m = Mission((5, 5), (2, 2), "tracc")
    cells = m.to_sense()
    m.observe({c: False for c in cells[:-1]})
    with pytest.raises(GridcoverError, match=r"missing readings: \(3, 2\)"):
        m.next_move()
    m.observe({cells[-1]: False})
    assert m.next_move() is not None


def test_arrived_checks_the_move_and_next_move_hands_it_out_again():
    m = Mission((3, 3), (0, 0), "tracc")
    with pytest.raises(GridcoverError, match="no move is pending"):
        m.arrived((0, 1))
    m.observe({c: False for c in m.to_sense()})
    nxt = m.next_move()
    assert m.next_move() == nxt == m.pending and m.moves == 0
    other = (1, 0) if nxt != (1, 0) else (0, 1)
    with pytest.raises(GridcoverError, match="but the move is to"):
        m.arrived(other)
    m.arrived(nxt)
    assert m.position == nxt and m.pending is None
    with pytest.raises(GridcoverError, match="not done"):
        m.result()


def test_a_one_cell_mission_ends_at_its_first_move():
    m = Mission((1, 1), (0, 0), "tracc-plus")
    assert m.to_sense() == [(0, 0)]
    m.observe({(0, 0): False})
    assert m.next_move() is None and m.done and m.to_sense() == []
    r = m.result()
    assert r.status == "complete" and r.path.tolist() == [[0, 0]]
    assert m.next_move() is None


def test_an_obstacle_read_after_free_wins():
    m = Mission((4, 4), (0, 0), "tracc")
    m.observe({(3, 3): False})
    m.observe({(3, 3): True})  # not sensed yet: the obstacle wins, nothing to replan
    m.observe({(3, 3): False})  # free after an obstacle: the obstacle stays
    assert m._buf[15] == OBSTACLE and m._contra == []
    m.observe({c: False for c in m.to_sense()})
    nxt = m.next_move()
    with pytest.raises(GridcoverError, match="the robot is moving to it"):
        m.observe({nxt: True})
    with pytest.raises(GridcoverError, match="the robot stands on it"):
        m.observe({(0, 0): True})
    other = (1, 0) if nxt == (0, 1) else (0, 1)
    m.observe({other: True})  # sensed free before: the planner replans at the next move
    m.arrived(nxt)
    m.observe({c: False for c in m.to_sense()})
    m.next_move()
    assert m._ag.know[other[0] * 4 + other[1]] == OBSTACLE
    assert m._stats["contradictions"] == 1


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"shape": (0, 3)}, InvalidParameterError, "at least 1"),
        ({"shape": "big"}, InvalidParameterError, "height, width"),
        ({"start": (5, 0)}, InvalidStartError, "outside the 4x4 grid"),
        ({"planner": "nope"}, UnknownPlannerError, "nope"),
        ({"planner": "bsa", "motion": 8}, InvalidParameterError, "motion 8"),
        ({"sensor": "hexagon"}, InvalidParameterError, "sensor"),
        ({"params": {"speed": 3}}, InvalidParameterError, "no parameter"),
        ({"outside": np.ones((3, 3), bool)}, InvalidParameterError, "shape"),
        ({"walls": np.eye(4, dtype=bool)}, InvalidStartError, "on a wall"),
        ({"outside": np.eye(4, dtype=bool)}, InvalidStartError, "outside the area"),
    ],
)
def test_bad_mission_parameters_are_one_line_errors(kwargs, error, match):
    args = {"shape": (4, 4), "start": (0, 0)} | kwargs
    with pytest.raises(error, match=match) as e:
        Mission(**args)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize(
    ("readings", "match"),
    [
        ({(9, 9): True}, "not on the 4x4 grid"),
        ({(1,): True}, "not a"),
        ({(1, 1): "maybe"}, "expected True"),
    ],
)
def test_bad_readings_are_refused(readings, match):
    m = Mission((4, 4), (0, 0), "tracc")
    with pytest.raises(InvalidParameterError, match=match):
        m.observe(readings)


def test_a_start_read_as_an_obstacle_is_refused():
    """cover() refuses a start on an obstacle; so does the mission when the robot reads its
    own cell as one, before anything moved."""
    m = Mission((3, 3), (1, 1), "tracc")
    with pytest.raises(InvalidStartError, match=r"start \(1, 1\) reads as an obstacle"):
        m.observe({c: c == (1, 1) for c in m.to_sense()})


def test_the_step_costs_little_from_python():
    """Not a timing: the mission makes exactly one kernel resume per move (the benchmark
    in benchmarks/mission.py times it)."""
    g = G.rooms(20, 20, 1)
    m = _mission_for(g, "tracc")
    drive(m, g.cells)
    assert int(m._ag.ctl[5]) == m.moves  # the pause count: one pause a move


def _ghost_run(m: Mission, cells: np.ndarray, ghosts: set) -> int:
    """Drive ``m`` with a robot that reads ``cells`` but cannot enter the ``ghosts`` (free
    to its sensor: a person standing there, a door that jams); how many moves failed."""
    return drive_robot(m, cells, fails=lambda _, c: c in ghosts)


def _ghosts(g: Grid, start, k: int, seed: int) -> set:
    free = np.argwhere(g.cells == 0).tolist()
    rng = np.random.default_rng(seed)
    pick = rng.choice(len(free), k, replace=False)
    return {tuple(free[i]) for i in pick} - {tuple(start)}


@pytest.mark.parametrize(
    ("planner", "sensor", "motion"),
    [
        ("tracc", "cross", 4),
        ("tracc", "disc:2:los", 8),
        ("tracc-plus", "cross", 8),
        ("bsa", "cross", 4),
        ("spiral-stc", "square", 4),
        ("lssp", "cross", 4),
    ],
)
def test_a_move_the_robot_cannot_make_becomes_an_obstacle_and_the_mission_replans(
    planner, sensor, motion
):
    """failed(cell): the robot stays, the cell is an obstacle from then on, and the
    mission goes on to cover everything still sensable: on the field with those cells made
    obstacles the path is legal, senses before it enters, and is complete (the verifier)."""
    g = G.rooms(20, 22, 6)
    s = _start(g)
    ghosts = _ghosts(g, s, 14, 3)
    m = Mission(g.shape, s, planner, sensor=sensor, motion=motion)
    fails = _ghost_run(m, g.cells, ghosts)
    assert fails >= 1 and m.result().stats["failed_moves"] == fails
    assert not ghosts & {tuple(c) for c in m.path.tolist()}
    blocked = g.cells.copy()
    for c in ghosts:
        blocked[c] = OBSTACLE
    truth = Grid(blocked)
    r = m.result(grid=truth)
    v = gridcover.verify(truth, r, require_complete=True)
    assert v.ok, str(v)


def test_failed_checks_the_move():
    m = Mission((3, 3), (0, 0), "tracc")
    with pytest.raises(GridcoverError, match="no move is pending"):
        m.failed((0, 1))
    m.observe({c: False for c in m.to_sense()})
    nxt = m.next_move()
    with pytest.raises(GridcoverError, match="but the move is to"):
        m.failed((2, 2))
    m.failed(nxt)
    assert m.position == (0, 0) and m.pending is None and m._buf[nxt[0] * 3 + nxt[1]] == OBSTACLE
    again = m.next_move()
    assert again is not None and again != nxt


class _FlakyRobot:
    """A robot that reads its whole footprint at every cell (not only what it is asked),
    misreads the cells of ``misread`` as free the first time it reads them, and cannot
    enter an obstacle (it says failed())."""

    def __init__(self, cells: np.ndarray, sensor: str, misread: set) -> None:
        self.cells = cells
        self.offsets = gridcover.sensors.parse_sensor(sensor).offsets.tolist()
        self.misread = set(misread)
        self.read: set = set()

    def readings(self, at, asked) -> dict:
        h, w = self.cells.shape
        cells = set(asked) | {
            (at[0] + dr, at[1] + dc)
            for dr, dc in self.offsets
            if 0 <= at[0] + dr < h and 0 <= at[1] + dc < w
        }
        out = {}
        for c in cells:
            first = c not in self.read
            self.read.add(c)
            out[c] = bool(self.cells[c] == OBSTACLE) and not (first and c in self.misread)
        return out

    def run(self, m: Mission) -> None:
        while not m.done:
            m.observe(self.readings(m.position, m.to_sense()))
            nxt = m.next_move()
            if nxt is None:
                break
            if self.cells[nxt] == OBSTACLE:
                m.failed(nxt)
            else:
                m.arrived(nxt)


@pytest.mark.parametrize(
    ("planner", "sensor"), [("tracc", "cross"), ("tracc-plus", "square"), ("lsp", "cross")]
)
def test_a_reading_contradicting_a_sensed_cell_makes_the_obstacle_win_and_the_mission_replan(
    planner, sensor
):
    """Obstacles first misread as free and read right later: the mission replans around
    them, never enters an obstacle, and the run is legal and complete on the true field."""
    g = G.rooms(18, 20, 4)
    obstacles = [tuple(c) for c in np.argwhere(g.cells == OBSTACLE).tolist()]
    rng = np.random.default_rng(5)
    misread = {obstacles[i] for i in rng.choice(len(obstacles), 25, replace=False)}
    m = Mission(g.shape, _start(g), planner, sensor=sensor)
    _FlakyRobot(g.cells, sensor, misread).run(m)
    r = m.result(grid=g)
    assert r.stats.get("contradictions", 0) > 0
    assert all(g.cells[tuple(c)] != OBSTACLE for c in r.path.tolist())
    v = gridcover.verify(g, r, require_complete=True)
    assert v.ok, str(v)
