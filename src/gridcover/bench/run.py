"""The bench runner: maps × planners × starts × parameters → ``DIR/results.csv``.

Every run goes through the same :func:`gridcover.cover` simulator and
:func:`gridcover.verify` verifier, in a process pool or on a Dask scheduler.
``DIR/results.csv`` has one row per run, the schema in its first column
(``gridcover.bench/1``); rows are appended as runs finish, so an interrupted bench loses
nothing, and a rerun skips every (map, planner, params, start) already in the file.

The runs that ``paths.png`` pictures (:mod:`gridcover.bench.pictures`) are chosen here, over
every run of the bench (those in the file and the new ones), and their paths saved as
``DIR/paths/*.npz`` before their rows are written, so that the report reads files only. A
pictured run that is already in the file but has no saved path (a folder from before path
files, or a deleted one) is run again for its path alone.
"""

from __future__ import annotations

import csv
import itertools
import json
import os
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

from gridcover.bench import pictures
from gridcover.bench.maps import MapSpec, expand_maps, load_spec, starts_for
from gridcover.bench.report import write_report
from gridcover.errors import GridcoverError
from gridcover.grid import Grid
from gridcover.metrics import sensing_bound

__all__ = ["BENCH_SCHEMA", "COLUMNS", "bench"]

BENCH_SCHEMA = "gridcover.bench/1"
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
    "bound_sense",
    "bound_visit",
    "source",
]


def _param_sets(planner: str, grid_params: dict[str, list[str]]) -> list[dict[str, str]]:
    from gridcover.planners import get_planner

    declared = {p.name for p in get_planner(planner).params}
    mine = {k: v for k, v in grid_params.items() if k in declared}
    keys = sorted(mine)
    return [
        dict(zip(keys, combo, strict=True)) for combo in itertools.product(*(mine[k] for k in keys))
    ]


_CACHE: dict[str, Grid] = {}

# what a worker sends back: the row, and for a pictured run the grid and the path
Outcome = tuple[dict[str, Any], dict[str, Any] | None]
Task = tuple[MapSpec, str, dict[str, str], tuple[int, int], bool]


_WARMED: set[str] = set()


def _warm(planner: str, params: dict[str, Any]) -> None:
    """Run ``planner`` once on a small field in this process, so that compiling (or loading)
    its kernels and the metrics is not counted in the runs' ``cpu_seconds``."""
    import gridcover
    from gridcover.generate import rooms

    key = planner + json.dumps(params, sort_keys=True)
    if key not in _WARMED:
        gridcover.cover(rooms(24, 24, 1), start=(0, 0), planner=planner, **params)
        _WARMED.add(key)


def _run_one(
    spec: MapSpec,
    planner: str,
    params: dict[str, str],
    start: tuple[int, int],
    keep_path: bool = False,
) -> Outcome:
    """One run in a worker process: cover, verify, one row of results.csv (and, if
    ``keep_path``, what its path file needs: the grid's cells, the path, the coverage)."""
    import gridcover

    grid = _CACHE.get(spec.id)
    if grid is None:
        grid = load_spec(spec)
        _CACHE.clear()
        _CACHE[spec.id] = grid
    given: dict[str, Any] = dict(params)
    _warm(planner, given)
    t0 = time.process_time()
    r = gridcover.cover(grid, start=start, planner=planner, **given)
    cpu = time.process_time() - t0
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
        "cpu_seconds": f"{cpu:.4f}",
        "bound_sense": sensing_bound(m["sensable"]),
        "bound_visit": max(0, free_comp - 1),
        "source": spec.source,
    }
    picture = (
        {"cells": grid.cells, "path": r.path, "coverage": float(m["coverage"])}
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
    )


def _backfill(folder: Path, rows: list[dict[str, Any]]) -> None:
    """Save the paths of pictured runs that are in results.csv but have no path file, by
    running them again (the path only; their rows stay as they are)."""
    for row in rows:
        if (folder / pictures.file_name(_key(row))).exists():
            continue
        spec = MapSpec(str(row["map"]), str(row["family"]), str(row["source"]))
        r, c = (int(x) for x in str(row["start"]).split(","))
        try:
            again, picture = _run_one(
                spec, str(row["planner"]), json.loads(row["params"] or "{}"), (r, c), True
            )
        except (GridcoverError, OSError):
            continue  # its map is gone or its planner unknown: the report says what is missing
        if picture is not None:
            _save_picture(folder, {**again, "params": row["params"]}, picture)


def bench(
    maps: list[str],
    planners: list[str],
    out: str | Path,
    *,
    starts: int = 1,
    params: dict[str, list[str]] | None = None,
    jobs: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Run every planner on every map (and start, and parameter set); write ``DIR``.

    Returns the path of ``results.csv``. ``jobs`` worker processes (default: the cores);
    ``scheduler`` is the address of a Dask distributed scheduler to use instead. The paths
    of the pictured runs go to ``DIR/paths/``; the report is written at the end.
    """
    from gridcover.planners import get_planner

    for p in planners:
        get_planner(p)
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    csv_path = outdir / "results.csv"
    paths_dir = outdir / pictures.PATHS_DIR
    old: list[dict[str, Any]] = []
    if csv_path.exists():
        with open(csv_path, newline="") as f:
            old = list(csv.DictReader(f))
    done = {_key(r) for r in old}
    # every (map, start) the bench will have rows for: the pictured one is chosen among them
    candidates = [(int(r["cells"]), int(r["free"]), str(r["map"]), str(r["start"])) for r in old]
    specs = expand_maps(maps)
    todo: list[tuple[MapSpec, str, dict[str, str], tuple[int, int]]] = []
    for spec in specs:
        grid = load_spec(spec)
        for s in starts_for(grid, starts, spec.id):
            candidates.append((grid.size, grid.free_count, spec.id, f"{s[0]},{s[1]}"))
            for planner in planners:
                for ps in _param_sets(planner, params or {}):
                    key = (spec.id, planner, json.dumps(ps, sort_keys=True), f"{s[0]},{s[1]}")
                    if key not in done:
                        todo.append((spec, planner, ps, s))
    chosen = pictures.choose(candidates)
    tasks: list[Task] = [
        (spec, pl, ps, s, (spec.id, f"{s[0]},{s[1]}") == chosen) for spec, pl, ps, s in todo
    ]
    _backfill(paths_dir, [r for r in old if (r["map"], r["start"]) == chosen])
    new_file = not csv_path.exists() or csv_path.stat().st_size == 0
    total = len(tasks)
    with open(csv_path, "a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        if new_file:
            writer.writeheader()
        finished = 0

        def record(outcome: Outcome) -> None:
            nonlocal finished
            row, picture = outcome
            if picture is not None:  # the path file first: a row never lacks its picture
                _save_picture(paths_dir, row, picture)
            writer.writerow(row)
            f.flush()
            finished += 1
            if progress:
                progress(finished, total)

        if progress:
            progress(0, total)
        if scheduler:
            _run_dask(scheduler, tasks, record)
        elif (jobs or os.cpu_count() or 1) <= 1 or total <= 1:
            for t in tasks:
                record(_run_one(*t))
        else:
            _run_pool(jobs or os.cpu_count() or 1, tasks, record)
    write_report(csv_path, outdir)
    return csv_path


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


def _run_dask(address: str, tasks: list[Task], record: Callable[[Outcome], None]) -> None:
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise GridcoverError("--scheduler needs Dask: pip install 'dask[distributed]'") from None
    with Client(address) as client:
        futures = [client.submit(_run_one, *t, pure=False) for t in tasks]
        for fut in as_completed(futures):
            record(fut.result())
