"""Budgets of a :class:`gridcover.Mission` (issue 14, item 6): ``max_moves``,
``max_seconds`` and the battery (``battery=M``: at most M moves, ending on the start)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import gridcover
import gridcover.generate as G
from gridcover import OBSTACLE, Grid, Mission
from gridcover.errors import InvalidParameterError
from gridcover.journal import JournalError
from gridcover.trace import STEP_DOCK

GRID = G.rooms(20, 24, 1)
START = GRID.default_start()


def _run(m: Mission, grid: Grid = GRID, stop: Callable[[Mission], bool] | None = None) -> Mission:
    """Drive ``m`` with a sensor reading ``grid`` until it is done, or until ``stop(m)``
    after a move was handed out (the move left pending)."""
    while not m.done:
        cs = m.to_sense()
        m.observe({c: bool(grid.cells[c] == OBSTACLE) for c in cs})
        nxt = m.next_move()
        if nxt is None:
            break
        if stop is not None and stop(m):
            return m
        m.arrived(nxt)
    return m


def _base(planner: str = "tracc", sensor: str = "cross") -> gridcover.CoverageResult:
    return _run(Mission(GRID.shape, START, planner, sensor=sensor)).result(grid=GRID)


def _home_length(r: gridcover.CoverageResult, frm: int) -> int:
    """The length of the shortest free 4-neighbour way from path index ``frm`` to the start
    over the grid's free cells (an upper bound on the known-free way)."""
    from collections import deque

    h, w = GRID.shape
    free = GRID.cells != OBSTACLE
    dist = np.full((h, w), -1)
    dist[START] = 0
    q = deque([START])
    while q:
        a, b = q.popleft()
        for da, db in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            x, y = a + da, b + db
            if 0 <= x < h and 0 <= y < w and free[x, y] and dist[x, y] < 0:
                dist[x, y] = dist[a, b] + 1
                q.append((x, y))
    r0, c0 = r.path[frm]
    return int(dist[r0, c0])


def test_max_moves_stops_at_exactly_that_many() -> None:
    base = _base()
    for n in (0, 1, 37):
        m = _run(Mission(GRID.shape, START, "tracc", max_moves=n))
        assert m.done and m.moves == n and m.next_move() is None
        r = m.result(grid=GRID)
        assert r.status == "budget"
        assert np.array_equal(r.path, base.path[: n + 1])  # the planner's moves, cut short
        assert gridcover.verify(GRID, r).ok
    # a budget the run does not reach changes nothing
    r = _run(Mission(GRID.shape, START, "tracc", max_moves=10**6)).result(grid=GRID)
    assert r.status == "complete" and np.array_equal(r.path, base.path)


@pytest.mark.parametrize("battery", [0, 1, 2, 3, 41, 150, 301])
def test_battery_short_returns_to_the_start(battery: int) -> None:
    base = _base()
    m = _run(Mission(GRID.shape, START, "tracc", battery=battery))
    r = m.result(grid=GRID)
    assert r.status == "battery_return"
    assert r.metrics["moves"] <= battery
    if battery >= 41:  # searched only once the bound got tight, not at every move
        assert r.stats["battery_searches"] <= battery // 2
    assert tuple(r.path[-1]) == START and m.position == START
    assert gridcover.verify(GRID, r).ok
    # the planner's moves up to the turn, then the way back (recorded as dock moves)
    back = np.flatnonzero(r.step_kinds == STEP_DOCK)
    turn = int(back[0]) - 1 if back.size else r.path.shape[0] - 1
    assert np.array_equal(r.path[: turn + 1], base.path[: turn + 1])
    assert np.all(r.step_kinds[turn + 1 :] == STEP_DOCK)
    assert r.path.shape[0] - 1 - turn == _home_length(r, turn)  # the shortest way back
    if battery >= 2:
        # it turned back only when the next move would not have left enough for the way back:
        # the way back grows by at most a move, so at most one move of the battery is left
        assert r.metrics["moves"] >= battery - 1  # no move wasted that the bound allowed


def test_battery_large_is_the_unbudgeted_run_then_home() -> None:
    base = _base()
    n = base.path.shape[0]
    r = _run(Mission(GRID.shape, START, "tracc", battery=10**6)).result(grid=GRID)
    assert r.status == "complete"
    assert np.array_equal(r.path[:n], base.path)  # the same coverage run, move for move
    assert r.stats["battery_searches"] == 1  # the bound never tight: only the way home
    assert tuple(r.path[-1]) == START
    assert np.all(r.step_kinds[n:] == STEP_DOCK)
    assert r.path.shape[0] - n == _home_length(base, n - 1)
    assert gridcover.verify(GRID, r).ok
    # the exact battery the run needs is enough; one less is not
    need = r.metrics["moves"]
    r2 = _run(Mission(GRID.shape, START, "tracc", battery=need)).result(grid=GRID)
    assert r2.status == "complete" and np.array_equal(r2.path, r.path)
    r3 = _run(Mission(GRID.shape, START, "tracc", battery=need - 1)).result(grid=GRID)
    assert r3.status == "battery_return" and r3.metrics["moves"] <= need - 1


def test_battery_wide_sensor() -> None:
    m = _run(Mission(GRID.shape, START, "tracc", sensor="square", battery=60))
    r = m.result(grid=GRID)
    assert r.status == "battery_return" and r.metrics["moves"] <= 60
    assert tuple(r.path[-1]) == START
    assert gridcover.verify(GRID, r, sensor="square").ok


def test_failed_move_on_the_way_back() -> None:
    """A move the robot cannot make on the way back: a new way back, still within the
    battery or stopped when it is spent."""
    battery = 80
    m = Mission(GRID.shape, START, "tracc", battery=battery)
    _run(m, stop=lambda m: m._returning and m.moves >= 45)
    assert m.pending is not None and m._returning
    m.failed(m.pending)
    _run(m)
    r = m.result()
    assert r.status == "battery_return" and r.metrics["moves"] <= battery
    assert r.stats["failed_moves"] == 1


def _journalled(tmp_path: Path, battery: int, stop_at: int, pending: bool) -> np.ndarray:
    p = tmp_path / f"m{stop_at}{pending}.db"
    m = Mission(GRID.shape, START, "tracc", journal=p, battery=battery)

    def stop(m: Mission) -> bool:
        return m._returning and m.moves >= stop_at

    _run(m, stop=stop)
    assert m._returning and not m.done  # stopped on the way back
    if not pending:
        assert m.pending is not None
        m.arrived(m.pending)
    m.close()
    again = Mission.resume(p, battery=battery)
    assert again._setup.battery == battery and again._returning
    _run(again)
    r = again.result(grid=GRID)
    assert r.status == "battery_return" and tuple(r.path[-1]) == START
    again.close()
    # the finished journal replays to the same
    done = Mission.resume(p)
    assert done.done and np.array_equal(done.result(grid=GRID).path, r.path)
    return r.path


def test_battery_journal_resumed_mid_return(tmp_path: Path) -> None:
    battery = 120
    whole = _run(Mission(GRID.shape, START, "tracc", battery=battery)).result(grid=GRID).path
    turn = int(
        np.flatnonzero(
            _run(Mission(GRID.shape, START, "tracc", battery=battery)).result().step_kinds
            == STEP_DOCK
        )[0]
    )
    assert turn < battery - 2
    for stop_at, pending in ((turn, True), (turn + 2, False), (battery - 2, True)):
        assert np.array_equal(_journalled(tmp_path, battery, stop_at, pending), whole)


def test_budgets_are_journalled(tmp_path: Path) -> None:
    p = tmp_path / "m.db"
    m = Mission(GRID.shape, START, "tracc", journal=p, max_moves=30, battery=500)
    _run(m, stop=lambda m: m.moves >= 10)
    m.close()
    with pytest.raises(JournalError, match="battery is 500, not 400"):
        Mission.resume(p, battery=400)
    with pytest.raises(JournalError, match="max_moves"):
        Mission.resume(p, max_moves=31)
    again = Mission.resume(p, max_moves=30, battery=500, max_seconds=None)
    _run(again)
    assert again.moves == 30 and again.result().status == "budget"


def test_max_seconds_counts_from_the_journal(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    clock = [1000.0]
    monkeypatch.setattr(time, "time", lambda: clock[0])  # the clock the mission reads
    p = tmp_path / "m.db"
    m = Mission(GRID.shape, START, "tracc", journal=p, max_seconds=100)

    def tick(m: Mission) -> bool:
        clock[0] += 1.0
        return m.moves >= 20

    _run(m, stop=tick)
    m.close()
    n = m.moves
    clock[0] = 1099.5  # the process was down; less than 100 s since the beginning
    again = Mission.resume(p)
    assert again.moves == n and not again.done
    assert again.pending is not None
    again.arrived(again.pending)
    again.observe({c: bool(GRID.cells[c] == OBSTACLE) for c in again.to_sense()})
    clock[0] = 1100.0  # 100 s since the mission began: spent (a new mission's clock: not)
    assert again.next_move() is None and again.result().status == "budget"
    assert again.moves == n + 1
    again.close()
    done = Mission.resume(p)  # the replay takes the journalled times: the same decisions
    assert done.done and done.moves == n + 1 and done.result().status == "budget"
    # max_seconds=0: done before the first move
    m0 = _run(Mission(GRID.shape, START, "tracc", max_seconds=0))
    assert m0.moves == 0 and m0.result().status == "budget"


@pytest.mark.parametrize(
    ("kw", "what"),
    [
        ({"battery": -1}, "battery"),
        ({"battery": 2.5}, "battery"),
        ({"battery": True}, "battery"),
        ({"battery": "10"}, "battery"),
        ({"max_moves": -3}, "max_moves"),
        ({"max_moves": 1.0}, "max_moves"),
        ({"max_seconds": -1}, "max_seconds"),
        ({"max_seconds": math.nan}, "max_seconds"),
        ({"max_seconds": "5"}, "max_seconds"),
    ],
)
def test_bad_budgets(kw: dict[str, Any], what: str) -> None:
    with pytest.raises(InvalidParameterError, match=what) as e:
        Mission(GRID.shape, START, "tracc", **kw)
    assert "\n" not in str(e.value)


def test_drive_takes_the_budgets(tmp_path: Path) -> None:
    """`gridcover drive --battery M` over the JSON-lines protocol: at most M moves, back on
    the start, done with status battery_return (the robot here reads an empty field)."""
    import json
    import subprocess
    import sys

    cmd = [sys.executable, "-m", "gridcover", "drive", "--shape", "6,9", "--start", "0,0",
           "--battery", "14"]  # fmt: skip
    p = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert p.stdin is not None and p.stdout is not None
    at, moves, done = (0, 0), 0, None
    for line in p.stdout:
        msg = json.loads(line)
        if "sense" in msg:
            p.stdin.write(json.dumps({"readings": [[r, c, False] for r, c in msg["sense"]]}))
        elif "move" in msg:
            at, moves = tuple(msg["move"]), moves + 1
            p.stdin.write(json.dumps({"arrived": msg["move"]}))
        elif "done" in msg:
            done = msg["done"]
            break
        else:
            continue
        p.stdin.write("\n")
        p.stdin.flush()
    p.stdin.close()
    p.stdout.close()
    assert p.wait(60) == 0
    assert done is not None and done["status"] == "battery_return"
    assert moves <= 14 and at == (0, 0)
