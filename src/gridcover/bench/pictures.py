"""The pictured runs of a bench: which runs ``paths.png`` shows, and their saved files.

``paths.png`` shows each planner's path on one map and start: the smallest map of at least
32×32 cells with obstacles (else the smallest), so that the paths can be told apart. The
runner (:mod:`gridcover.bench.run`) decides that choice when it runs and saves the path of
every pictured run as ``DIR/paths/<name>.npz``; the report (:mod:`gridcover.bench.report`)
reads those files and runs nothing. Both apply :func:`choose` — the runner to every run of
the bench, the report to the runs with a saved file — so after a bench they agree.

One file per run, ``numpy.savez_compressed``, no pickled objects (keys: :data:`KEYS`):

- ``schema`` — :data:`PATH_SCHEMA`
- ``map``, ``family``, ``planner``, ``params`` (JSON, sorted keys), ``label`` — strings, as in
  ``results.csv`` (``label``: the planner and its parameters, as in ``summary.md``)
- ``start`` — ``int32`` ``(2,)``: row, column
- ``cells`` — ``uint8`` ``(h, w)``: the grid (0 free, 1 obstacle, 2 outside)
- ``path`` — ``int32`` ``(n, 2)``: the path's cells, row and column
- ``moves`` — ``int64``; ``coverage`` — ``float64``: the run's metrics

This module imports only numpy, so that the runner and the report share it without
importing each other.
"""

from __future__ import annotations

import hashlib
import os
import re
import zipfile
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "KEYS",
    "PATHS_DIR",
    "PATH_SCHEMA",
    "Key",
    "SavedPath",
    "choose",
    "file_name",
    "label",
    "load_paths",
    "save_path",
]

PATH_SCHEMA = "gridcover.bench.path/1"
PATHS_DIR = "paths"
KEYS = (
    "schema",
    "map",
    "family",
    "planner",
    "params",
    "label",
    "start",
    "cells",
    "path",
    "moves",
    "coverage",
)
MIN_CELLS = 32 * 32

# (map, planner, params JSON, start "r,c"): a run's identity in results.csv
Key = tuple[str, str, str, str]


def label(planner: str, params: dict[str, Any]) -> str:
    """A planner and its parameter set as one name: ``tracc sweep=list``."""
    return planner + "".join(f" {k}={v}" for k, v in sorted(params.items()))


def choose(candidates: Iterable[tuple[int, int, str, str]]) -> tuple[str, str] | None:
    """The pictured ``(map, start)`` among ``(cells, free, map, start)`` candidates: the
    smallest map of at least 32×32 cells with obstacles, else the smallest; ties by map id,
    then by start (as text). ``None`` if there are no candidates."""
    cands = list(candidates)
    pick = [c for c in cands if c[0] >= MIN_CELLS and c[1] < c[0]] or cands
    if not pick:
        return None
    _, _, map_id, start = min(pick, key=lambda c: (c[0], c[2], c[3]))
    return map_id, start


def file_name(key: Key) -> str:
    """The file name of a run's saved path: readable, and unique by a hash of the key."""
    map_id, planner, _, start = key
    digest = hashlib.sha256("\0".join(key).encode()).hexdigest()[:12]
    name = map_id if map_id.startswith("gen:") else Path(map_id).stem
    parts = [name[-40:], planner, start]
    safe = "_".join(re.sub(r"[^A-Za-z0-9]+", "-", p).strip("-") or "x" for p in parts)
    return f"{safe}_{digest}.npz"


@dataclass(frozen=True)
class SavedPath:
    """One saved run's path, as read back from its file."""

    map: str
    family: str
    planner: str
    params: str
    label: str
    start: tuple[int, int]
    cells: NDArray[np.uint8]
    path: NDArray[np.int32]
    moves: int
    coverage: float

    @property
    def key(self) -> Key:
        return (self.map, self.planner, self.params, f"{self.start[0]},{self.start[1]}")


def save_path(
    folder: Path,
    *,
    map_id: str,
    family: str,
    planner: str,
    params: str,
    run_label: str,
    start: tuple[int, int],
    cells: NDArray[Any],
    path: NDArray[Any],
    moves: int,
    coverage: float,
) -> Path:
    """Write one run's path file into ``folder`` (atomically: a whole file or none)."""
    folder.mkdir(parents=True, exist_ok=True)
    key: Key = (map_id, planner, params, f"{start[0]},{start[1]}")
    target = folder / file_name(key)
    tmp = target.with_name(target.name + ".tmp")
    with open(tmp, "wb") as f:
        np.savez_compressed(
            f,
            schema=np.array(PATH_SCHEMA),
            map=np.array(map_id),
            family=np.array(family),
            planner=np.array(planner),
            params=np.array(params),
            label=np.array(run_label),
            start=np.array(start, dtype=np.int32),
            cells=np.ascontiguousarray(cells, dtype=np.uint8),
            path=np.ascontiguousarray(path, dtype=np.int32).reshape(-1, 2),
            moves=np.int64(moves),
            coverage=np.float64(coverage),
        )
    os.replace(tmp, target)
    return target


def load_paths(folder: Path) -> list[SavedPath]:
    """Every readable path file in ``folder`` (none if it does not exist); files of another
    schema or damaged ones are skipped."""
    out: list[SavedPath] = []
    if not folder.is_dir():
        return out
    for f in sorted(folder.glob("*.npz")):
        try:
            with np.load(f, allow_pickle=False) as z:
                if set(KEYS) - set(z.files) or str(z["schema"]) != PATH_SCHEMA:
                    continue
                r, c = (int(x) for x in z["start"])
                out.append(
                    SavedPath(
                        map=str(z["map"]),
                        family=str(z["family"]),
                        planner=str(z["planner"]),
                        params=str(z["params"]),
                        label=str(z["label"]),
                        start=(r, c),
                        cells=np.asarray(z["cells"], dtype=np.uint8),
                        path=np.asarray(z["path"], dtype=np.int32).reshape(-1, 2),
                        moves=int(z["moves"]),
                        coverage=float(z["coverage"]),
                    )
                )
        except (OSError, ValueError, KeyError, zipfile.BadZipFile):
            continue
    return out
