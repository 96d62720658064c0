"""gridcover's speed and memory benchmarks: one command, one table.

    python benchmarks/run.py                # 250², 1000², 4000² × open, random, rooms, maze
    python benchmarks/run.py --sizes 250,1000,4000,10000 --planners tracc,tracc-plus \\
        --out benchmarks/RESULTS.md

Fields: ``open`` (no obstacle), ``random`` (20 % obstacles), ``rooms`` (12-cell rooms with
one door per wall, 3 % clutter: maze-like), ``maze`` (a perfect maze of one-cell corridors;
for ``tracc`` only up to ``--maze-max``: the faithful TRACC walks to every flow cell, which
in such a maze costs moves that grow like N^1.6 — 65 million moves at 500²).

Each case runs in a fresh process (so its peak memory can be read), after a warm-up that
loads the compiled kernels. Times are reported as ratios to ``scipy.ndimage.label`` on the
same grid, measured in the same process, because the machines here are shared and noisy.
Every run is checked with ``gridcover.verify``. Not a test: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CHILD = r"""
import json, resource, sys, time
import numpy as np
from scipy import ndimage
import gridcover
import gridcover.generate as G

kind, n, repeat, planner = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
gen = {"open": G.open_field, "random": G.random_field, "rooms": G.rooms, "maze": G.maze}[kind]
grid = gen(n, n, 12345) if kind != "open" else gen(n, n)
gridcover.cover(gen(16, 16, 1) if kind != "open" else gen(16, 16), start=(0, 0), planner=planner)
free = grid.cells == 0

def rss():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024

base = rss()
t = time.perf_counter()
r = gridcover.cover(grid, start=(0, 0), planner=planner)
best = time.perf_counter() - t
peak = rss() - base
kernel = r.metrics["seconds"]
for _ in range(repeat - 1):
    t = time.perf_counter()
    r = gridcover.cover(grid, start=(0, 0), planner=planner)
    best = min(best, time.perf_counter() - t)
    kernel = min(kernel, r.metrics["seconds"])
lab = min((lambda t0: (ndimage.label(free), time.perf_counter() - t0)[1])(time.perf_counter())
          for _ in range(max(3, repeat)))
t = time.perf_counter()
v = gridcover.verify(grid, r)
tv = time.perf_counter() - t
m = r.metrics
print(json.dumps({
    "kind": kind, "n": n, "planner": planner, "cells": grid.size, "moves": m["moves"],
    "sensable": m["sensable"],
    "coverage": m["coverage"], "seconds": best, "kernel": kernel, "label": lab,
    "peak_bytes_per_cell": peak / grid.size, "verified": v.ok, "verify_seconds": tv,
    "status": r.status,
}))
"""


def run_case(kind: str, n: int, repeat: int, planner: str = "tracc") -> dict:
    p = subprocess.run([sys.executable, "-c", CHILD, kind, str(n), str(repeat), planner],
                       capture_output=True, text=True)
    if p.returncode != 0:
        return {"kind": kind, "n": n, "planner": planner,
                "error": (p.stderr.strip().splitlines() or ["?"])[-1]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def startup() -> tuple[float, float]:
    """Seconds of `gridcover run -q` with an empty compile cache, then with it filled."""
    exe = shutil.which("gridcover") or str(Path(sys.executable).parent / "gridcover")
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, NUMBA_CACHE_DIR=d)
        out = []
        for _ in range(2):
            t = time.perf_counter()
            subprocess.run([exe, "run", "-q"], env=env, capture_output=True, check=True)
            out.append(time.perf_counter() - t)
    return out[0], out[1]


def table(rows: list[dict]) -> str:
    head = ("| field | planner | cells | moves | seconds | kernel s | × label | peak B/cell | "
            "moves ÷ ⌈(N−5)/3⌉ | verified |\n|---|---|---:|---:|---:|---:|---:|---:|---:|:-:|")
    lines = [head]
    for r in rows:
        name = f"{r['kind']} {r['n']}² | {r['planner']}"
        if "error" in r or "skipped" in r:
            why = f"error: {r['error'][:60]}" if "error" in r else f"not run: {r['skipped']}"
            lines.append(f"| {name} | | | | | | | | {why} |")
            continue
        bound = max(1, math.ceil((r["sensable"] - 5) / 3))
        lines.append(
            f"| {name} | {r['cells']:,} | {r['moves']:,} | {r['seconds']:.3f} | "
            f"{r['kernel']:.3f} | {r['seconds'] / r['label']:.1f} | "
            f"{r['peak_bytes_per_cell']:.1f} | {r['moves'] / bound:.2f} | "
            f"{'yes' if r['verified'] else 'NO'} |"
        )
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="250,1000,4000", help="comma-separated sides")
    ap.add_argument("--kinds", default="open,random,rooms,maze", help="comma-separated fields")
    ap.add_argument("--maze-max", type=int, default=250, help="largest side for the maze field")
    ap.add_argument("--repeat", type=int, default=3, help="runs per case (best is kept)")
    ap.add_argument("--planners", default="tracc", help="comma-separated planners")
    ap.add_argument("--out", help="also write the table, machine and date to this file")
    a = ap.parse_args()
    rows = []
    cases = [(int(n), kind, pl) for n in a.sizes.split(",") for kind in a.kinds.split(",")
             for pl in a.planners.split(",")]
    for n, kind, pl in cases:
        if kind == "maze" and n > a.maze_max and pl == "tracc":
            rows.append({"kind": kind, "n": n, "planner": pl,
                         "skipped": f"side > --maze-max {a.maze_max}"})
            continue
        rep = 1 if n >= 10000 else a.repeat
        r = run_case(kind, n, rep, pl)
        rows.append(r)
        print(f"{kind} {n}² {pl}: " + (r.get("error") or r.get("skipped") or
              f"{r['seconds']:.3f} s, {r['seconds'] / r['label']:.1f}× label, "
              f"{r['peak_bytes_per_cell']:.1f} B/cell"), file=sys.stderr, flush=True)
    cold, warm = startup()
    by = {(r["kind"], r["n"], r["planner"]): r for r in rows
          if "error" not in r and "skipped" not in r}
    growth = ""
    for pl in a.planners.split(","):
        if ("random", 1000, pl) in by and ("random", 4000, pl) in by:
            g = by[("random", 4000, pl)]["seconds"] / by[("random", 1000, pl)]["seconds"]
            growth += (f"\nGrowth, random field, {pl}: time(4000²) ÷ time(1000²) = {g:.1f} "
                       "for 16× the cells.\n")
    text = (
        table(rows)
        + "\n"
        + growth
        + f"\nStart-up: `gridcover run -q` {cold:.1f} s with an empty compile cache "
        f"(compiling), {warm:.1f} s with it filled.\n"
    )
    print(text)
    if a.out:
        import numba
        import numpy

        machine = (f"{platform.machine()}, {os.cpu_count()} cores, Python "
                   f"{platform.python_version()}, numpy {numpy.__version__}, numba {numba.__version__}")
        Path(a.out).write_text(
            "# Benchmark results\n\n"
            f"Generated by `python benchmarks/run.py --sizes {a.sizes} --planners {a.planners} "
            f"--out {a.out}` on "
            f"{datetime.date.today().isoformat()}.\n\nMachine: {machine}; shared and noisy, "
            "so read the ratios, not the seconds.\n\n"
            "Columns: *seconds* is the whole `gridcover.cover()` call (best of the runs); "
            "*kernel s* the compiled planner alone; *× label* is seconds ÷ the time of "
            "`scipy.ndimage.label` on the same grid in the same process; *peak B/cell* is the "
            "growth of the process's peak memory during the first `cover()` call, per cell; "
            "the bound ⌈(N−5)/3⌉ is the sensing lower bound for N sensable cells. Fields use "
            "seed 12345 and start at (0, 0).\n\n" + text
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
