"""Wide sensors: each sensor's run time against the same planner's cross run (issue 13).

    python benchmarks/sensors.py                     # 1000², 20 % obstacles, tracc + tracc-plus
    python benchmarks/sensors.py --planners tracc,tracc-plus,bsa --motions 4,8 \\
        --out benchmarks/RESULTS.md

One field — ``gridcover.generate.random_field(N, N, 12345)`` (numpy ``default_rng(12345)``,
20 % obstacles, the field of ``benchmarks/run.py``), start (0, 0) — and for each planner and
motion model (``--motions``; a planner runs only those it declares) every sensor of
``--sensors``. In one process: first a run of every case on a small field (which compiles
or loads each kernel variant, the footprint sweep's and the metrics'), then ``--repeat``
rounds, each running every case once in turn (so a drift of the shared machine hits them
all alike); the best of each is kept.

A case is timed three ways: the whole ``gridcover.cover()`` call (*total*); the simulator
(``metrics["seconds"]``: the planner and, for a sensor other than the cross, the footprint
sweep after it); and the planner alone (the same call with the sweep replaced by one that
does nothing, :func:`no_sweep`). So *sweep* = simulator − planner and *result* = total −
simulator (building the result: the metrics, ``gridcover.metrics``). The ratios are to the
same planner's cross run with the same motion, in the same process. With ``--out`` the table
replaces the file's ``## Sensors`` section (or is appended as one); the rest of the file is
left as it is. Not a test: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import datetime
import hashlib
import json
import os
import platform
import re
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

import gridcover
import gridcover.generate as G
from gridcover.planners import _footsweep as footsweep
from gridcover.sensors import parse_sensor
from gridcover.trace import RUN_OK

SECTION = "## Sensors"


@contextlib.contextmanager
def no_sweep() -> Iterator[None]:
    """Runs with the footprint sweep replaced by one that does nothing, so ``cover()`` times
    the planner alone — with every parameter and the truth the engine gives it."""
    saved = footsweep.KERNEL
    footsweep.KERNEL = dataclasses.replace(saved, resume=lambda truth, ag, s: (RUN_OK, s))
    try:
        yield
    finally:
        footsweep.KERNEL = saved


def planner_alone(name: str, grid: Any, sensor: str, motion: int) -> tuple[float, int]:
    """Seconds (``metrics["seconds"]``) and moves of the planner without the footprint sweep."""
    with no_sweep():
        r = gridcover.cover(grid, start=(0, 0), planner=name, sensor=sensor, motion=motion)
    return float(r.metrics["seconds"]), int(r.metrics["moves"])


def measure(
    planners: list[str],
    sensors: list[str],
    motions: list[int],
    n: int,
    density: float,
    repeat: int,
) -> list[dict[str, Any]]:
    grid = G.random_field(n, n, 12345, density)
    small = G.random_field(24, 24, 1, density)
    cases = [
        (p, m, s)
        for p in planners
        for m in motions
        if m in gridcover.get_planner(p).motions
        for s in sensors
    ]
    for p, m, s in cases:  # compile or load every kernel variant, the sweep's, the metrics'
        gridcover.cover(small, start=(0, 0), planner=p, sensor=s, motion=m)
        planner_alone(p, small, s, m)
    best: dict[tuple[str, int, str], dict[str, Any]] = {}
    for rnd in range(repeat):
        for p, m, s in cases:
            t = time.perf_counter()
            r = gridcover.cover(grid, start=(0, 0), planner=p, sensor=s, motion=m)
            total = time.perf_counter() - t
            alone, alone_moves = planner_alone(p, grid, s, m)
            row = best.setdefault(
                (p, m, s),
                {
                    "planner": p,
                    "motion": m,
                    "sensor": s,
                    "moves": int(r.metrics["moves"]),
                    "sweep_moves": int(r.metrics["moves"]) - alone_moves,
                    "trips": int(r.stats.get("footprint_trips", 0)),
                    "coverage": float(r.metrics["coverage"]),
                    "path_sha256": hashlib.sha256(
                        np.ascontiguousarray(r.path).tobytes()
                    ).hexdigest(),
                    "total": total,
                    "sim": r.metrics["seconds"],
                    "planner_s": alone,
                },
            )
            row["total"] = min(row["total"], total)
            row["sim"] = min(row["sim"], r.metrics["seconds"])
            row["planner_s"] = min(row["planner_s"], alone)
            print(f"round {rnd + 1}: {p} motion {m} {s}: {total:.3f} s", file=sys.stderr)
    return [best[c] for c in cases]


def table(rows: list[dict[str, Any]]) -> str:
    lines = [
        "| planner | motion | sensor | moves | sweep moves | trips | total s | ÷ cross "
        "| simulator s | ÷ cross | planner s | sweep s | result s | coverage |",
        "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    cross = {
        (r["planner"], r["motion"]): r for r in rows if parse_sensor(r["sensor"]).name == "cross"
    }
    for r in rows:
        c = cross.get((r["planner"], r["motion"]))
        ratio = sim_ratio = ""
        if c:
            ratio = f"{r['total'] / c['total']:.2f}"
            ratio = f"**{ratio}**" if r["total"] / c["total"] > 3 else ratio
            sim_ratio = f"{r['sim'] / c['sim']:.2f}"
        sweep = max(0.0, r["sim"] - r["planner_s"])
        result = max(0.0, r["total"] - r["sim"])
        lines.append(
            f"| {r['planner']} | {r['motion']} | {r['sensor']} | {r['moves']:,} | "
            f"{r['sweep_moves']:,} | {r['trips']} | {r['total']:.3f} | {ratio} | "
            f"{r['sim']:.3f} | {sim_ratio} | {r['planner_s']:.3f} | {sweep:.3f} | "
            f"{result:.3f} | {r['coverage']:.4f} |"
        )
    over = []
    for r in rows:
        c = cross.get((r["planner"], r["motion"]))
        if c and r["total"] > 3 * c["total"]:
            parts = {
                "the planner": r["planner_s"],
                "the footprint sweep": r["sim"] - r["planner_s"],
                "the result": r["total"] - r["sim"],
            }
            most = max(parts, key=lambda k: parts[k])
            over.append(
                f"{r['planner']} motion {r['motion']} {r['sensor']} "
                f"({r['total'] / c['total']:.1f}×; most of it {most}: {parts[most]:.2f} s, "
                f"the whole call {r['total']:.2f} s)"
            )
    lines.append("")
    lines.append("Over 3× the cross: " + ("; ".join(over) if over else "none") + ".")
    return "\n".join(lines)


def section(text: str, command: str, n: int, density: float, repeat: int) -> str:
    import numba

    machine = (
        f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"numpy {np.__version__}, numba {numba.__version__}"
    )
    return (
        f"{SECTION}\n\n"
        f"Generated by `{command}` on {datetime.date.today().isoformat()}.\n\n"
        f"Machine: {machine}; shared and noisy, so read the ratios, not the seconds.\n\n"
        f"Field: `random_field({n}, {n}, 12345, {density:g})`, start (0, 0); best of {repeat} "
        "rounds, every case once a round. *total*: the whole `gridcover.cover()` call; "
        '*simulator*: `metrics["seconds"]` (the planner, then the footprint sweep for a sensor '
        "other than the cross); *planner*: the planner alone (the same call with the sweep "
        "replaced by one that does nothing); *sweep* = simulator − planner; "
        "*result* = total − simulator (building the result: the metrics); "
        "÷ cross: against the same planner's cross run with the same motion, in the same "
        "process (**bold** above 3). *sweep moves*, *trips*: the footprint sweep's.\n\n"
        + text
        + "\n"
    )


def write_section(path: Path, body: str) -> None:
    """Replace the ``## Sensors`` section of ``path`` (up to the next ``## `` heading or the
    end) with ``body``, or append it; nothing else in the file changes."""
    old = path.read_text() if path.exists() else ""
    pat = re.compile(rf"^{re.escape(SECTION)}\n.*?(?=^## |\Z)", re.S | re.M)
    if pat.search(old):
        new = pat.sub(lambda _: body + ("\n" if not body.endswith("\n\n") else ""), old, 1)
        new = new.rstrip("\n") + "\n"
    else:
        new = old.rstrip("\n") + ("\n\n" if old else "") + body
    path.write_text(new)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1000, help="the field's side")
    ap.add_argument("--density", type=float, default=0.2, help="obstacle density")
    ap.add_argument("--planners", default="tracc,tracc-plus", help="comma-separated planners")
    ap.add_argument(
        "--sensors", default="cross,square,disc:2,disc:3,disc:3:los", help="comma-separated"
    )
    ap.add_argument(
        "--motions",
        default="4",
        help="comma-separated motion models (4, 8), each planner only with those it declares",
    )
    ap.add_argument("--repeat", type=int, default=3, help="rounds (best is kept)")
    ap.add_argument("--out", help="write the table as the '## Sensors' section of this file")
    ap.add_argument(
        "--hashes", help="also write each case's path (SHA-256) to this JSON file, to compare"
    )
    a = ap.parse_args()
    sensors = a.sensors.split(",")
    if "cross" not in sensors:
        sensors.insert(0, "cross")
    motions = [int(m) for m in a.motions.split(",")]
    rows = measure(a.planners.split(","), sensors, motions, a.size, a.density, a.repeat)
    text = table(rows)
    print(text)
    if a.hashes:
        keys = (f"{r['planner']} motion {r['motion']} {r['sensor']}" for r in rows)
        hashes = {k: r["path_sha256"] for k, r in zip(keys, rows, strict=True)}
        Path(a.hashes).write_text(json.dumps(hashes, indent=1, sort_keys=True) + "\n")
    if a.out:
        argv = sys.argv[1:]
        keep = [
            x
            for q, x in enumerate(argv)
            if not x.startswith("--hashes") and not (q > 0 and argv[q - 1] == "--hashes")
        ]
        command = " ".join(["python benchmarks/sensors.py", *keep])
        write_section(Path(a.out), section(text, command, a.size, a.density, a.repeat))
    return 0


if __name__ == "__main__":
    sys.exit(main())
