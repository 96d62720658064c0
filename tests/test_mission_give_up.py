"""A reading left out for good (`give_up=N`, `gridcover drive --give-up N`): a cell asked for
N times and left out of every answer is given up — never entered, sensed as a wall, reported
not scanned with the reason "no reading" — so the mission is `cover()`'s run on the field
with those cells walls, cell for cell (docs/mission.md, "A reading left out for good")."""

from __future__ import annotations

import io
import json
import sys
from pathlib import Path

import numpy as np
import pytest

import gridcover
import gridcover.generate as G
from cli_runner import cli
from gridcover import OBSTACLE, Grid, GridcoverError, Mission
from gridcover.errors import InvalidParameterError
from gridcover.journal import GAVE_UP, read
from gridcover.mission import record

Cell = tuple[int, int]


def _blind(g: Grid, n: int, seed: int) -> set[Cell]:
    """``n`` free cells of ``g`` (not its start) the robot can never read, seeded."""
    free = [tuple(c) for c in np.argwhere(g.cells == 0).tolist() if tuple(c) != g.default_start()]
    rng = np.random.default_rng(seed)
    return {free[k] for k in rng.choice(len(free), n, replace=False).tolist()}


def _drive(m: Mission, cells: np.ndarray, blind: set[Cell]) -> int:
    """The robot loop, with a sensor that never reads ``blind``: it answers each request
    (to_sense, then missing while something is) with all but those; how many answers."""
    answers = 0
    while not m.done:
        need = m.to_sense()
        while need:
            m.observe({c: bool(cells[c] == OBSTACLE) for c in need if c not in blind})
            answers += 1
            need = m.missing()
        nxt = m.next_move()
        if nxt is not None:
            assert nxt not in blind
            m.arrived(nxt)
    return answers


def _walled(g: Grid, cells: set[Cell]) -> Grid:
    out = g.cells.copy()
    for c in cells:
        out[c] = OBSTACLE
    return Grid(out, start=g.default_start())


@pytest.mark.parametrize(
    "planner, sensor",
    [("tracc", "cross"), ("tracc-plus", "disc:2:los"), ("bsa", "square"), ("lsp", "cross")],
)
def test_a_cell_never_read_is_given_up_and_the_run_is_cover_with_it_a_wall(planner, sensor):
    g = G.rooms(14, 16, 6)
    blind = _blind(g, 4, seed=len(planner))
    m = Mission(g.shape, g.default_start(), planner, sensor=sensor, give_up=3)
    _drive(m, g.cells, blind)
    ref = gridcover.cover(_walled(g, blind), g.default_start(), planner, sensor=sensor)
    assert np.array_equal(m.result().path, ref.path)  # cell for cell
    path = {tuple(c) for c in m.result().path.tolist()}
    assert not path & blind  # never entered
    asked = set(m.given_up)
    assert asked and asked <= blind and all(n == 3 for n in m.given_up.values())
    r = m.result()
    un = {tuple(c) for c in r.unsensed.tolist()}
    found = {tuple(c) for c in r.obstacles_found.tolist()}
    assert asked <= un and not asked & found  # not scanned, not an obstacle found
    assert r.status == "incomplete" and r.metrics["coverage"] < 1.0
    # cover()'s result with the given-up cells walls counts them sensed obstacles; the
    # mission's counts them not scanned
    over = gridcover.cover(_walled(g, asked), g.default_start(), planner, sensor=sensor)
    moved = {tuple(c) for c in over.obstacles_found.tolist()} - found
    assert moved and moved <= asked <= un
    assert r.metrics["sensed"] == over.metrics["sensed"] - len(moved)
    assert r.metrics["sensable"] == over.metrics["sensable"]


def test_a_cell_read_before_its_last_ask_is_not_given_up():
    """Left out of two answers, read in the third: with give_up=3 it is read, the run is
    cover()'s on the field itself."""
    g = G.rooms(10, 12, 2)
    blind = _blind(g, 3, seed=1)
    misses: dict[Cell, int] = {}
    m = Mission(g.shape, g.default_start(), "tracc", give_up=3)
    while not m.done:
        need = m.to_sense()
        while need:
            got = {}
            for c in need:
                if c in blind and misses.get(c, 0) < 2:
                    misses[c] = misses.get(c, 0) + 1
                    continue
                got[c] = bool(g.cells[c] == OBSTACLE)
            m.observe(got)
            need = m.missing()
        nxt = m.next_move()
        if nxt is not None:
            m.arrived(nxt)
    assert misses and all(n == 2 for n in misses.values())
    assert not m.given_up
    assert np.array_equal(m.result().path, gridcover.cover(g, g.default_start()).path)


def test_without_give_up_a_missing_reading_is_asked_for_again_and_next_move_refuses():
    m = Mission((4, 5), (0, 0), "tracc")
    for _ in range(10):
        m.observe({c: False for c in m.to_sense() if c != (1, 0)})
    assert m.missing() == [(1, 0)] and not m.given_up
    with pytest.raises(GridcoverError, match="missing readings"):
        m.next_move()


def test_the_robots_own_cell_is_never_given_up():
    m = Mission((4, 5), (0, 0), "tracc", give_up=1)
    for _ in range(4):
        m.observe({c: False for c in m.to_sense() if c != (0, 0)})
    assert m.missing() == [(0, 0)] and not m.given_up


@pytest.mark.parametrize("bad", [0, -1, 1.5, True])
def test_a_bad_give_up_is_a_one_line_error(bad):
    with pytest.raises(InvalidParameterError, match="give_up"):
        Mission((4, 5), (0, 0), give_up=bad)


def test_giving_up_is_journalled_replayed_and_in_the_record(tmp_path: Path):
    g = G.rooms(12, 14, 3)
    blind = _blind(g, 3, seed=5)
    j = tmp_path / "m.db"
    whole = Mission(g.shape, g.default_start(), "tracc", give_up=2)
    _drive(whole, g.cells, blind)
    m = Mission(g.shape, g.default_start(), "tracc", journal=j, give_up=2)
    steps = 0
    while not m.given_up or steps < 3:  # stop a few steps after the first give-up
        need = m.to_sense()
        while need:
            m.observe({c: bool(g.cells[c] == OBSTACLE) for c in need if c not in blind})
            need = m.missing()
        nxt = m.next_move()
        assert nxt is not None
        m.arrived(nxt)
        steps += 1 if m.given_up else 0
    m.close()  # the process goes; a new one resumes
    gave = [e for e in read(j).events if e.kind == GAVE_UP]
    assert gave and all(e.value == 2 for e in gave)
    with pytest.raises(GridcoverError, match="give_up is 2, not 3"):
        Mission.resume(j, give_up=3)
    m = Mission.resume(j, give_up=2)
    assert set(m.given_up) == {divmod(e.cell, g.width) for e in gave}
    _drive(m, g.cells, blind)
    m.close()
    assert np.array_equal(m.result().path, whole.result().path)
    assert m.given_up == whole.given_up
    _, rows = record(j)
    by = {(r.row, r.col): r for r in rows}
    for c in m.given_up:
        assert by[c].status == "unscanned" and by[c].reason.startswith("no reading")
        assert by[c].first_read is None


def test_drive_gives_up_a_cell_the_robot_never_reads(capsys, monkeypatch, tmp_path):
    """Over JSON lines: the robot leaves (1, 2) out of every answer; with --give-up 2 it is
    asked for twice, then given up, named in the "done" line, and the run is cover()'s with
    it a wall; the record says "no reading"."""
    world = np.zeros((3, 4), np.uint8)
    blind = {(1, 2)}
    m = Mission((3, 4), (0, 0), give_up=2)
    lines = []
    while not m.done:
        need = m.to_sense()
        while need:
            readings = [[r, c, False] for r, c in need if (r, c) not in blind]
            lines.append(json.dumps({"readings": readings}))
            m.observe({(r, c): v for r, c, v in readings})
            need = m.missing()
        nxt = m.next_move()
        if nxt is not None:
            lines.append(json.dumps({"arrived": list(nxt)}))
            m.arrived(nxt)
    j = tmp_path / "m.db"
    monkeypatch.setattr(sys, "stdin", io.StringIO("".join(x + "\n" for x in lines)))
    args = ["drive", "--shape", "3,4", "--start", "0,0", "--give-up", "2", "--journal", str(j)]
    code, out, err = cli(capsys, *args)
    assert code == 0, err
    msgs = [json.loads(x) for x in out.splitlines()]
    asks = [msg["sense"] for msg in msgs if "sense" in msg and [1, 2] in msg["sense"]]
    assert len(asks) == 2
    done = msgs[-1]["done"]
    assert done["no_reading"] == [[1, 2]] and done["status"] == "incomplete"
    moves = [tuple(msg["move"]) for msg in msgs if "move" in msg]
    walled = world.copy()
    walled[1, 2] = OBSTACLE
    ref = gridcover.cover(walled, (0, 0))
    assert moves == [tuple(c) for c in ref.path[1:].tolist()]
    code, out, err = cli(capsys, "record", str(j), "--csv", str(tmp_path / "r.csv"))
    assert code == 0, err
    assert "no reading" in (tmp_path / "r.csv").read_text()
