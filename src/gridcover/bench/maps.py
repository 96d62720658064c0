"""The map side of the bench: map arguments → :class:`MapSpec`, their grids, their starts.

A map argument is a file, a folder (its ``.map``/``.yaml``/``.yml``/``.txt`` files) or a
generated family ``gen:KIND[:size=N|HxW][:seeds=A-B|a,b,c][:key=value]``.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gridcover.errors import GridcoverError
from gridcover.grid import FREE, Grid

__all__ = ["MAP_SUFFIXES", "MapSpec", "expand_maps", "load_spec", "starts_for"]

MAP_SUFFIXES = (".map", ".yaml", ".yml", ".txt")


@dataclass(frozen=True)
class MapSpec:
    """A map to bench: a file, or a generated field (``gen:KIND:...``)."""

    id: str
    family: str
    source: str


def expand_maps(items: Iterable[str]) -> list[MapSpec]:
    """Files, folders (their ``.map``/``.yaml``/``.txt`` files) and ``gen:`` families."""
    out: list[MapSpec] = []
    for item in items:
        if item.startswith("gen:"):
            out += _expand_gen(item)
            continue
        p = Path(item)
        if p.is_dir():
            files = sorted(f for f in p.rglob("*") if f.suffix.lower() in MAP_SUFFIXES)
            if not files:
                raise GridcoverError(f"{p}: no map files (.map, .yaml, .txt) in this folder")
            out += [MapSpec(str(f), f.parent.name, str(f)) for f in files]
        elif p.is_file():
            out.append(MapSpec(str(p), p.parent.name or "maps", str(p)))
        else:
            raise GridcoverError(f"{item}: no such map file or folder")
    return out


def _expand_gen(item: str) -> list[MapSpec]:
    parts = item.split(":")
    kind = parts[1] if len(parts) > 1 else ""
    from gridcover.generate import GENERATORS

    if kind not in GENERATORS:
        raise GridcoverError(f"{item}: unknown generator {kind!r} (known: {', '.join(GENERATORS)})")
    opts = {"size": "64", "seeds": "0-4"}
    for kv in parts[2:]:
        if "=" not in kv:
            raise GridcoverError(f"{item}: expected key=value, got {kv!r}")
        k, v = kv.split("=", 1)
        opts[k] = v
    seeds_text = opts.pop("seeds")
    try:
        if "-" in seeds_text:
            a, b = (int(x) for x in seeds_text.split("-", 1))
            seeds = list(range(a, b + 1))
        else:
            seeds = [int(x) for x in seeds_text.split(",")]
        size = [int(x) for x in opts.pop("size").split("x")]
    except ValueError:
        raise GridcoverError(f"{item}: seeds and size must be integers") from None
    h, w = (size[0], size[0]) if len(size) == 1 else (size[0], size[1])
    extra = ":".join(f"{k}={v}" for k, v in sorted(opts.items()))
    fam = f"gen:{kind}" + (f":{extra}" if extra else "")
    return [
        MapSpec(
            f"{fam}:size={h}x{w}:seed={s}",
            fam,
            json.dumps({"kind": kind, "h": h, "w": w, "seed": s, "opts": opts}),
        )
        for s in seeds
    ]


def load_spec(spec: MapSpec) -> Grid:
    """The grid of a :class:`MapSpec`."""
    if spec.id.startswith("gen:"):
        from gridcover.generate import GENERATORS

        d = json.loads(spec.source)
        gen = GENERATORS[d["kind"]]
        opts = {k: float(v) for k, v in d["opts"].items()}
        try:
            return gen(d["h"], d["w"], d["seed"], **opts)
        except TypeError as e:
            raise GridcoverError(f"{spec.id}: {e}") from None
    import warnings

    from gridcover.io import load_map

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_map(spec.source)


def starts_for(grid: Grid, k: int, key: str) -> list[tuple[int, int]]:
    """``k`` starts in the largest free component: the default start first, then cells drawn
    with a seed derived from ``key`` (so reruns draw the same)."""
    from scipy import ndimage

    lab, n = ndimage.label(grid.cells == FREE)
    if n == 0:
        return []
    first = grid.default_start() if grid.start is None else grid.check_start(grid.start)
    cells = np.argwhere(lab == lab[first])
    seed = int.from_bytes(hashlib.sha256(key.encode()).digest()[:4], "little")
    rng = np.random.default_rng(seed)
    out = [first]
    for idx in rng.permutation(len(cells)):
        if len(out) >= k:
            break
        c = (int(cells[idx][0]), int(cells[idx][1]))
        if c not in out:
            out.append(c)
    return out
