"""Golden traces: every planner's path, cell for cell, on the reference maps.

``tests/data/golden_paths.json`` holds, per case, the moves, the status and a SHA-256 of the
path and of the step kinds, written by a run of the code as it was when the file was made.
``tests/test_golden.py`` checks that the code of today gives the same. A change that alters
a path on purpose rewrites the file, and its commit message says why::

    python tests/golden.py --write      # after a deliberate change of behaviour
"""

from __future__ import annotations

import hashlib
import json
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

import gridcover
import gridcover.generate as G
from gridcover import Grid
from gridcover.io import load_map

HERE = Path(__file__).parent
GOLDEN = HERE / "data" / "golden_paths.json"

#: Parameter sets run besides each planner's defaults.
VARIANTS: dict[str, list[dict[str, Any]]] = {
    "tracc": [{"sweep": "list"}, {"skip_sensed": True}, {"sweep": "list", "skip_sensed": True}],
    "ccdstar": [{"alpha": 0.0}, {"radius": 4, "alpha": 1.0}],
    "lsp": [{"enclosure": 0}],
    "lssp": [{"turn_cost": 0}, {"enclosure": 5, "turn_cost": 3}],
}


def _maze(h: int, w: int, seed: int) -> np.ndarray:
    sys.path.insert(0, str(HERE))
    from test_tracc_adversarial import maze

    return maze(h, w, seed)


def maps() -> list[tuple[str, Grid, tuple[int, int]]]:
    out = [(n, gridcover.get_scenario(n).grid(), (0, 0)) for n in gridcover.scenario_names()]
    out += [
        ("random", G.random_field(23, 31, 5), (0, 0)),
        ("random-far-start", G.random_field(23, 31, 5), (20, 28)),
        ("random-dense", G.random_field(30, 30, 6, density=0.35), (0, 0)),
        ("rooms", G.rooms(48, 60, 2), (0, 0)),
        ("rooms-mid-start", G.rooms(48, 60, 2), (25, 31)),
        ("maze", Grid(_maze(21, 31, 3)), (1, 1)),
        ("tunnels", G.tunnels(33, 40, 1), (0, 0)),
        ("pockets", G.pockets(36, 36, 2), (0, 0)),
        ("open-odd", G.open_field(13, 17), (6, 9)),
        ("column", Grid(np.zeros((17, 1), np.uint8)), (0, 0)),
        ("row", Grid(np.zeros((1, 17), np.uint8)), (0, 0)),
        ("single", Grid(np.zeros((1, 1), np.uint8)), (0, 0)),
    ]
    for real in ("arena.map", "lak105d.map", "TenByTen.yaml"):
        g = load_map(HERE / "data" / real)
        out.append((real, g, g.default_start()))
    return out


def _free_start(grid: Grid, start: tuple[int, int]) -> tuple[int, int]:
    return start if grid.cells[start] == 0 else grid.default_start()


def cases() -> Iterator[tuple[str, str, dict[str, Any], Grid, tuple[int, int], int | None]]:
    """``(id, planner, params, grid, start, budget)`` for every golden case."""
    for name, grid, start in maps():
        start = _free_start(grid, start)
        for planner in gridcover.planner_names():
            for params in [{}, *VARIANTS.get(planner, [])]:
                tag = ",".join(f"{k}={v}" for k, v in sorted(params.items()))
                yield f"{planner}[{tag}]/{name}", planner, params, grid, start, None
    rooms = G.rooms(30, 34, 4)
    for planner in gridcover.planner_names():
        for budget in (0, 1, 57, 400):
            yield f"{planner}/rooms-30x34/budget={budget}", planner, {}, rooms, (0, 0), budget


def digest(r: gridcover.CoverageResult) -> dict[str, Any]:
    """What the golden file keeps of a run."""
    return {
        "moves": int(r.metrics["moves"]),
        "status": r.status,
        "path": hashlib.sha256(np.ascontiguousarray(r.path, np.int32).tobytes()).hexdigest()[:24],
        "kinds": hashlib.sha256(np.ascontiguousarray(r.step_kinds).tobytes()).hexdigest()[:24],
    }


def run_case(planner: str, params: dict[str, Any], grid: Grid, start: Any, budget: Any) -> Any:
    return gridcover.cover(grid, start=start, planner=planner, budget=budget, **params)


def compute() -> dict[str, dict[str, Any]]:
    return {cid: digest(run_case(p, ps, g, s, b)) for cid, p, ps, g, s, b in cases()}


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit("usage: python tests/golden.py --write")
    data = compute()
    GOLDEN.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    print(f"wrote {GOLDEN}: {len(data)} cases")
