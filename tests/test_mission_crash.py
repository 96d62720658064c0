"""Crash tests of the mission journal (issue 14's reliability targets; docs/mission.md,
"Crash tests"):

* kill-and-resume: real `gridcover drive` processes of three planners' missions killed
  with SIGKILL at 50 seeded-random points, in their start-up or in the middle of a step,
  each carried on with `gridcover resume` (or `drive` again if it died before its journal
  existed; killed again, and again), end on the uninterrupted run's path — and 60 more
  kills of processes forked from a warmed-up gridcover;
* the journal under fuzzing: truncated or byte-flipped journals (the main file and the
  write-ahead log) are a clean one-line error that leaves the files as they were, or resume
  to the uninterrupted run's path, never to another.
"""

from __future__ import annotations

import contextlib
import json
import os
import random
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np
import pytest

import gridcover
import gridcover.generate as G
from conftest import drive_robot
from gridcover import OBSTACLE, GridcoverError, Mission
from gridcover.journal import MOVE, READING, read

Cell = tuple[int, int]

# -- kill-and-resume ------------------------------------------------------------------------------

#: The three missions: planner, sensor, the field's seed, whether the robot has cells it
#: cannot enter (it answers "failed"), how many kill points.
MISSIONS = [
    ("tracc", "cross", 3, False, 17),
    ("tracc-plus", "disc:2:los", 5, False, 17),
    ("bsa", "square", 7, True, 16),
]
#: More kill points on other fields, in processes forked from a warmed-up `gridcover`
#: process (ZYGOTE): the same `gridcover.cli.main` without the interpreter's start-up, so
#: many more kills in little time, beside the 50 of MISSIONS in the real executable.
FORKED = [
    ("tracc", "cross", 11, False, 20),
    ("tracc-plus", "disc:2:los", 13, False, 20),
    ("bsa", "square", 17, True, 20),
]
SHAPE = (16, 18)

#: A process that has imported gridcover and run a small mission of each planner (its
#: kernels loaded), then forks one child a request: the child takes the pipes passed with
#: the request as its standard input, output and error and runs `gridcover ARGV`
#: (gridcover.cli.main) as the console script does, then exits with its status. The
#: parent tells the child's pid, and reaps it when asked.
ZYGOTE = r"""
import json, os, socket, sys
import gridcover.cli
from gridcover.mission import Mission

for planner, sensor in json.loads(sys.argv[2]):
    m = Mission((6, 7), (0, 0), planner, sensor=sensor)
    while not m.done:
        m.observe({c: False for c in m.to_sense()})
        nxt = m.next_move()
        if nxt is not None:
            m.arrived(nxt)
ctl = socket.socket(fileno=int(sys.argv[1]))
ctl.send(b'{"ready": true}')
while True:
    msg, fds, _, _ = socket.recv_fds(ctl, 1 << 16, 3)
    if not msg:
        break
    req = json.loads(msg)
    if "wait" in req:
        _, status = os.waitpid(req["wait"], 0)
        ctl.send(json.dumps({"code": os.waitstatus_to_exitcode(status)}).encode())
        continue
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:
        ctl.close()
        for n, fd in enumerate(fds):
            os.dup2(fd, n)
            os.close(fd)
        sys.stdin = open(0, "r", closefd=False)
        sys.stdout = open(1, "w", closefd=False)
        sys.stderr = open(2, "w", closefd=False)
        code = 0
        try:
            gridcover.cli.main(req["argv"])
        except SystemExit as e:
            code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    for fd in fds:
        os.close(fd)
    ctl.send(json.dumps({"pid": pid}).encode())
"""

GRIDCOVER = Path(sys.executable).with_name("gridcover")


class Child:
    """A `gridcover drive` or `resume` process: its standard input and output, SIGKILL, wait."""

    stdin: IO[str]
    stdout: IO[str]
    real: bool

    def kill(self) -> None:
        raise NotImplementedError

    def wait(self) -> int:
        raise NotImplementedError


class RealChild(Child):
    def __init__(self, argv: list[str], err: Path) -> None:
        cmd = [str(GRIDCOVER)] if GRIDCOVER.exists() else [sys.executable, "-m", "gridcover"]
        with err.open("w") as fe:
            self.proc = subprocess.Popen(
                [*cmd, *argv], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=fe, text=True
            )
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.stdin, self.stdout, self.real = self.proc.stdin, self.proc.stdout, True

    def kill(self) -> None:
        self.proc.send_signal(signal.SIGKILL)

    def wait(self) -> int:
        code = self.proc.wait()
        self.stdin.close() if not self.stdin.closed else None
        self.stdout.close()
        return code


class Zygote:
    """The forking `gridcover` process (ZYGOTE), started once."""

    def __init__(self, warm: list[tuple[str, str]], err: Path) -> None:
        ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        with err.open("w") as fe:
            self.proc = subprocess.Popen(
                [sys.executable, "-c", ZYGOTE, str(theirs.fileno()), json.dumps(warm)],
                pass_fds=[theirs.fileno()],
                stdin=subprocess.DEVNULL,
                stdout=fe,
                stderr=fe,
            )
        theirs.close()
        self.ctl = ours
        self.lock = threading.Lock()
        assert json.loads(self._recv()) == {"ready": True}, err.read_text()
        self.live: set[int] = set()

    def _recv(self) -> bytes:
        msg = self.ctl.recv(1 << 16)
        assert msg, "the zygote died"
        return msg

    def spawn(self, argv: list[str], err: Path) -> ForkedChild:
        in_r, in_w = os.pipe()
        out_r, out_w = os.pipe()
        fe = os.open(err, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        with self.lock:
            socket.send_fds(self.ctl, [json.dumps({"argv": argv}).encode()], [in_r, out_w, fe])
            pid = int(json.loads(self._recv())["pid"])
        for fd in (in_r, out_w, fe):
            os.close(fd)
        self.live.add(pid)
        return ForkedChild(self, pid, os.fdopen(in_w, "w"), os.fdopen(out_r, "r"))

    def reap(self, pid: int) -> int:
        with self.lock:
            self.ctl.send(json.dumps({"wait": pid}).encode())
            code = int(json.loads(self._recv())["code"])
        self.live.discard(pid)
        return code

    def close(self) -> None:
        for pid in list(self.live):  # a test that failed half-way: its children, by pid
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
            self.reap(pid)
        self.ctl.close()
        self.proc.wait(timeout=30)


class ForkedChild(Child):
    def __init__(self, z: Zygote, pid: int, stdin: IO[str], stdout: IO[str]) -> None:
        self.z, self.pid, self.stdin, self.stdout, self.real = z, pid, stdin, stdout, False

    def kill(self) -> None:
        os.kill(self.pid, signal.SIGKILL)  # a zombie until reaped: the pid is not reused

    def wait(self) -> int:
        code = self.z.reap(self.pid)
        for f in (self.stdin, self.stdout):
            with contextlib.suppress(BrokenPipeError):
                f.close()
        return code


KINDS = ("sense", "readings", "move", "arrival", "start")
#: where a kill lands, from the robot's side: "sense" — a request for readings came, not
#: answered; "readings" — the answer (all the readings, or part) sent, gridcover observing,
#: planning, committing; "move" — a move came, not confirmed (the robot drove there or not);
#: "arrival" — "arrived" or "failed" sent, gridcover taking it; "start" — a resumed process
#: checking and replaying the journal, before its first line.


@dataclass
class Kill:
    kind: str
    at: int  # the robot's message count (over all processes) to kill at; for "start" unused
    delay: float  # seconds to wait before SIGKILL ("readings", "arrival", "start")
    drove: bool  # "move": whether the robot got there before gridcover died


@dataclass
class Robot:
    """The robot: reads the field's truth, drives, and may be unable to enter ``ghosts``."""

    cells: np.ndarray
    ghosts: frozenset[Cell]
    rng: random.Random
    pos: Cell
    split: bool = False  # answer a request for several readings in two lines, at times
    trail: list[Cell] = field(default_factory=list)  # the cells it stood on, in order
    received: int = 0  # gridcover's lines after the header, over all processes
    asked: list[Cell] = field(default_factory=list)  # the cells of this process's requests
    moves_seen: list[Cell] = field(default_factory=list)
    landed: str = ""  # where the last kill landed (KINDS)

    def __post_init__(self) -> None:
        self.trail.append(self.pos)

    def _send(self, child: Child, msg: dict[str, Any]) -> None:
        child.stdin.write(json.dumps(msg) + "\n")
        child.stdin.flush()

    def talk(self, child: Child, kill: Kill | None) -> dict[str, Any] | None:
        """Answer ``child`` (its header read already) until it is done — its "done" — or
        kill it at ``kill`` (``None`` then)."""
        self.asked = []
        for line in child.stdout:
            msg = json.loads(line)
            self.received += 1
            here = kill is not None and self.received >= kill.at
            if "done" in msg:
                assert kill is None, "the mission ended before its kill point"
                return dict(msg["done"])
            if "sense" in msg:
                need = [(int(r), int(c)) for r, c in msg["sense"]]
                self.asked.extend(need)
                if here and kill is not None and kill.kind == "sense":
                    self._kill(child, 0.0, "sense")
                    return None
                if self.split and len(need) > 1 and self.rng.random() < 0.3:
                    need = need[: self.rng.randrange(1, len(need))]  # the rest: asked again
                self._send(
                    child,
                    {"readings": [[r, c, bool(self.cells[r, c] == OBSTACLE)] for r, c in need]},
                )
                if here and kill is not None:
                    self._kill(child, kill.delay, "readings")
                    return None
            elif "move" in msg:
                cell = (int(msg["move"][0]), int(msg["move"][1]))
                self.moves_seen.append(cell)
                # a 4-neighbour of where the robot is — or where it is, the move handed out
                # again after it drove there and gridcover died before taking its "arrived"
                assert abs(cell[0] - self.pos[0]) + abs(cell[1] - self.pos[1]) <= 1, (cell, self)
                if here and kill is not None and kill.kind == "move":
                    if kill.drove and cell not in self.ghosts:
                        self._go(cell)
                    self._kill(child, 0.0, "move")
                    return None
                if cell in self.ghosts:
                    self._send(child, {"failed": list(cell)})
                else:
                    self._go(cell)
                    self._send(child, {"arrived": list(cell)})
                if here and kill is not None:
                    self._kill(child, kill.delay, "arrival")
                    return None
            else:
                raise AssertionError(f"unexpected line from gridcover: {msg}")
        raise AssertionError("gridcover's output ended before the mission did")

    def _go(self, cell: Cell) -> None:
        if cell != self.pos:
            self.pos = cell
            self.trail.append(cell)

    def _kill(self, child: Child, delay: float, where: str) -> None:
        self.landed = where
        if delay:
            time.sleep(delay)
        child.kill()


def _ghosts(g: gridcover.Grid) -> frozenset[Cell]:
    s = g.default_start()
    return frozenset(
        (r, c)
        for r, c in np.argwhere(g.cells != OBSTACLE).tolist()
        if (r * 7 + c * 13) % 29 == 0 and (r, c) != s
    )


def _mission_reference(
    g: gridcover.Grid, planner: str, sensor: str, ghosts: frozenset[Cell]
) -> gridcover.CoverageResult:
    """The uninterrupted mission, here in this process (and the kernels compiled for the
    child processes' cache)."""
    m = Mission(g.shape, g.default_start(), planner, sensor=sensor)
    drive_robot(m, g.cells, fails=lambda _, c: c in ghosts)
    return m.result(grid=g)


def _header(child: Child) -> dict[str, Any]:
    line = child.stdout.readline()
    assert line, "gridcover wrote nothing"
    return dict(json.loads(line)["mission"])


@dataclass
class Chain:
    """One mission: the uninterrupted drive, then a drive killed and resumed until done."""

    planner: str
    sensor: str
    seed: int
    with_ghosts: bool
    kills: int
    tmp: Path
    zygote: Zygote | None  # None: every process is the real `gridcover` executable
    log: Counter[str] = field(default_factory=Counter)
    #: seconds from the start of a process to its first line, for real and forked ones
    startup: dict[bool, list[float]] = field(default_factory=lambda: {True: [], False: []})
    failures: list[str] = field(default_factory=list)

    def run(self) -> None:
        try:
            self._run()
        except BaseException as e:  # reported by the test's thread
            self.failures.append(f"{self.planner}: {type(e).__name__}: {e}")

    def _spawn(self, n: int | str, argv: list[str]) -> Child:
        err = self.tmp / f"{self.planner}-{self.seed}-{n}.err"
        if self.zygote is None:
            return RealChild(argv, err)
        return self.zygote.spawn(argv, err)

    def _run(self) -> None:
        g = G.rooms(*SHAPE, self.seed)
        s = g.default_start()
        ghosts = _ghosts(g) if self.with_ghosts else frozenset()
        ref = _mission_reference(g, self.planner, self.sensor, ghosts)
        if not ghosts:  # cover() on the same field is the mission never interrupted
            cov = gridcover.cover(g, s, self.planner, sensor=self.sensor)
            assert np.array_equal(ref.path, cov.path) and ref.status == cov.status
        else:
            assert ref.stats["failed_moves"] > 0
        rng = random.Random(f"crash-{self.planner}-{self.seed}")
        drive = ["drive", "--shape", f"{SHAPE[0]},{SHAPE[1]}", "--start", f"{s[0]},{s[1]}"]
        drive += ["-p", self.planner, "--sensor", self.sensor]

        # the uninterrupted run, over the same protocol
        whole = Robot(g.cells, ghosts, rng, s)
        t0 = time.perf_counter()
        first = self._spawn("u", [*drive, "--journal", str(self.tmp / f"{self.planner}-u.db")])
        assert not _header(first)["resumed"]
        boot = time.perf_counter() - t0  # this process's start-up: the "start" kills' span
        self.startup[first.real].append(boot)
        done_u = whole.talk(first, None)
        first.stdin.close()
        assert first.wait() == 0
        assert done_u is not None and whole.trail == [tuple(c) for c in ref.path.tolist()]
        assert done_u["status"] == ref.status and done_u["moves"] == ref.metrics["moves"]

        # the kill points: "start" ones in a process's start-up (importing gridcover,
        # loading the kernels, creating or checking and replaying the journal: up to a
        # little past the start-up measured above), the others at the robot's lines,
        # spread over the run (each leaves room for what a resume asks again)
        n_lines = whole.received
        kinds = [rng.choice(KINDS) for _ in range(self.kills)]
        ats = sorted(rng.sample(range(2, n_lines - 4 * self.kills), self.kills))
        span = 1.2 * boot
        plan = [
            Kill(k, at, rng.uniform(0, span if k == "start" else 0.003), rng.random() < 0.5)
            for k, at in zip(kinds, ats, strict=True)
        ]

        j = self.tmp / f"{self.planner}-{self.seed}.db"
        robot = Robot(g.cells, ghosts, random.Random(rng.random()), s, split=True)
        committed = 0
        for n, kill in enumerate([*plan, None]):
            # a journal there: `gridcover resume` it; none (the first process, or a drive
            # killed before it made its journal): `gridcover drive` again
            resumed = j.exists()
            before = read(j) if resumed else None
            argv = (
                ["resume", str(j), "-p", self.planner] if resumed else [*drive, "--journal", str(j)]
            )
            t0 = time.perf_counter()
            child = self._spawn(n, argv)
            if kill is not None and kill.kind == "start":
                time.sleep(kill.delay)
                child.kill()
                code = child.wait()
                assert code == -signal.SIGKILL, code
                self.log["start"] += 1
                self.log["start of a drive" if not resumed else "start of a resume"] += 1
                self.log["real" if child.real else "forked"] += 1
                if j.exists():  # a journal is whole from its first byte, or not there
                    assert read(j).seq == committed  # nothing written before the robot talks
                else:
                    assert not resumed and committed == 0
                    self.log["drive killed before its journal existed"] += 1
                continue
            head = _header(child)
            self.startup[child.real].append(time.perf_counter() - t0)
            assert head["resumed"] == resumed
            pending = None  # the move the journal handed out last and holds no answer to
            if before is not None:
                at = (int(head["position"][0]), int(head["position"][1]))
                if before.events and before.events[-1].kind == MOVE:
                    pending = divmod(before.events[-1].cell, SHAPE[1])
                if at != robot.pos:
                    self.log["resumed before the last arrival was committed"] += 1
                # the robot stands where the journal says, or it drove to the move handed
                # out and gridcover died before it took the "arrived"
                assert at == robot.pos or pending == robot.pos, (at, pending, robot.pos)
            moves_before = len(robot.moves_seen)
            got = robot.talk(child, kill)
            if pending is not None and len(robot.moves_seen) > moves_before:
                assert robot.moves_seen[moves_before] == pending  # handed out again first
            if resumed and before is not None:  # readings journalled: never asked again
                journalled = {divmod(e.cell, SHAPE[1]) for e in before.events if e.kind == READING}
                assert not journalled & set(robot.asked)
            if kill is None:
                child.stdin.close()
                assert child.wait() == 0 and got == done_u
                break
            code = child.wait()
            assert code == -signal.SIGKILL, code
            self.log[robot.landed] += 1
            self.log["real" if child.real else "forked"] += 1
            after = read(j)  # every kill leaves a journal that checks
            assert after.seq >= committed  # what was committed stays committed
            self.log["grew" if after.seq > committed else "no new record"] += 1
            committed = after.seq
            last = [e.cell for e in after.events if e.kind == MOVE][-1:]
            if last and robot.moves_seen and divmod(last[0], SHAPE[1]) != robot.moves_seen[-1]:
                self.log["move committed, not yet read by the robot"] += 1
        assert robot.trail == whole.trail  # the robot drove the uninterrupted run's path
        m = Mission.resume(j)
        assert m.done
        res = m.result(grid=g)
        assert np.array_equal(res.path, ref.path) and res.status == ref.status
        assert res.metrics["coverage"] == ref.metrics["coverage"]
        assert res.metrics["moves"] == ref.metrics["moves"]
        self.log["kills"] = sum(self.log[k] for k in KINDS)


def _run_chains(
    missions: list[tuple[str, str, int, bool, int]], tmp: Path, zygote: Zygote | None
) -> tuple[Counter[str], dict[bool, list[float]]]:
    """Run the missions' chains side by side (a thread each: the processes of the three
    run at once), and add up their logs."""
    chains = [Chain(p, s, seed, gh, k, tmp, zygote) for p, s, seed, gh, k in missions]
    threads = [threading.Thread(target=c.run) for c in chains]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not [f for c in chains for f in c.failures], [f for c in chains for f in c.failures]
    total: Counter[str] = Counter()
    for c in chains:
        total.update(c.log)
    assert total["kills"] == sum(k for *_, k in missions)
    assert total["grew"] > 0 and all(total[k] > 0 for k in KINDS)
    ups = {k: [x for c in chains for x in c.startup[k]] for k in (True, False)}
    return total, ups


def _warm_cache() -> None:
    """The kernels compiled, on the disk, before any process starts."""
    for planner, sensor, seed, *_ in MISSIONS:
        _mission_reference(G.rooms(*SHAPE, seed), planner, sensor, frozenset())


def test_gridcover_drive_killed_at_50_random_points_resumes_to_the_uninterrupted_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Three planners' missions over the real `gridcover drive` executable, each killed with
    SIGKILL at 16-17 seeded-random points — in a process's start-up or in the middle of a
    step — and carried on with `gridcover resume` (or `gridcover drive` again, when it died
    before its journal existed) until one runs to the end: the robot drives the
    uninterrupted run's path (cover()'s, where the robot can enter every free cell), and the
    journal's result is that run's. All 50 kills are of real `gridcover` processes."""
    t0 = time.perf_counter()
    _warm_cache()
    total, ups = _run_chains(MISSIONS, tmp_path, None)
    assert total["kills"] == total["real"] == 50
    assert not ups[False]
    with capsys.disabled():  # the figures docs/mission.md gives
        print(
            f"\n[crash] {dict(total)} in {time.perf_counter() - t0:.1f} s; from start to the "
            f"first line: {np.median(ups[True]):.2f} s (median of {len(ups[True])}, max "
            f"{max(ups[True]):.1f})"
        )


def test_forked_gridcover_processes_killed_at_60_more_points_resume_to_the_same_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The same on three other fields, with 60 more kills of processes forked from a
    warmed-up `gridcover` process (the same `gridcover.cli.main`, without the interpreter's
    start-up): many more kill points for little time."""
    t0 = time.perf_counter()
    _warm_cache()
    zygote = Zygote([(p, s) for p, s, *_ in FORKED], tmp_path / "zygote.err")
    try:
        total, ups = _run_chains(FORKED, tmp_path, zygote)
    finally:
        zygote.close()
    assert total["kills"] == total["forked"] == 60
    with capsys.disabled():
        print(
            f"\n[crash, forked] {dict(total)} in {time.perf_counter() - t0:.1f} s; from start "
            f"to the first line: {np.median(ups[False]) * 1000:.0f} ms (median of "
            f"{len(ups[False])})"
        )


# -- the journal under fuzzing --------------------------------------------------------------------


def _files(p: Path) -> dict[str, bytes]:
    return {f.name: f.read_bytes() for f in p.parent.glob(p.name + "*")}


def _snapshot(live: Path, dst: Path) -> None:
    """What a process killed now leaves: the file and its write-ahead log (not the index)."""
    for f in live.parent.glob(live.name + "*"):
        if not f.name.endswith("-shm"):
            shutil.copy(f, dst.with_name(f.name.replace(live.name, dst.name)))


@pytest.fixture(scope="module")
def journals(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Journals of one mission (tracc-plus on a 12x14 field): finished (one file), and
    partial — snapshots at three points of it, each with its write-ahead log."""
    g = G.rooms(12, 14, 4)
    d = tmp_path_factory.mktemp("fuzz")
    ref = gridcover.cover(g, g.default_start(), "tracc-plus")
    live = d / "live.db"
    m = Mission(g.shape, g.default_start(), "tracc-plus", journal=live)
    sources = []
    for k, steps in enumerate((4, 26, 25)):  # after 4, 30 and 55 of its 62 steps
        drive_robot(m, g.cells, steps)
        _snapshot(live, d / f"p{k}.db")
        assert (d / f"p{k}.db-wal").stat().st_size > 0
        sources.append(d / f"p{k}.db")
    drive_robot(m, g.cells)
    assert not live.with_name("live.db-wal").exists()  # finished: closed, one file
    sources.append(live)
    return {"grid": g, "ref": ref, "sources": sources}


def _damage(rng: np.random.Generator, data: bytes) -> tuple[str, bytes]:
    b = bytearray(data)
    op = str(rng.choice(["truncate", "flip", "burst", "truncate+flip"]))
    if op in ("flip", "truncate+flip"):
        for off in rng.integers(0, len(b), int(rng.integers(1, 5))).tolist():
            b[off] ^= int(rng.integers(1, 256))
    if op == "burst":
        off = int(rng.integers(0, len(b)))
        n = int(rng.integers(2, 64))
        b[off : off + n] = rng.integers(0, 256, len(b[off : off + n])).astype(np.uint8).tobytes()
    if op.startswith("truncate"):
        del b[int(rng.integers(0, len(b))) :]
    return op, bytes(b)


def test_a_fuzzed_journal_is_a_clean_error_or_resumes_to_the_uninterrupted_path(
    journals: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """100 seeded cases: a finished or partial journal, its main file or its write-ahead log
    truncated at a random offset, or 1-4 random bytes flipped, or a burst of random bytes, or
    both: `Mission.resume` raises a one-line GridcoverError naming the file and leaves the
    files byte for byte as they were, or resumes and the mission ends on exactly the
    uninterrupted run's path (never another)."""
    g, ref = journals["grid"], journals["ref"]
    rng = np.random.default_rng(1414)
    outcomes: Counter[str] = Counter()
    for k in range(100):
        src = journals["sources"][int(rng.integers(0, len(journals["sources"])))]
        files = _files(src)
        target = str(rng.choice(sorted(n for n in files if n.endswith((".db", "-wal")))))
        op, bad = _damage(rng, files[target])
        p = tmp_path / f"z{k}.db"
        for name, data in files.items():
            (tmp_path / name.replace(src.name, p.name)).write_bytes(bad if name == target else data)
        before = _files(p)
        what = f"case {k}: {op} of {target} ({len(files[target])} bytes)"
        kind = "wal" if target.endswith("-wal") else "db" if src.name.startswith("p") else "done db"
        try:
            m = Mission.resume(p)
        except GridcoverError as e:
            msg = str(e)
            assert "\n" not in msg and str(p) in msg, (what, msg)
            after = _files(p)
            assert all(after.get(n) == data for n, data in before.items()), what
            assert set(after) <= set(before) | {p.name + "-shm"}, what  # no other file
            if set(after) != set(before):
                outcomes["error, -shm left"] += 1
            outcomes["error"] += 1
            outcomes["error: " + _why(msg)] += 1
            outcomes[f"{kind}: error"] += 1
            continue
        resumed_at = m.moves
        assert np.array_equal(m.path, ref.path[: len(m.path)]), what  # a prefix of the run
        drive_robot(m, g.cells)
        assert np.array_equal(m.result().path, ref.path), what
        m.close()
        outcomes["resumed"] += 1
        earlier = resumed_at < _moves_of(src)
        outcomes[f"{kind}: resumed {'earlier' if earlier else 'where it was'}"] += 1
    assert outcomes["error"] + outcomes["resumed"] == 100
    assert outcomes["error"] > 0 and outcomes["resumed"] > 0
    with capsys.disabled():
        print(f"\n[fuzz] {dict(outcomes)}")


def _why(msg: str) -> str:
    for key in (
        "SQLite's check",
        "fails its check",
        "malformed",
        "not a readable",
        "not a gridcover journal",
        "does not replay",
        "format",
        "parameters",
    ):
        if key in msg:
            return key
    return msg


_MOVES: dict[Path, int] = {}


def _moves_of(src: Path) -> int:
    """The moves confirmed in the undamaged journal ``src`` (a copy is resumed)."""
    if src not in _MOVES:
        tmp = src.with_name("copy-" + src.name)
        _snapshot(src, tmp)
        m = Mission.resume(tmp)
        _MOVES[src] = m.moves
        m.close()
    return _MOVES[src]
