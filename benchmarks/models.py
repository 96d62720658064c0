"""Moves of tracc, tracc-plus and bsa under each sensor and motion model on 120x120 fields.

    python benchmarks/models.py [--size N]

Prints a Markdown table (moves; ``!`` marks a run that is not complete, ``-`` a pair the
planner does not support). The table in docs/planners.md ("Sensors other than the cross,
and diagonal moves") comes from this script. Moves only: no timing.
"""

from __future__ import annotations

import argparse

import numpy as np

import gridcover
from gridcover.errors import InvalidParameterError
from gridcover.generate import rooms

PLANNERS = ("tracc", "tracc-plus", "bsa")
SENSORS = ("cross", "square", "disc:2", "disc:3:los")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=120)
    n = ap.parse_args().size
    fields = {
        "open": np.zeros((n, n), bool),
        "10 % random": np.random.default_rng(1).random((n, n)) < 0.1,
        "rooms": rooms(n, n, 3).cells != 0,
    }
    cols = [f"{p} m{m}" for p in PLANNERS for m in (4, 8)]
    print("| field | sensor | " + " | ".join(cols) + " |")
    print("| --- | --- | " + " | ".join("---:" for _ in cols) + " |")
    for name, g in fields.items():
        g = g.copy()
        g[0, 0] = False
        for sens in SENSORS:
            row = []
            for p in PLANNERS:
                for m in (4, 8):
                    try:
                        r = gridcover.cover(g, start=(0, 0), planner=p, sensor=sens, motion=m)
                    except InvalidParameterError:
                        row.append("-")
                        continue
                    mark = "" if r.status == "complete" else "!"
                    row.append(f"{r.metrics['moves']:,}{mark}")
            print(f"| {name} | {sens} | " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
