"""The mission journal: a mission stopped at any point and resumed makes the uninterrupted
run; a damaged journal is a one-line error (the file left as it was) or a correct resume,
never a wrong path."""

from __future__ import annotations

import os
import random
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import gridcover
import gridcover.generate as G
from conftest import drive_robot
from gridcover import OBSTACLE, GridcoverError, Mission
from gridcover.journal import ARRIVED, MOVE, READING, SCHEMA, Journal, JournalError, read


def _grid() -> gridcover.Grid:
    return G.rooms(12, 14, 1)


def _run(m: Mission, cells: np.ndarray, steps: int | None = None, asked=None) -> None:
    """Drive ``m`` with the truth ``cells`` (``steps`` moves at most); the cells asked for go
    to ``asked``."""
    k = 0
    while not m.done and (steps is None or k < steps):
        cs = m.to_sense()
        if asked is not None:
            asked.extend(cs)
        m.observe({c: bool(cells[c] == OBSTACLE) for c in cs})
        nxt = m.next_move()
        if nxt is not None:
            m.arrived(nxt)
        k += 1


def _files(p: Path) -> dict[str, bytes]:
    return {f.name: f.read_bytes() for f in p.parent.glob(p.name + "*")}


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> tuple[Path, gridcover.CoverageResult]:
    """A journal of a whole mission, closed (one file), and cover()'s result."""
    g = _grid()
    p = tmp_path_factory.mktemp("journal") / "done.db"
    m = Mission(g.shape, g.default_start(), "tracc", journal=p)
    _run(m, g.cells)
    return p, gridcover.cover(g, g.default_start(), "tracc")


def test_the_journal_holds_every_reading_and_move_in_order(finished):
    p, ref = finished
    c = read(p)
    assert c.mission["planner"] == "tracc" and c.mission["shape"] == [12, 14]
    kinds = [e.kind for e in c.events]
    moves = [e.cell for e in c.events if e.kind == MOVE]
    w = 14
    assert moves == [r * w + col for r, col in ref.path[1:].tolist()]
    assert kinds.count(ARRIVED) == len(moves)
    readings = {e.cell for e in c.events if e.kind == READING}
    assert len(readings) == kinds.count(READING)  # each cell read once
    assert kinds[-1] == 5  # DONE


def test_a_finished_journal_resumes_done_with_the_same_result(finished):
    p, ref = finished
    before = _files(p)
    m = Mission.resume(p)
    assert m.done and m.next_move() is None and m.to_sense() == []
    assert np.array_equal(m.result().path, ref.path)
    assert _files(p) == before  # a done mission writes nothing; reading creates no files


def test_a_mission_stopped_after_any_step_resumes_to_the_same_run(tmp_path):
    """A snapshot of the journal after each step (what a process killed there leaves,
    its write-ahead log included, the index not) resumes to cover()'s run; readings the
    journal holds are not asked for again, and the unconfirmed move is handed out again."""
    g = G.rooms(9, 10, 2)
    ref = gridcover.cover(g, g.default_start(), "tracc-plus")
    live = tmp_path / "live.db"
    m = Mission(g.shape, g.default_start(), "tracc-plus", journal=live)
    snaps = []
    k = 0
    while not m.done:
        m.observe({c: bool(g.cells[c] == OBSTACLE) for c in m.to_sense()})
        nxt = m.next_move()
        snap = tmp_path / f"s{k}.db"
        for f in live.parent.glob("live.db*"):
            if not f.name.endswith("-shm"):
                shutil.copy(f, tmp_path / f.name.replace("live.db", snap.name))
        snaps.append((snap, nxt))
        if nxt is not None:
            m.arrived(nxt)
        k += 1
    assert len(snaps) == ref.metrics["moves"] + 1
    picks = sorted(set(range(0, len(snaps), max(1, len(snaps) // 25))) | {len(snaps) - 1})
    for snap, nxt in (snaps[i] for i in picks):
        journalled = {e.cell for e in read(snap).events if e.kind == READING}
        r = Mission.resume(snap)
        assert r.pending == nxt and r.next_move() == nxt  # handed out again
        asked: list = []
        _run(r, g.cells, asked=asked)
        assert not set(asked) & {divmod(i, 10) for i in journalled}
        assert np.array_equal(r.result().path, ref.path)


# -- killed for real ---------------------------------------------------------------------------

VICTIM = """
import sys
import gridcover.generate as G
from gridcover import Mission

planner, sensor, path, mode, ghosts = sys.argv[1:6]
g = G.rooms(40, 40, 7)
cells = g.cells
if mode == "new":
    m = Mission(g.shape, g.default_start(), planner, sensor=sensor, journal=path)
else:
    m = Mission.resume(path)
print("ready", flush=True)
while not m.done:
    m.observe({c: bool(cells[c] == 1) for c in m.to_sense()})
    nxt = m.next_move()
    if nxt is None:
        break
    if ghosts == "1" and (nxt[0] * 7 + nxt[1] * 13) % 29 == 0:
        m.failed(nxt)  # a cell the robot cannot enter
    else:
        m.arrived(nxt)
print("done", flush=True)
"""


def _ghost(cell: tuple[int, int]) -> bool:
    """The victim's ghost cells (free, but its robot cannot enter them)."""
    return (cell[0] * 7 + cell[1] * 13) % 29 == 0


def _ghost_reference(g: gridcover.Grid, planner: str, sensor: str) -> gridcover.CoverageResult:
    """The uninterrupted run of the victim's robot that cannot enter its ghost cells."""
    m = Mission(g.shape, g.default_start(), planner, sensor=sensor)
    drive_robot(m, g.cells, fails=lambda _, c: _ghost(c))
    assert m.result().stats["failed_moves"] > 0
    return m.result(grid=g)


@pytest.mark.parametrize(
    ("planner", "sensor", "ghosts"),
    [("tracc", "cross", False), ("tracc-plus", "disc:2:los", True), ("bsa", "square", True)],
)
def test_a_mission_killed_at_random_points_resumes_to_the_uninterrupted_run(
    tmp_path, planner, sensor, ghosts
):
    """SIGKILL a mission's process at a random moment, resume it in a new process, kill
    that too, three times; then carry it on here: the path and result are those of the run
    never interrupted (cover()'s; with cells the robot cannot enter, the mission's own)."""
    g = G.rooms(40, 40, 7)
    if ghosts:
        ref = _ghost_reference(g, planner, sensor)
    else:
        ref = gridcover.cover(g, g.default_start(), planner, sensor=sensor)
    p = tmp_path / "m.db"
    rng = random.Random(f"{planner}-{sensor}")
    env = dict(os.environ, PYTHONHASHSEED="0")
    killed = 0
    records = 0
    for mode in ("new", "resume", "resume"):
        proc = subprocess.Popen(
            [sys.executable, "-c", VICTIM, planner, sensor, str(p), mode, str(int(ghosts))],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        assert proc.stdout is not None
        assert proc.stdout.readline().strip() == "ready", proc.stderr.read() if proc.stderr else ""
        time.sleep(rng.uniform(0.0, 0.08))
        proc.send_signal(signal.SIGKILL)
        out, _ = proc.communicate()
        killed += proc.returncode == -signal.SIGKILL and "done" not in out
        n = read(p).seq
        assert n >= records  # what was committed stays committed
        records = n
    m = Mission.resume(p)
    drive_robot(m, g.cells, fails=(lambda _, c: _ghost(c)) if ghosts else None)
    assert killed >= 1  # at least one kill landed in the middle of the mission
    res = m.result(grid=g)
    assert np.array_equal(res.path, ref.path) and res.status == ref.status
    assert res.metrics["coverage"] == ref.metrics["coverage"]


# -- damaged journals ----------------------------------------------------------------------------


def _resume_checked(p: Path, g: gridcover.Grid, ref: gridcover.CoverageResult) -> str:
    """Resume the (maybe damaged) journal ``p``: a one-line error that leaves it as it was,
    or a mission that ends on cover()'s path. Which, as ``"error"`` or ``"resumed"``."""
    before = _files(p)
    try:
        m = Mission.resume(p)
    except GridcoverError as e:
        assert "\n" not in str(e) and str(p) in str(e)
        after = _files(p)
        assert after.get(p.name) == before.get(p.name)
        assert all(after.get(k) == v for k, v in before.items())
        return "error"
    _run(m, g.cells)
    assert np.array_equal(m.result().path, ref.path)
    m.close()
    return "resumed"


def test_a_truncated_journal_is_an_error_or_resumes_correctly(finished, tmp_path):
    src, ref = finished
    data = src.read_bytes()
    rng = np.random.default_rng(1)
    seen = set()
    for k, n in enumerate([0, 50, 100, 4096, *rng.integers(1, len(data), 20).tolist()]):
        p = tmp_path / f"t{k}.db"
        p.write_bytes(data[:n])
        seen.add(_resume_checked(p, _grid(), ref))
    assert "error" in seen


def test_flipped_bytes_in_a_journal_are_an_error_or_resume_correctly(finished, tmp_path):
    src, ref = finished
    data = src.read_bytes()
    rng = np.random.default_rng(2)
    seen = []
    for k in range(40):
        b = bytearray(data)
        for off in rng.integers(0, len(b), 1 + k % 3).tolist():
            b[off] ^= int(rng.integers(1, 256))
        p = tmp_path / f"f{k}.db"
        p.write_bytes(bytes(b))
        seen.append(_resume_checked(p, _grid(), ref))
    assert "error" in seen


def test_flipped_bytes_in_the_write_ahead_log_lose_steps_not_the_path(tmp_path):
    """A process killed mid-mission leaves its last steps in the write-ahead log. Damage
    there: SQLite drops the log from the damaged frame on (its checksums), the journal ends
    earlier, and the mission still resumes to the same run."""
    g = _grid()
    ref = gridcover.cover(g, g.default_start(), "tracc")
    live = tmp_path / "live.db"
    m = Mission(g.shape, g.default_start(), "tracc", journal=live)
    _run(m, g.cells, steps=60)
    wal = live.with_name("live.db-wal").read_bytes()
    base = live.read_bytes()
    assert len(wal) > 0
    rng = np.random.default_rng(3)
    for k in range(15):
        p = tmp_path / f"w{k}.db"
        p.write_bytes(base)
        b = bytearray(wal)
        off = int(rng.integers(0, len(b)))
        b[off] ^= 0x5A
        p.with_name(p.name + "-wal").write_bytes(bytes(b))
        _resume_checked(p, g, ref)
    m.close()


def _edited(src: Path, dst: Path, sql: str, *args) -> Path:
    shutil.copy(src, dst)
    con = sqlite3.connect(dst)
    con.execute(sql, args)
    con.commit()
    con.close()
    return dst


def test_a_journal_of_another_version_or_format_is_refused(finished, tmp_path):
    src, _ = finished
    old = _edited(src, tmp_path / "v.db", "UPDATE meta SET value='0.0.1' WHERE key='gridcover'")
    before = _files(old)
    with pytest.raises(JournalError, match=r"written by gridcover 0\.0\.1"):
        Mission.resume(old)
    assert _files(old) == before
    fmt = _edited(src, tmp_path / "f.db", "UPDATE meta SET value='x/9' WHERE key='schema'")
    with pytest.raises(JournalError, match=f"format 'x/9', this gridcover reads '{SCHEMA}'"):
        Mission.resume(fmt)
    row = _edited(src, tmp_path / "r.db", "UPDATE events SET value=1-value WHERE seq=7")
    with pytest.raises(JournalError, match="record 7 fails its check"):
        Mission.resume(row)
    gone = _edited(src, tmp_path / "g.db", "DELETE FROM events WHERE seq=3")
    with pytest.raises(JournalError, match="record 3"):
        Mission.resume(gone)
    params = _edited(
        src,
        tmp_path / "p.db",
        "UPDATE meta SET value=replace(value, 'tracc', 'bsa') WHERE key='mission'",
    )
    with pytest.raises(JournalError, match="damaged: the parameters fail their checksum"):
        Mission.resume(params)


def test_files_that_are_not_journals_are_refused(tmp_path):
    with pytest.raises(JournalError, match="no such file"):
        Mission.resume(tmp_path / "nope.db")
    text = tmp_path / "notes.db"
    text.write_text("not a database, just notes\n" * 200)
    with pytest.raises(JournalError, match="not a readable gridcover journal"):
        Mission.resume(text)
    other = tmp_path / "other.db"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE t(x)")
    con.commit()
    con.close()
    with pytest.raises(JournalError, match="not a gridcover journal"):
        Mission.resume(other)


def test_a_new_mission_never_overwrites_a_file(finished):
    src, _ = finished
    before = _files(src)
    with pytest.raises(JournalError, match="exists: resume it"):
        Mission((12, 14), (0, 0), "tracc", journal=src)
    assert _files(src) == before


def test_resume_checks_the_parameters_it_is_given(finished):
    src, _ = finished
    before = _files(src)
    g = _grid()
    m = Mission.resume(src, shape=(12, 14), planner="tracc", params={"sweep": "nearest"})
    assert m.done
    for kw, match in [
        ({"planner": "bsa"}, "planner is tracc, not bsa"),
        ({"shape": (12, 15)}, r"shape is \(12, 14\), not \(12, 15\)"),
        ({"start": (5, 5)}, "start is"),
        ({"sensor": "square"}, "sensor is cross, not square"),
        ({"motion": 8}, "motion is 4, not 8"),
        ({"params": {"sweep": "list"}}, "parameter sweep is 'nearest', not 'list'"),
        ({"outside": g.cells == OBSTACLE}, "its outside mask is not the one given"),
    ]:
        with pytest.raises(JournalError, match=match):
            Mission.resume(src, **kw)
    assert _files(src) == before


def test_a_second_writer_is_refused(tmp_path):
    g = _grid()
    p = tmp_path / "two.db"
    a = Mission(g.shape, g.default_start(), "tracc", journal=p)
    _run(a, g.cells, steps=5)
    b = Mission.resume(p)
    _run(b, g.cells, steps=2)
    with pytest.raises(JournalError, match="another process has written to it"):
        _run(a, g.cells, steps=2)


def test_the_journal_writes_one_transaction_a_step(tmp_path):
    p = tmp_path / "j.db"
    j = Journal.create(p, {"x": 1}, "v")
    j.write([(READING, 4, 1, 0, 1.5), (MOVE, 1, 0, 0, 1.5)])
    j.write([])
    j.close()
    c = read(p)
    assert [(e.seq, e.kind, e.cell, e.value) for e in c.events] == [(1, 1, 4, 1), (2, 2, 1, 0)]
    assert c.mission == {"x": 1} and c.version == "v" and not c.durable


def test_failed_moves_and_contradictions_replay_from_the_journal(tmp_path):
    """A robot that misreads and cannot enter obstacles: a snapshot of the journal after
    any step, resumed with the robot as it was then (which goes on with the move handed
    out), ends on the uninterrupted run's path (the failed moves and the contradictions
    are journalled and replayed alike)."""
    import copy

    from test_mission import _FlakyRobot

    g = G.rooms(14, 16, 4)
    obstacles = [tuple(c) for c in np.argwhere(g.cells == OBSTACLE).tolist()]
    misread = set(obstacles[::3])
    live = tmp_path / "live.db"
    m = Mission(g.shape, g.default_start(), "tracc-plus", journal=live)
    robot = _FlakyRobot(g.cells, "cross", misread)
    snaps = []
    k = 0
    while not m.done:
        m.observe(robot.readings(m.position, m.to_sense()))
        nxt = m.next_move()
        if k % 9 == 0:
            snap = tmp_path / f"s{k}.db"
            for f in live.parent.glob("live.db*"):
                if not f.name.endswith("-shm"):
                    shutil.copy(f, tmp_path / f.name.replace("live.db", snap.name))
            snaps.append((snap, copy.deepcopy(robot)))
        if nxt is None:
            break
        if g.cells[nxt] == OBSTACLE:
            m.failed(nxt)
        else:
            m.arrived(nxt)
        k += 1
    stats = m.result().stats
    assert stats["failed_moves"] > 0 and stats["contradictions"] > 0
    for snap, bot in snaps:
        r = Mission.resume(snap)
        nxt = r.next_move()  # the move handed out before the snapshot, again: as then
        if nxt is not None:
            if g.cells[nxt] == OBSTACLE:
                r.failed(nxt)
            else:
                r.arrived(nxt)
        bot.run(r)
        assert np.array_equal(r.path, m.path), snap.name


def test_a_flip_in_a_young_journals_log_resumes_from_an_earlier_step(tmp_path: Path) -> None:
    """The tables reach the main file when the journal is made, so damage in the log of a
    journal never checkpointed since loses steps, not the journal (found by the fuzz of
    tests/test_mission_crash.py: the flip below once gave "not a gridcover journal")."""
    g = G.rooms(12, 14, 4)
    live = tmp_path / "live.db"
    m = Mission(g.shape, g.default_start(), "tracc-plus", journal=live)
    for _ in range(4):
        m.observe({c: bool(g.cells[c] == OBSTACLE) for c in m.to_sense()})
        nxt = m.next_move()
        assert nxt is not None
        m.arrived(nxt)
    p = tmp_path / "young.db"
    shutil.copy(live, p)
    wal = bytearray(live.with_name("live.db-wal").read_bytes())
    wal[32 + 24 + 100] ^= 0xFF  # a byte of the log's first frame
    p.with_name("young.db-wal").write_bytes(bytes(wal))
    r = Mission.resume(p)
    assert r.moves <= 4
    m.close()
