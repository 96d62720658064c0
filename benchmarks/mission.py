"""The Mission API's cost per step from Python, without a journal and with one.

    python benchmarks/mission.py [--size 100] [--planner tracc] [--sensor cross] [--dir DIR]
                                 [--full-steps N]

A mission on a ``size`` x ``size`` random field (20 % obstacles, seed 12345) is fed by a
simulated sensor (a lookup in a precomputed table, not timed); each step's mission calls —
``to_sense()``, ``observe()``, ``next_move()``, ``arrived()`` — are timed together with
``time.perf_counter``. Printed: the median, 90th and 99th percentile per step, for no
journal, a journal with ``synchronous=NORMAL`` (the default) and with ``FULL``
(``durable=True``; only its first ``--full-steps`` steps, as each commit waits for the
disk), then the time ``Mission.resume`` takes to replay the whole NORMAL journal. Every
mission run to its end is checked against ``gridcover.cover()`` on the same field (the same
path). The journals go to ``--dir`` (default: a temporary folder; put it on the disk the
robot would use, as FULL's cost is the disk's ``fsync``).
"""

from __future__ import annotations

import argparse
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

import gridcover
from gridcover import Mission
from gridcover.generate import random_field


def run(
    grid: gridcover.Grid,
    start: tuple[int, int],
    planner: str,
    journal: Path | None,
    durable: bool,
    steps: int | None,
    sensor: str = "cross",
) -> tuple[list[float], Mission]:
    """Drive a mission with the truth of ``grid``; the seconds of each step's calls."""
    truth = (grid.cells == gridcover.OBSTACLE).tolist()
    m = Mission(grid.shape, start, planner, journal=journal, durable=durable, sensor=sensor)
    out: list[float] = []
    clock = time.perf_counter
    while not m.done and (steps is None or len(out) < steps):
        t0 = clock()
        cells = m.to_sense()
        t1 = clock()
        readings = {c: truth[c[0]][c[1]] for c in cells}  # the robot: not timed
        t2 = clock()
        m.observe(readings)
        nxt = m.next_move()
        if nxt is not None:
            m.arrived(nxt)
        out.append((t1 - t0) + (clock() - t2))
    return out, m


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=100)
    ap.add_argument("--planner", default="tracc")
    ap.add_argument("--sensor", default="cross")
    ap.add_argument("--dir", type=Path, default=None, help="where the journals go")
    ap.add_argument("--full-steps", type=int, default=2000, help="steps timed with FULL")
    a = ap.parse_args()
    grid = random_field(a.size, a.size, 12345, density=0.2)
    start = grid.default_start()
    ref = gridcover.cover(grid, start, a.planner, sensor=a.sensor)
    gridcover.Mission(grid.shape, start, a.planner, sensor=a.sensor)  # compile before timing
    tmp = tempfile.TemporaryDirectory()
    folder = a.dir or Path(tmp.name)
    folder.mkdir(parents=True, exist_ok=True)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    cases = [
        ("no journal", None, False, None),
        ("journal, synchronous=NORMAL", folder / f"normal-{stamp}.db", False, None),
        ("journal, synchronous=FULL (durable)", folder / f"full-{stamp}.db", True, a.full_steps),
    ]
    moves = ref.metrics["moves"]
    print(f"{a.size}x{a.size} random field (20 %), {a.planner}, {a.sensor}, {moves:,} moves;")
    print(f"{platform.python_version()} on {platform.machine()}, {time.strftime('%Y-%m-%d')}")
    print()
    print("| mission | steps timed | median µs/step | p90 | p99 | same path as cover() |")
    print("| --- | ---: | ---: | ---: | ---: | --- |")
    normal = None
    for name, journal, durable, steps in cases:
        times, m = run(grid, start, a.planner, journal, durable, steps, a.sensor)
        us = np.array(times) * 1e6
        same = "—"
        if m.done:
            same = "yes" if np.array_equal(m.result().path, ref.path) else "NO"
        m.close()
        if journal is not None and not durable:
            normal = journal
        p50, p90, p99 = np.percentile(us, [50, 90, 99])
        print(f"| {name} | {len(us):,} | {p50:.1f} | {p90:.1f} | {p99:.1f} | {same} |")
    if normal is not None:
        size = normal.stat().st_size
        t0 = time.perf_counter()
        m = Mission.resume(normal)
        took = time.perf_counter() - t0
        print()
        print(
            f"Mission.resume of the NORMAL journal ({size / 1e6:.1f} MB, every step replayed "
            f"through the kernel): {took:.2f} s; done: {m.done}."
        )
    tmp.cleanup()


if __name__ == "__main__":
    main()
