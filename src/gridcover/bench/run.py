"""The bench runner: maps × planners × starts × parameters → ``DIR/results.csv``.

Every run goes through the same :func:`gridcover.cover` simulator and
:func:`gridcover.verify` verifier, in a process pool or on a Dask scheduler.
``DIR/results.csv`` has one row per run, the schema in its first column
(``gridcover.bench/1``); rows are appended as runs finish, so an interrupted bench loses
nothing, and a rerun skips every (map, planner, params, start) already in the file.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import os
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

from gridcover.bench.maps import MapSpec, expand_maps, load_spec, starts_for
from gridcover.bench.report import write_report
from gridcover.errors import GridcoverError
from gridcover.grid import Grid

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


def _run_one(
    spec: MapSpec, planner: str, params: dict[str, str], start: tuple[int, int]
) -> dict[str, Any]:
    """One run in a worker process: cover, verify, one row of results.csv."""
    import gridcover

    grid = _CACHE.get(spec.id)
    if grid is None:
        grid = load_spec(spec)
        _CACHE.clear()
        _CACHE[spec.id] = grid
    t0 = time.process_time()
    given: dict[str, Any] = dict(params)
    r = gridcover.cover(grid, start=start, planner=planner, **given)
    cpu = time.process_time() - t0
    v = gridcover.verify(grid, r)
    m = r.metrics
    free_comp = round(m["visited"] / m["visit_coverage"]) if m["visit_coverage"] else 0
    return {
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
        "bound_sense": max(0, math.ceil((m["sensable"] - 5) / 3)),
        "bound_visit": max(0, free_comp - 1),
        "source": spec.source,
    }


def _key(row: dict[str, Any]) -> tuple[str, str, str, str]:
    return (str(row["map"]), str(row["planner"]), str(row["params"]), str(row["start"]))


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
    ``scheduler`` is the address of a Dask distributed scheduler to use instead.
    """
    from gridcover.planners import get_planner

    for p in planners:
        get_planner(p)
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    csv_path = outdir / "results.csv"
    done: set[tuple[str, str, str, str]] = set()
    if csv_path.exists():
        with open(csv_path, newline="") as f:
            done = {_key(r) for r in csv.DictReader(f)}
    specs = expand_maps(maps)
    tasks = []
    for spec in specs:
        grid = load_spec(spec)
        for s in starts_for(grid, starts, spec.id):
            for planner in planners:
                for ps in _param_sets(planner, params or {}):
                    key = (spec.id, planner, json.dumps(ps, sort_keys=True), f"{s[0]},{s[1]}")
                    if key not in done:
                        tasks.append((spec, planner, ps, s))
    new_file = not csv_path.exists() or csv_path.stat().st_size == 0
    total = len(tasks)
    with open(csv_path, "a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        if new_file:
            writer.writeheader()
        finished = 0

        def record(row: dict[str, Any]) -> None:
            nonlocal finished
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


def _run_pool(jobs: int, tasks: list[Any], record: Callable[[dict[str, Any]], None]) -> None:
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        pending: set[Future[dict[str, Any]]] = set()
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


def _run_dask(address: str, tasks: list[Any], record: Callable[[dict[str, Any]], None]) -> None:
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise GridcoverError("--scheduler needs Dask: pip install 'dask[distributed]'") from None
    with Client(address) as client:
        futures = [client.submit(_run_one, *t, pure=False) for t in tasks]
        for fut in as_completed(futures):
            record(fut.result())
