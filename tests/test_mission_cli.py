"""`gridcover drive`, `gridcover resume` and `gridcover record`: the mission over JSON lines,
carried on after its process dies, and its record."""

from __future__ import annotations

import csv
import io
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import gridcover
from cli_runner import cli
from conftest import drive_robot
from gridcover import OBSTACLE, OUTSIDE, Mission

DATA = Path(__file__).parent / "data"
TEN = DATA / "TenByTen.yaml"  # 10x10, 1 m cells, 20 obstacles, 2 cells outside
GRIDCOVER = [sys.executable, "-m", "gridcover"]


def _robot_lines(m: Mission, cells: np.ndarray, ghosts: frozenset = frozenset()) -> list[str]:
    """What a robot reading ``cells`` (and unable to enter ``ghosts``) answers
    ``gridcover drive`` for the mission ``m``, in order (the protocol is deterministic):
    found by running the same mission here."""
    out = []
    while not m.done:
        need = m.to_sense()
        while need:
            readings = [[r, c, bool(cells[r, c] == OBSTACLE)] for r, c in need]
            out.append(json.dumps({"readings": readings}))
            m.observe({(r, c): v for r, c, v in readings})
            need = m.missing()
        nxt = m.next_move()
        if nxt is None:
            break
        if nxt in ghosts:
            out.append(json.dumps({"failed": list(nxt)}))
            m.failed(nxt)
        else:
            out.append(json.dumps({"arrived": list(nxt)}))
            m.arrived(nxt)
    return out


def _drive(capsys, monkeypatch, lines: list[str], *args: str) -> tuple[int, list[dict], str]:
    monkeypatch.setattr(sys, "stdin", io.StringIO("".join(line + "\n" for line in lines)))
    code, out, err = cli(capsys, *args)
    return code, [json.loads(x) for x in out.splitlines()], err


def _files(p: Path) -> dict[str, bytes]:
    return {f.name: f.read_bytes() for f in p.parent.glob(p.name + "*")}


def _ten() -> gridcover.Grid:
    return gridcover.load_map(TEN)


def test_drive_over_a_map_makes_covers_path_in_world_coordinates(capsys, monkeypatch, tmp_path):
    g = _ten()
    ref = gridcover.cover(g, g.default_start(), "tracc")
    robot = _robot_lines(
        Mission(g.shape, g.default_start(), outside=g.cells == OUTSIDE, walls=g.cells == OBSTACLE),
        g.cells,
    )
    j = tmp_path / "m.db"
    code, msgs, err = _drive(capsys, monkeypatch, robot, "drive", str(TEN), "--journal", str(j))
    assert code == 0, err
    head = msgs[0]["mission"]
    assert head["shape"] == [10, 10] and head["start"] == list(g.default_start())
    assert not head["resumed"] and head["journal"] == str(j)
    moves = [m["move"] for m in msgs if "move" in m]
    assert moves == ref.path[1:].tolist()
    xy = [m["xy"] for m in msgs if "move" in m]
    assert np.allclose(xy, gridcover.cell_to_world(ref.path[1:], g))
    asked = [tuple(c) for m in msgs if "sense" in m for c in m["sense"]]
    assert not any(g.cells[c] in (OBSTACLE, OUTSIDE) for c in asked)  # the map's walls: known
    done = msgs[-1]["done"]
    assert done["status"] == ref.status and done["moves"] == ref.metrics["moves"]


def test_drive_answers_a_bad_line_with_an_error_and_the_request_again(capsys, monkeypatch):
    lines = ["not json", '{"arrived": [0, 1]}', '{"readings": [[0, 0]]}']
    code, msgs, err = _drive(
        capsys, monkeypatch, lines, "drive", "--shape", "2,2", "--start", "0,0"
    )
    assert code == 3 and "closed the input" in err
    sense = {"sense": [[0, 0], [0, 1], [1, 0]]}
    assert msgs[1:] == [
        sense,
        {"error": "Expecting value: line 1 column 1 (char 0); the request again follows"},
        sense,
        {"error": 'expected an object with "readings"; the request again follows'},
        sense,
        {"error": '"readings": [0, 0] is not [row, col, obstacle]'},
        sense,
    ]


def test_drive_asks_again_for_readings_left_out(capsys, monkeypatch):
    lines = ['{"readings": [[0, 0, false]]}', '{"readings": [[0, 1, true], [1, 0, false]]}']
    code, msgs, _ = _drive(capsys, monkeypatch, lines, "drive", "--shape", "2,2", "--start", "0,0")
    assert code == 3
    assert msgs[1] == {"sense": [[0, 0], [0, 1], [1, 0]]}
    assert msgs[2] == {"sense": [[0, 1], [1, 0]]}  # the ones not given
    assert msgs[3] == {"move": [1, 0]}


def test_drive_takes_a_failed_move_and_replans(capsys, monkeypatch):
    g = gridcover.generate.rooms(12, 12, 2)
    s = g.default_start()
    ghosts = frozenset({(s[0], s[1] + 1), (s[0] + 1, s[1])} - {s})
    m = Mission(g.shape, s, "tracc")
    robot = _robot_lines(m, g.cells, ghosts)
    assert any('"failed"' in line for line in robot)
    start = f"{s[0]},{s[1]}"
    code, msgs, err = _drive(
        capsys, monkeypatch, robot, "drive", "--shape", "12,12", "--start", start
    )
    assert code == 0, err
    moves = [tuple(x["move"]) for x in msgs if "move" in x]
    assert ghosts & set(moves)  # asked for, refused by the robot, never asked again
    assert all(moves.count(c) == 1 for c in ghosts if c in moves)
    assert msgs[-1]["done"]["moves"] == m.moves == len(moves) - len(ghosts & set(moves))


def test_record_tells_a_cell_the_robot_could_not_enter(capsys, tmp_path):
    g = gridcover.generate.rooms(12, 12, 2)
    s = g.default_start()
    ghost = (s[0], s[1] + 1) if g.cells[s[0], s[1] + 1] == 0 else (s[0] + 1, s[1])
    j = tmp_path / "m.db"
    m = Mission(g.shape, s, journal=j)
    _robot_lines(m, g.cells, frozenset({ghost}))
    assert m.result().stats["failed_moves"] == 1
    code, _, _ = cli(capsys, "record", str(j), "--csv", str(tmp_path / "r.csv"))
    rows = csv.DictReader((tmp_path / "r.csv").read_text().splitlines())
    row = next(r for r in rows if (int(r["row"]), int(r["col"])) == ghost)
    assert code == 0 and row["status"] == "obstacle" and row["source"] == "failed"


def test_a_drive_whose_robot_hangs_up_resumes_to_the_same_run(capsys, monkeypatch, tmp_path):
    g = gridcover.generate.rooms(14, 15, 3)
    s = g.default_start()
    ref = gridcover.cover(g, s, "tracc-plus")
    robot = _robot_lines(Mission(g.shape, s, "tracc-plus"), g.cells)
    j = tmp_path / "m.db"
    args = ("--shape", "14,15", "--start", f"{s[0]},{s[1]}", "-p", "tracc-plus")
    cut = len(robot) // 2
    code, _, err = _drive(capsys, monkeypatch, robot[:cut], "drive", *args, "--journal", str(j))
    assert code == 3 and f"gridcover resume {j}" in err
    before = _files(j)
    code, _, err = cli(capsys, "resume", str(j), "--planner", "bsa")
    assert code == 2 and err.count("\n") == 1 and "planner is tracc-plus, not bsa" in err
    assert _files(j) == before
    # the journal holds every reading and move so far: the robot goes on where it was (what
    # it answers, found on a copy of the journal)
    dry = tmp_path / "dry.db"
    for name, data in before.items():
        (tmp_path / name.replace("m.db", "dry.db")).write_bytes(data)
    rest = _robot_lines(Mission.resume(dry), g.cells)
    code, msgs2, err = _drive(capsys, monkeypatch, rest, "resume", str(j), "-p", "tracc-plus")
    assert code == 0, err
    assert msgs2[0]["mission"]["resumed"] and msgs2[-1]["done"]["status"] == ref.status
    assert np.array_equal(Mission.resume(j).path, ref.path)


def _talk(proc: subprocess.Popen, cells: np.ndarray, stop_after: int | None, rng) -> bool:
    """Be the robot of ``proc`` (a drive or resume): answer until it is done, or kill it
    with SIGKILL a random moment after answer ``stop_after``. Whether it got to the end."""
    assert proc.stdin is not None and proc.stdout is not None
    k = 0
    for line in proc.stdout:
        msg = json.loads(line)
        if "done" in msg:
            return True
        if "sense" in msg:
            out = {"readings": [[r, c, bool(cells[r, c] == OBSTACLE)] for r, c in msg["sense"]]}
        elif "move" in msg:
            out = {"arrived": msg["move"]}
        else:
            continue
        proc.stdin.write(json.dumps(out) + "\n")
        proc.stdin.flush()
        k += 1
        if stop_after is not None and k >= stop_after:
            time.sleep(rng.uniform(0, 0.0005))  # mid-step: reading, planning or committing
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            return False
    return False


def test_a_drive_process_killed_at_random_points_resumes_to_the_uninterrupted_run(tmp_path):
    """SIGKILL `gridcover drive`, then `gridcover resume`, at random steps; the last resume
    runs to the end: the mission's path and result are cover()'s."""
    g = gridcover.generate.rooms(24, 24, 5)
    s = g.default_start()
    ref = gridcover.cover(g, s, "tracc")
    j = tmp_path / "m.db"
    rng = random.Random(14)
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    commands = [
        [*GRIDCOVER, "drive", "--shape", "24,24", "--start", f"{s[0]},{s[1]}", "--journal", str(j)],
        [*GRIDCOVER, "resume", str(j)],
        [*GRIDCOVER, "resume", str(j)],
    ]
    steps = 2 * ref.metrics["moves"]  # about two answers a move
    for n, cmd in enumerate(commands):
        last = n == len(commands) - 1
        with subprocess.Popen(
            cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env=env,
        ) as proc:  # fmt: skip
            stop = None if last else rng.randrange(steps // 4, steps // 2)
            finished = _talk(proc, g.cells, stop, rng)
            if last:
                proc.stdin.close()  # type: ignore[union-attr]
                assert proc.wait() == 0
        assert finished == last
    m = Mission.resume(j)
    assert m.done
    res = m.result(grid=g)
    assert np.array_equal(res.path, ref.path) and res.status == ref.status


def test_resume_refuses_a_damaged_journal_in_one_line(capsys, tmp_path):
    bad = tmp_path / "bad.db"
    bad.write_bytes(b"SQLite format 3\x00" + bytes(range(256)) * 8)
    before = bad.read_bytes()
    code, out, err = cli(capsys, "resume", str(bad))
    assert code == 2 and out == "" and err.startswith("gridcover: error: journal ")
    assert err.count("\n") == 1 and bad.read_bytes() == before
    code, _, err = cli(capsys, "record", str(tmp_path / "none.db"))
    assert code == 2 and "no such file" in err


def _finish(j: Path, g: gridcover.Grid, steps: int | None = None, **kw) -> Mission:
    s = kw.pop("start", g.default_start())
    m = Mission(g.shape, s, journal=j, **kw)
    drive_robot(m, g.cells, steps)
    m.close()
    return m


def test_record_lists_every_cell_scanned_found_and_not_scanned(capsys, tmp_path):
    g = _ten()
    j = tmp_path / "m.db"
    m = _finish(j, g, outside=g.cells == OUTSIDE)
    res = m.result()  # over the mission's own map: every cell not scanned is unsensed
    out_csv, out_geo = tmp_path / "scanned.csv", tmp_path / "scanned.geojson"
    code, out, err = cli(
        capsys,
        "record",
        str(j),
        "--csv",
        str(out_csv),
        "--geojson",
        str(out_geo),
        "--map",
        str(TEN),
    )
    assert code == 0, err
    rows = list(csv.DictReader(out_csv.read_text().splitlines()))
    assert len(rows) == np.count_nonzero(g.cells != OUTSIDE)  # the area, not outside it
    by = {(int(r["row"]), int(r["col"])): r for r in rows}
    found = {tuple(c) for c in res.obstacles_found.tolist()}
    assert {c for c, r in by.items() if r["status"] == "obstacle"} == found
    unsensed = {tuple(c) for c in res.unsensed.tolist()}
    assert {c for c, r in by.items() if r["status"] == "unscanned"} == unsensed
    for c, r in by.items():
        if r["status"] == "unscanned":
            assert r["reason"] and not r["first_read"]
        else:  # read by the robot, from a cell of the path next to it
            assert r["source"] == "sensor" and r["first_read"].endswith("+00:00")
            at = (int(r["read_from_row"]), int(r["read_from_col"]))
            assert at in {tuple(p) for p in res.path.tolist()}
            assert abs(at[0] - c[0]) + abs(at[1] - c[1]) <= 1
    xy = gridcover.cell_to_world(list(by), g)
    assert np.allclose([[float(r["x"]), float(r["y"])] for r in by.values()], xy)
    geo = json.loads(out_geo.read_text())
    assert geo["type"] == "FeatureCollection" and len(geo["features"]) == len(rows)
    assert f"{len(found)} obstacles" in out and "mission done" in out


def test_record_gives_the_reason_a_cell_was_not_scanned(capsys, tmp_path):
    cells = np.zeros((5, 6), np.uint8)
    cells[0, 4] = cells[1, 5] = OBSTACLE  # (0, 5): free, shut in by two walls
    cells[2:5, 0:3] = OBSTACLE  # a solid block: its middle (3, 1) is out of anyone's reach
    g = gridcover.Grid(cells)
    j = tmp_path / "done.db"
    _finish(j, g, start=(0, 0))
    code, out, _ = cli(capsys, "record", str(j), "--csv", str(tmp_path / "a.csv"))
    rows = {
        (int(r["row"]), int(r["col"])): r
        for r in csv.DictReader((tmp_path / "a.csv").read_text().splitlines())
    }
    assert rows[(0, 5)]["status"] == "unscanned" and rows[(0, 5)]["reason"].startswith("enclosed")
    assert rows[(3, 1)]["status"] == "unscanned" and rows[(3, 1)]["reason"].startswith("out of")
    assert rows[(2, 1)]["status"] == "obstacle" and rows[(0, 0)]["read_from_row"] == "0"
    half = tmp_path / "half.db"
    _finish(half, g, start=(0, 0), steps=3)
    code, out, _ = cli(capsys, "record", str(half), "--csv", str(tmp_path / "b.csv"))
    assert code == 0 and "not finished" in out
    rows = {
        (int(r["row"]), int(r["col"])): r
        for r in csv.DictReader((tmp_path / "b.csv").read_text().splitlines())
    }
    assert rows[(4, 5)]["reason"] == "not reached yet: the mission is not finished"


def test_drive_checks_its_options_before_anything(capsys, tmp_path):
    code, _, err = cli(capsys, "drive", "--shape", "4,4")
    assert code == 2 and "--start" in err
    code, _, err = cli(capsys, "drive", str(TEN), "--shape", "4,4")
    assert code == 2 and "not both" in err
    code, _, err = cli(
        capsys, "drive", "--shape", "4,4", "--start", "0,0", "-p", "bsa", "--motion", "8"
    )
    assert code == 2 and "motion 8" in err
    j = tmp_path / "x.db"
    j.write_text("mine")
    code, _, err = cli(capsys, "drive", "--shape", "4,4", "--start", "0,0", "--journal", str(j))
    assert code == 2 and "exists" in err and j.read_text() == "mine"


@pytest.mark.parametrize("walls", [True, False])
def test_resume_checks_the_map_it_is_given(capsys, monkeypatch, tmp_path, walls):
    j = tmp_path / "m.db"
    lines = ['{"readings": [[0, 0, false], [0, 1, false], [1, 0, false]]}']
    extra = [] if walls else ["--no-walls"]
    code, _, _ = _drive(capsys, monkeypatch, lines, "drive", str(TEN), "--journal", str(j), *extra)
    assert code == 3
    code, _, err = _drive(capsys, monkeypatch, [], "resume", str(j), "--map", str(TEN), *extra)
    assert code == 3, err  # agrees (and the robot has gone again)
    other = ["--no-walls"] if walls else []
    code, _, err = _drive(capsys, monkeypatch, [], "resume", str(j), "--map", str(TEN), *other)
    assert code == 2 and "walls mask" in err


def test_an_empty_journal_is_a_one_line_error_that_says_it_never_started(capsys, tmp_path):
    """A 0-byte file (what a process killed while making its journal left, before journals
    were made whole under a temporary name): resume and record refuse it in one line, exit
    2, and leave it as it was, with no SQLite file beside it."""
    j = tmp_path / "m.db"
    j.write_bytes(b"")
    for cmd in ("resume", "record"):
        code, out, err = cli(capsys, cmd, str(j))
        assert code == 2 and out == "", err
        assert err.count("\n") == 1 and "is empty: its mission never started" in err
        assert sorted(f.name for f in tmp_path.iterdir()) == ["m.db"] and j.read_bytes() == b""


KILLED_IN_CREATE = r"""
import os, signal, sys
import gridcover.journal as J
from gridcover import Mission

def die(*a):  # the process dies the instant before the whole file gets its name
    os.kill(os.getpid(), signal.SIGKILL)

J.os.link = die
Mission((3, 4), (0, 0), journal=sys.argv[1])
"""


def test_a_drive_killed_while_making_its_journal_leaves_no_journal(capsys, monkeypatch, tmp_path):
    """Killed with SIGKILL while making its journal, after the file is written and before
    it has its name: there is no journal at that name (only the temporary file, a dotted
    name with ".new"), so `gridcover drive` starts the same mission again on it."""
    j = tmp_path / "m.db"
    proc = subprocess.run([sys.executable, "-c", KILLED_IN_CREATE, str(j)], timeout=120)
    assert proc.returncode == -signal.SIGKILL
    assert not j.exists()
    left = [f.name for f in tmp_path.iterdir()]
    assert len(left) == 1 and left[0].startswith(".m.db.") and left[0].endswith(".new")
    world = np.zeros((3, 4), np.uint8)
    world[1, 2] = OBSTACLE
    robot = _robot_lines(Mission((3, 4), (0, 0)), world)
    code, msgs, err = _drive(
        capsys, monkeypatch, robot, "drive", "--shape", "3,4", "--start", "0,0", "--journal", str(j)
    )
    assert code == 0 and msgs[-1]["done"]["moves"] == 8, err
    assert Mission.resume(j).done
    assert j.stat().st_mode & 0o777 == 0o644  # readable by others, as a file made with open()
