"""``gridcover bench --scheduler``: the real command against a real Dask cluster.

A ``distributed.LocalCluster`` of two worker processes (one thread each) runs the bench
through the installed ``gridcover`` executable; its ``results.csv`` must be the file a
``--jobs 1`` run writes, row for row, the two timing columns aside. A worker killed while
it runs a task (SIGKILL from inside it, by a worker plugin, once the first rows are in the
file) must cost no row and add none: Dask runs the task again on a worker its nanny
restarts, and the bench writes each run once. A bench stopped mid-run and run again
keeps its rows and adds only the missing ones; a row cut short by a killed bench is
dropped and run again on the rerun. The error paths (no Dask, a wrong or silent address)
are one line, exit 2.

Under CI (``CI`` set) a missing Dask is a failure, not a skip.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from gridcover.bench import bench
from gridcover.bench.run import COLUMNS
from gridcover.cli import main

DATA = Path(__file__).parent / "data"
GRIDCOVER = Path(sys.executable).parent / "gridcover"  # the installed command
#: generated fields and map files (the workers read the files at these paths)
MAPS = [
    "gen:random:size=16:seeds=0-1",
    str(DATA / "TenByTen.yaml"),
    str(DATA / "lak105d.map"),
]
ARGS = [
    *MAPS,
    "--planners",
    "tracc,boustrophedon",
    "--starts",
    "2",
    "--param",
    "sweep=nearest,list",
]
TIMINGS = {"cpu_seconds", "wall_seconds"}
RUN_WITHIN = 240.0  # s: a bench that hangs fails the test instead of the suite


def _need_dask() -> None:
    try:
        import distributed  # noqa: F401
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail("dask[distributed] is missing; CI must run the Dask tests")
        pytest.skip("dask[distributed] is not installed (pip install 'gridcover[dask]')")


@pytest.fixture(scope="module")
def cluster() -> Iterator[Any]:
    """Two worker processes of one thread each, and a client of them for the checks.

    The scheduler's web server (its dashboard and /metrics) on a free port (":0"): with
    ``dashboard_address=None`` it took Dask's default 8787, and a second test run at the
    same time (or any Dask dashboard open) made these tests error with "Port 8787 is
    already in use"."""
    _need_dask()
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2, processes=True, threads_per_worker=1, dashboard_address=":0"
        ) as cluster,
        Client(cluster, set_as_default=False) as client,
    ):
        yield cluster, client


def _read(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows and list(rows[0]) == COLUMNS
    return rows


def _untimed(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k not in TIMINGS} for r in rows]


def _keys(rows: list[dict[str, str]]) -> list[tuple[str, ...]]:
    return [(r["map"], r["planner"], r["params"], r["start"]) for r in rows]


def _bench_cmd(out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(GRIDCOVER), "bench", *ARGS, "--out", str(out), *extra],
        capture_output=True,
        text=True,
        timeout=RUN_WITHIN,
    )


@pytest.fixture(scope="module")
def serial(tmp_path_factory) -> list[dict[str, str]]:
    """The rows of a ``--jobs 1`` run of ``ARGS`` (in this process: the same command)."""
    out = tmp_path_factory.mktemp("serial")
    main(["bench", *ARGS, "--out", str(out), "--jobs", "1"])
    rows = _read(out / "results.csv")
    assert len(set(_keys(rows))) == len(rows) > 20  # the sweep is not trivial
    assert all(r["verified"] == "True" for r in rows)
    return rows


def _timed_on_workers(client: Any) -> int:
    """How many runs the cluster's workers timed (gridcover.bench.run.STATS)."""

    def timed() -> int:
        from gridcover.bench import run

        return int(run.STATS["timed"])

    return sum(client.run(timed).values())


def test_dask_bench_writes_the_jobs_1_file(tmp_path, serial, cluster, capsys):
    cluster, client = cluster
    address = cluster.scheduler_address
    out = tmp_path / "dask"
    timed = _timed_on_workers(client)
    done = _bench_cmd(out, "--scheduler", address)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    rows = _read(out / "results.csv")
    # every run was timed on the cluster's two workers, none in the bench's process
    assert _timed_on_workers(client) - timed == len(rows)
    assert _untimed(rows) == _untimed(serial)  # row for row, in the same order
    assert (out / "summary.md").exists()
    # a worker's address is not the scheduler's
    worker = next(iter(client.scheduler_info()["workers"]))
    code, err = _main(capsys, "bench", *MAPS[:1], "--out", str(out), "--scheduler", worker)
    assert code == 2 and "not the scheduler" in err and _one_line(err), err


def test_a_bench_stopped_mid_run_is_carried_on(tmp_path, serial, cluster, capsys):
    """Stopped after 5 rows (an interrupt out of the bench, as Ctrl-C), then the same
    command again through a scheduler file: the 5 rows kept as they were (their timings
    too: not run again), the others added, each once, the file the --jobs 1 file."""
    cluster, _ = cluster
    out = tmp_path / "dask"

    def stop(done: int, total: int) -> None:
        if done == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        bench(
            MAPS,
            ["tracc", "boustrophedon"],  # ARGS, as the library's arguments
            out,
            starts=2,
            params={"sweep": ["nearest", "list"]},
            scheduler=cluster.scheduler_address,
            progress=stop,
        )
    first = _read(out / "results.csv")
    assert len(first) == 5
    sched = tmp_path / "scheduler.json"  # as `dask scheduler --scheduler-file` writes it
    sched.write_text(json.dumps({"type": "Scheduler", "address": cluster.scheduler_address}))
    code, err = _main(capsys, "bench", *ARGS, "--out", str(out), "--scheduler", str(sched))
    assert code == 0, err
    rows = _read(out / "results.csv")
    assert _untimed(rows) == _untimed(serial)
    by_key = dict(zip(_keys(rows), rows, strict=True))
    assert [by_key[k] for k in _keys(first)] == first


def _kill_once(csv_path: Path, marker: Path, rows: int) -> Any:
    """A Dask worker plugin: the first worker to start a task once ``rows`` rows are in
    ``csv_path`` writes its pid and the task's key to ``marker`` and SIGKILLs itself —
    mid-run, with the task assigned to it and not done. Only once over the cluster (the
    marker is created exclusively), so the restarted worker and the other one carry on.
    (Defined in a function, so cloudpickle sends the class itself: the workers cannot
    import this test module.)"""
    from distributed import WorkerPlugin

    class KillOnce(WorkerPlugin):
        def transition(self, key: Any, start: str, finish: str, **kwargs: Any) -> None:
            if finish != "executing" or not os.path.exists(csv_path):
                return
            with open(csv_path) as f:
                if sum(1 for _ in f) - 1 < rows:  # the header aside
                    return
            try:
                fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                return
            os.write(fd, f"{os.getpid()} {key}\n".encode())
            os.close(fd)
            os.kill(os.getpid(), signal.SIGKILL)

    return KillOnce()


def test_a_worker_killed_mid_run_loses_and_repeats_no_row(tmp_path, serial, cluster):
    cluster, client = cluster
    out = tmp_path / "dask"
    marker = tmp_path / "killed"
    before = set(client.run(os.getpid).values())
    client.register_plugin(_kill_once(out / "results.csv", marker, rows=3), name="kill-once")
    try:
        done = _bench_cmd(out, "--scheduler", cluster.scheduler_address)
    finally:
        client.unregister_worker_plugin("kill-once")
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    # a worker did die running one of the bench's tasks, and its nanny started a new one
    pid, key = marker.read_text().split()
    assert int(pid) in before and key.split("-")[0] in {"tracc", "boustrophedon"}
    client.wait_for_workers(2, timeout=60)
    after = set(client.run(os.getpid).values())
    assert int(pid) not in after and len(after) == 2
    rows = _read(out / "results.csv")
    assert len(set(_keys(rows))) == len(rows)  # no row twice
    assert _untimed(rows) == _untimed(serial)  # and none missing


def test_a_row_cut_short_is_run_again_once(tmp_path):
    """The bench killed while writing a row: the torn line is dropped, the run done again;
    a map given twice is run once."""
    out = tmp_path / "b"
    small = [MAPS[0], "--planners", "tracc", "--starts", "2", "--jobs", "1", "--out", str(out)]
    main(["bench", *small])
    csv_path = out / "results.csv"
    text = csv_path.read_text()
    whole = _read_rows(text)
    cut = text.rstrip("\n").rfind("\n") + 1 + 25  # 25 characters into the last row
    csv_path.write_text(text[:cut])
    assert len(_read(csv_path)) == len(whole)  # the torn row reads as a (broken) row
    main(["bench", *small, MAPS[0]])
    rows = _read(csv_path)
    assert _untimed(rows) == _untimed(whole)
    assert rows[:-1] == whole[:-1]  # the whole rows were kept, not run again


def _read_rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(text.splitlines()))


def test_scheduler_errors_are_one_line(tmp_path, capsys, monkeypatch):
    _need_dask()
    import dask

    out = tmp_path / "never"
    cases = [
        ("tcp://127.0.0.1:1", "no Dask scheduler answered within 1 s"),
        ("nonsense", "missing port number"),
        ("http://127.0.0.1:1", "unknown address scheme 'http'"),
        (str(DATA / "TenByTen.yaml"), "not a Dask scheduler file"),
    ]
    for address, words in cases:
        with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
            code, err = _main(capsys, "bench", *MAPS[:1], "--out", str(out), "--scheduler", address)
        assert code == 2 and words in err and _one_line(err), err
    # without Dask: how to get it
    monkeypatch.setitem(sys.modules, "distributed", None)
    code, err = _main(capsys, "bench", *MAPS[:1], "--out", str(out), "--scheduler", "tcp://x:1")
    assert code == 2 and "pip install 'gridcover[dask]'" in err and _one_line(err)
    assert not out.exists()  # nothing written before the scheduler answered


def _one_line(err: str) -> bool:
    """One message line (the progress bar, off a terminal, leaves a blank one)."""
    return len(err.strip().splitlines()) == 1 and "Traceback" not in err


def _main(capsys, *args: str) -> tuple[int, str]:
    try:
        main(list(args))
        code = 0
    except SystemExit as e:
        code = int(e.code or 0)
    return code, capsys.readouterr().err
