"""The bench runner: maps × planners × starts × parameters → ``DIR/results.csv``.

Every run goes through the same :func:`gridcover.cover` simulator and
:func:`gridcover.verify` verifier, in a process pool or on a Dask scheduler.
``DIR/results.csv`` has one row per run, the schema in its first column
(:data:`BENCH_SCHEMA`); rows are appended as runs finish, so an interrupted bench loses
nothing, and a rerun skips every (map, planner, params, start) already in the file. A file
of another schema is refused with a message, not appended to. A last line cut short (the
bench killed while writing it) is dropped before anything is appended, and a run is written
once, however often a Dask worker that died ran it (Dask hands a task's result back once;
a map given twice is one run). At the end the file is put in
the sweep's order (rows of other sweeps first, as they were) and replaced atomically, so
``--jobs N``, ``--scheduler`` and a bench stopped and run again write the file ``--jobs 1``
writes, the timings aside.

**Dask.** With ``scheduler`` (an address, or a scheduler file: JSON with an ``address``),
the bench connects to that Dask scheduler first (a one-line
error if Dask is not installed, the address is wrong, or nothing answers within Dask's
``distributed.comm.timeouts.connect``), submits every run, and writes each row as its
result comes back. A run on a worker that dies is run again elsewhere by Dask; a run
that fails (or kills workers repeatedly) leaves the others to finish and is named in the
error at the end: a rerun retries what is missing. Map files are read by the workers, at
the path given, so they must see the same files (``gen:`` maps need nothing).

**Timing.** Before it times a planner, each worker process (or Dask worker) calls
:func:`gridcover.api.warmup` for it — and runs it once with the parameter set, if any — so
that compiling or loading compiled code is never timed. Each run is then timed ``repeat``
times: ``cpu_seconds`` is the CPU time of the thread that called :func:`gridcover.cover`
(:func:`time.thread_time`, so another task's thread in a Dask worker is not counted) and
``wall_seconds`` the elapsed time, both the median over the repeats. A repeat during which
numba compiled anything (a ``numba:compile`` event) is thrown away and run again. The
repeats must give the same path and metrics; a planner that does not is an error.

The paths of each map's first start (its default start) are saved for the report's
pictures (:mod:`gridcover.bench.pictures`) as ``DIR/paths/data/*.npz``, before their rows
are written, so that the report reads files only. Such a run that is already in the file
but has no saved path (a folder from an older bench, or a deleted file) is run again, for
its path alone.
"""

from __future__ import annotations

import csv
import itertools
import json
import os
import statistics
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import ExitStack, contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from gridcover.bench import pictures
from gridcover.bench.maps import MapSpec, expand_maps, load_spec, starts_for
from gridcover.bench.report import write_report
from gridcover.errors import GridcoverError, MissingExtraError
from gridcover.grid import Grid
from gridcover.metrics import sensing_bound

if TYPE_CHECKING:
    from distributed import Client

__all__ = ["BENCH_SCHEMA", "COLUMNS", "MODEL_KEYS", "bench", "supports"]

BENCH_SCHEMA = "gridcover.bench/2"
OLD_SCHEMAS = ("gridcover.bench/1",)
COLUMNS = [
    "schema",
    "map",
    "family",
    "cells",
    "free",
    "planner",
    "params",
    "start",
    "moves",
    "turns",
    "visited",
    "revisits",
    "sensed",
    "sensable",
    "coverage",
    "visit_coverage",
    "verified",
    "status",
    "cpu_seconds",
    "wall_seconds",
    "repeats",
    "bound_sense",
    "bound_visit",
    "source",
]


#: what every planner's parameter sets may also sweep: ``cover``'s sensor and motion models
MODEL_KEYS = ("sensor", "motion")


def _param_sets(planner: str, grid_params: dict[str, list[str]]) -> list[dict[str, str]]:
    """The parameter sets ``planner`` runs with: every combination of the values of its
    declared parameters and of the sensor and motion models it supports (a planner that
    does not support a model is not run with it)."""
    from gridcover.planners import get_planner

    spec = get_planner(planner)
    declared = {p.name for p in spec.params} | set(MODEL_KEYS)
    mine = {k: v for k, v in grid_params.items() if k in declared}
    keys = sorted(mine)
    sets = [
        dict(zip(keys, combo, strict=True)) for combo in itertools.product(*(mine[k] for k in keys))
    ]
    return [ps for ps in sets if supports(planner, ps)]


def supports(planner: str, ps: dict[str, str]) -> bool:
    """Whether ``planner`` runs with the sensor and motion named in ``ps`` (if any)."""
    from gridcover.errors import InvalidParameterError
    from gridcover.planners import get_planner

    spec = get_planner(planner)
    try:
        spec.check_sensor(ps.get("sensor"))
        spec.check_motion(ps.get("motion"))
    except InvalidParameterError:
        return False
    return True


_CACHE: dict[str, Grid] = {}
_CACHE_LOCK = threading.Lock()

# what a worker sends back: the row, and for a pictured run the grid and the path
Outcome = tuple[dict[str, Any], dict[str, Any] | None]
Task = tuple[MapSpec, str, dict[str, str], tuple[int, int], bool, int]

_WARMED: set[str] = set()  # planner + parameter set, warmed in this process
_WARM_LOCK = threading.Lock()
#: this process's counts, for tests and curious users: ``warmed`` planners,
#: ``timed`` repeats kept, ``discarded`` repeats thrown away because numba compiled
STATS = {"warmed": 0, "timed": 0, "discarded": 0}
_MAX_DISCARDS = 3  # per run: a repeat that compiles is run again at most this often


def _warm(planner: str, params: dict[str, Any]) -> None:
    """Compile (or load) everything a run of ``planner`` uses, in this process, once: the
    kernels by :func:`gridcover.api.warmup`, then one run with ``params`` on a small field
    for each parameter set (a parameter may pick other compiled code)."""
    import gridcover  # gridcover.api.warmup: the public API's module (bench may not import api)

    key = planner + json.dumps(params, sort_keys=True)
    with _WARM_LOCK:  # a Dask worker runs tasks in threads: one warms, the others wait
        if planner not in _WARMED:
            gridcover.api.warmup([planner])
            _WARMED.add(planner)
            STATS["warmed"] += 1
        if params and key not in _WARMED:
            from gridcover.generate import rooms

            gridcover.cover(rooms(24, 24, 1), start=(0, 0), planner=planner, **params)
            _WARMED.add(key)


class _Compiles:
    """Counts numba's ``numba:compile`` events while installed."""

    def __init__(self) -> None:
        from numba.core import event

        class Counter(event.Listener):
            count = 0

            def on_start(self, ev: Any) -> None:
                Counter.count += 1

            def on_end(self, ev: Any) -> None:
                pass

        self._event = event
        self._counter = Counter

    def __call__(self, fn: Callable[[], Any]) -> tuple[Any, int]:
        before = self._counter.count
        with self._event.install_listener("numba:compile", self._counter()):
            out = fn()
        return out, self._counter.count - before


def _outcome(r: Any) -> dict[str, Any]:
    """What a run must repeat exactly: its status and metrics, but not its time."""
    return {"status": r.status, **{k: v for k, v in r.metrics.items() if k != "seconds"}}


def _timed(
    grid: Grid, start: tuple[int, int], planner: str, params: dict[str, Any], repeat: int
) -> tuple[Any, float, float]:
    """``repeat`` timed runs of ``cover``: the first result, the median CPU and wall seconds.

    A repeat during which numba compiled is run again; the repeats must agree."""
    import numpy as np

    import gridcover

    compiles = _Compiles()
    cpu: list[float] = []
    wall: list[float] = []
    first: Any = None
    discarded = 0

    def once() -> tuple[Any, float, float]:
        c0, w0 = time.thread_time(), time.perf_counter()
        r = gridcover.cover(grid, start=start, planner=planner, **params)
        return r, time.thread_time() - c0, time.perf_counter() - w0

    while len(cpu) < repeat:
        (r, c, w), compiled = compiles(once)
        if compiled and discarded < _MAX_DISCARDS:
            discarded += 1
            STATS["discarded"] += 1
            continue
        STATS["timed"] += 1
        cpu.append(c)
        wall.append(w)
        if first is None:
            first = r
        elif _outcome(r) != _outcome(first) or not np.array_equal(r.path, first.path):
            raise GridcoverError(
                f"{planner} on {grid.shape[0]}x{grid.shape[1]} cells from {start}: the "
                f"repeats of one run differ ({_outcome(first)} then {_outcome(r)}, or the "
                "paths): the planner is not deterministic"
            )
    return first, statistics.median(cpu), statistics.median(wall)


def _grid(spec: MapSpec) -> Grid:
    with _CACHE_LOCK:
        grid = _CACHE.get(spec.id)
        if grid is None:
            grid = load_spec(spec)
            _CACHE.clear()
            _CACHE[spec.id] = grid
        return grid


def _run_one(
    spec: MapSpec,
    planner: str,
    params: dict[str, str],
    start: tuple[int, int],
    keep_path: bool = False,
    repeat: int = 1,
) -> Outcome:
    """One run in a worker process: warm, cover (``repeat`` times), verify, one row of
    results.csv (and, if ``keep_path``, what its path file needs: the grid's cells, the
    path, the coverages)."""
    import gridcover

    grid = _grid(spec)
    given: dict[str, Any] = dict(params)
    _warm(planner, given)
    r, cpu, wall = _timed(grid, start, planner, given, repeat)
    v = gridcover.verify(grid, r)
    m = r.metrics
    free_comp = round(m["visited"] / m["visit_coverage"]) if m["visit_coverage"] else 0
    row = {
        "schema": BENCH_SCHEMA,
        "map": spec.id,
        "family": spec.family,
        "cells": grid.size,
        "free": grid.free_count,
        "planner": planner,
        "params": json.dumps(params, sort_keys=True),
        "start": f"{start[0]},{start[1]}",
        "moves": m["moves"],
        "turns": m["turns"],
        "visited": m["visited"],
        "revisits": m["revisits"],
        "sensed": m["sensed"],
        "sensable": m["sensable"],
        "coverage": f"{m['coverage']:.6f}",
        "visit_coverage": f"{m['visit_coverage']:.6f}",
        "verified": v.ok,
        "status": r.status,
        "cpu_seconds": f"{cpu:.6f}",
        "wall_seconds": f"{wall:.6f}",
        "repeats": repeat,
        "bound_sense": sensing_bound(m["sensable"], r.sensor, r.motion),
        "bound_visit": max(0, free_comp - 1),
        "source": spec.source,
    }
    picture = (
        {
            "cells": grid.cells,
            "path": r.path,
            "coverage": float(m["coverage"]),
            "visit_coverage": float(m["visit_coverage"]),
        }
        if keep_path
        else None
    )
    return row, picture


def _key(row: dict[str, Any]) -> pictures.Key:
    return (str(row["map"]), str(row["planner"]), str(row["params"]), str(row["start"]))


def _save_picture(folder: Path, row: dict[str, Any], picture: dict[str, Any]) -> None:
    r, c = (int(x) for x in str(row["start"]).split(","))
    planner = str(row["planner"])
    params = str(row["params"])
    pictures.save_path(
        folder,
        map_id=str(row["map"]),
        family=str(row["family"]),
        planner=planner,
        params=params,
        run_label=pictures.label(planner, json.loads(params or "{}")),
        start=(r, c),
        cells=picture["cells"],
        path=picture["path"],
        moves=int(row["moves"]),
        coverage=float(picture["coverage"]),
        visit_coverage=float(picture["visit_coverage"]),
    )


def _backfill(folder: Path, rows: list[dict[str, Any]]) -> None:
    """Save the paths of pictured runs that are in results.csv but have no path file, by
    running them again (the path only, untimed; their rows stay as they are)."""
    import gridcover

    for row in rows:
        if (folder / pictures.file_name(_key(row))).exists():
            continue
        spec = MapSpec(str(row["map"]), str(row["family"]), str(row["source"]))
        r, c = (int(x) for x in str(row["start"]).split(","))
        try:
            grid = _grid(spec)
            res = gridcover.cover(
                grid, start=(r, c), planner=str(row["planner"]), **json.loads(row["params"] or "{}")
            )
        except (GridcoverError, OSError):
            continue  # its map is gone or its planner unknown: the report says what is missing
        m = res.metrics
        picture = {
            "cells": grid.cells,
            "path": res.path,
            "coverage": float(m["coverage"]),
            "visit_coverage": float(m["visit_coverage"]),
        }
        _save_picture(folder, {**row, "moves": m["moves"]}, picture)


def _read_old(csv_path: Path) -> list[dict[str, Any]]:
    """The rows already in ``csv_path``; a file of another schema or columns is refused."""
    if not csv_path.exists() or csv_path.stat().st_size == 0:
        return []
    with open(csv_path, newline="") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
        header = list(reader.fieldnames or [])
    schemas = {r.get("schema") for r in rows}
    if header != COLUMNS or schemas - {BENCH_SCHEMA}:
        found = ", ".join(sorted(str(s) for s in schemas - {BENCH_SCHEMA})) or "other columns"
        why = (
            "no wall_seconds, and its times may include compiling"
            if schemas & set(OLD_SCHEMAS)
            else f"expected the columns of {BENCH_SCHEMA}"
        )
        raise GridcoverError(
            f"{csv_path}: written by another gridcover bench ({found}: {why}); "
            "move it away or delete it, and rerun to time every run again"
        )
    return rows


def bench(
    maps: list[str],
    planners: list[str],
    out: str | Path,
    *,
    starts: int = 1,
    params: dict[str, list[str]] | None = None,
    jobs: int | None = None,
    scheduler: str | None = None,
    repeat: int = 1,
    progress: Callable[[int, int], None] | None = None,
    kept: Callable[[int, int], None] | None = None,
) -> Path:
    """Run every planner on every map (and start, and parameter set); write ``DIR``.

    Returns the path of ``results.csv``. ``jobs`` worker processes (default: the cores);
    ``scheduler`` is the address of a Dask distributed scheduler to use instead; ``repeat``
    times each run that often and keeps the medians. The paths of each map's first start go
    to ``DIR/paths/data/``; the report (``summary.md``, the plots, one picture per map in
    ``DIR/paths/``) is written at the end. A run already in ``results.csv`` is not run again:
    ``kept(already, runs)`` is told how many of this bench's runs are kept so, when any are.
    """
    from gridcover.planners import get_planner

    if repeat < 1:
        raise GridcoverError(f"repeat must be at least 1, got {repeat}")
    for p in planners:
        get_planner(p)
    with ExitStack() as stack:
        # the scheduler first: a wrong address fails before any file is touched
        client = stack.enter_context(_dask_client(scheduler)) if scheduler else None
        outdir = Path(out)
        outdir.mkdir(parents=True, exist_ok=True)
        csv_path = outdir / "results.csv"
        data_dir = outdir / pictures.DATA_DIR
        _drop_torn_line(csv_path)
        old = _read_old(csv_path)
        done = {_key(r) for r in old}
        specs = expand_maps(maps)
        todo: list[Task] = []
        sweep: dict[pictures.Key, None] = {}  # every run of this bench, done or not, in order
        firsts: set[tuple[str, str]] = set()  # (map, start): the runs the pictures show
        for spec in specs:
            grid = load_spec(spec)
            for k, s in enumerate(starts_for(grid, starts, spec.id)):
                where = f"{s[0]},{s[1]}"
                if k == 0:
                    firsts.add((spec.id, where))
                for planner in planners:
                    for ps in _param_sets(planner, params or {}):
                        key = (spec.id, planner, json.dumps(ps, sort_keys=True), where)
                        sweep[key] = None
                        if key not in done:  # done, or already in the sweep (a map given twice)
                            done.add(key)
                            todo.append((spec, planner, ps, s, k == 0, repeat))
        # the file's order at the end: old rows of other sweeps as they are, then this sweep's
        order = {key: n for n, key in enumerate(_key(r) for r in old if _key(r) not in sweep)}
        for key in sweep:
            order.setdefault(key, len(order))
        _backfill(data_dir, [r for r in old if (r["map"], r["start"]) in firsts])
        new_file = not csv_path.exists() or csv_path.stat().st_size == 0
        total = len(todo)
        if kept is not None and len(sweep) > total:
            kept(len(sweep) - total, len(sweep))
        with open(csv_path, "a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=COLUMNS)
            if new_file:
                writer.writeheader()
            written = 0

            def record(outcome: Outcome) -> None:
                nonlocal written
                row, picture = outcome
                if picture is not None:  # the path file first: a row never lacks its picture
                    _save_picture(data_dir, row, picture)
                writer.writerow(row)
                f.flush()
                written += 1
                if progress:
                    progress(written, total)

            if progress:
                progress(0, total)
            if client is not None:
                _run_dask(client, todo, record)
            elif (jobs or os.cpu_count() or 1) <= 1 or total <= 1:
                for t in todo:
                    record(_run_one(*t))
            else:
                _run_pool(jobs or os.cpu_count() or 1, todo, record)
    _put_in_order(csv_path, order)
    write_report(csv_path, outdir)
    return csv_path


def _drop_torn_line(csv_path: Path) -> None:
    """Cut a last line that does not end in a newline: a row the bench was killed writing
    (rows are written whole, each ending in one)."""
    if not csv_path.exists():
        return
    with open(csv_path, "rb+") as f:
        f.seek(0, os.SEEK_END)
        size = f.tell()
        if size == 0:
            return
        f.seek(size - 1)
        if f.read(1) == b"\n":
            return
        f.seek(0)
        data = f.read()
        f.truncate(data.rfind(b"\n") + 1)


def _put_in_order(csv_path: Path, order: dict[pictures.Key, int]) -> None:
    """Rewrite ``csv_path`` with its rows in ``order`` (other sweeps' rows, then this
    sweep's), by a new file moved over it: whatever order the runs finished in, and
    however often the bench was stopped and run again, the same file."""
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    ranked = sorted(rows, key=lambda r: order.get(_key(r), len(order)))
    if ranked == rows:
        return
    tmp = csv_path.with_name(f".{csv_path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(ranked)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, csv_path)


def _run_pool(jobs: int, tasks: list[Task], record: Callable[[Outcome], None]) -> None:
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        pending: set[Future[Outcome]] = set()
        it = iter(tasks)
        for t in itertools.islice(it, 4 * jobs):
            pending.add(pool.submit(_run_one, *t))
        while pending:
            ready, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in ready:
                record(fut.result())
                nxt = next(it, None)
                if nxt is not None:
                    pending.add(pool.submit(_run_one, *nxt))


@contextmanager
def _dask_client(address: str) -> Iterator[Client]:
    """A Dask client of the scheduler at ``address`` (or named in the scheduler file
    ``address``), or a one-line error: Dask is not installed, the address is malformed, or
    no Dask scheduler answers there within Dask's connect timeout
    (``distributed.comm.timeouts.connect``, 30 s unless configured)."""
    try:
        import asyncio

        import dask
        from dask.utils import parse_timedelta
        from distributed import Client
        from distributed.core import rpc
    except ImportError as e:
        raise MissingExtraError("dask", "--scheduler", e.name) from None
    wait_s = parse_timedelta(dask.config.get("distributed.comm.timeouts.connect"), "s")
    if Path(address).is_file():  # a scheduler file (`dask scheduler --scheduler-file F`)
        try:
            address = str(json.loads(Path(address).read_text())["address"])
        except (ValueError, KeyError, TypeError, OSError):
            raise GridcoverError(
                f"--scheduler {address}: not a Dask scheduler file (JSON with an 'address')"
            ) from None

    async def identity() -> dict[str, Any]:
        async with rpc(address, timeout=wait_s) as scheduler:  # type: ignore[no-untyped-call]
            out: dict[str, Any] = await asyncio.wait_for(scheduler.identity(), wait_s)
            return out

    # asked first, through a plain connection: a Client that fails to connect is slow to
    # close and complains on stderr when collected
    try:
        who = asyncio.run(identity())
    except ValueError as e:  # a malformed address: no port, an unknown scheme
        raise GridcoverError(f"--scheduler {address}: {e}") from None
    except (TimeoutError, OSError):
        raise GridcoverError(
            f"--scheduler {address}: no Dask scheduler answered within {wait_s:g} s "
            "(is `dask scheduler` running there? DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT "
            "sets the wait)"
        ) from None
    if who.get("type") != "Scheduler":
        raise GridcoverError(
            f"--scheduler {address}: that is a Dask {who.get('type', 'server')}, not the "
            "scheduler (`dask scheduler` prints the scheduler's address)"
        )
    with Client(address, set_as_default=False) as client:  # type: ignore[no-untyped-call]
        yield client


def _run_dask(client: Client, tasks: list[Task], record: Callable[[Outcome], None]) -> None:
    """Every task on the cluster; each row recorded as its result arrives. A failed run
    does not stop the others; the failures are one error at the end."""
    from distributed import as_completed

    futures = {
        # a key Dask's dashboard groups by planner; unique, so no two benches share a result
        client.submit(_run_one, *t, key=f"{t[1]}-{uuid.uuid4().hex}", pure=False): t
        for t in tasks
    }
    failed: list[tuple[Task, BaseException]] = []
    for fut in as_completed(futures, loop=client.loop):  # type: ignore[no-untyped-call]
        task = futures.pop(fut)  # released once recorded: a worker that dies later then
        try:  # holds no finished result that Dask would compute again
            outcome = fut.result()
        except Exception as e:  # the run raised, or killed allowed-failures workers
            failed.append((task, e))
            continue
        finally:
            fut.release()
        record(outcome)
    if failed:
        (spec, planner, ps, s, _, _), err = failed[0]
        what = f"{planner}{' ' + json.dumps(ps) if ps else ''} on {spec.id} from {s[0]},{s[1]}"
        raise GridcoverError(
            f"{len(failed)} of {len(tasks)} runs failed on the Dask cluster (first: {what}: "
            f"{type(err).__name__}: {err}); the others are in results.csv, a rerun retries "
            "the rest"
        )
