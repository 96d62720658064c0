"""Waypoints: the path as poses in the map's world frame (``docs/coordinates.md``).

One waypoint per path cell, at the cell's centre; ``yaw`` is the heading of the move out of
the cell (the last waypoint keeps the heading it arrived with). Written as:

* ``.csv`` — header ``x,y,yaw``;
* ``.json`` — ``{"frame": …, "waypoints": [{"x", "y", "yaw"}, …]}``;
* ``.geojson`` — a FeatureCollection: the path as a LineString, the obstacles found as a
  MultiPoint of cell centres, and the unscanned cells as a MultiPolygon of cell squares;
* ``.yaml`` — shaped like ``nav_msgs/Path``: ``header`` and ``poses`` of
  ``geometry_msgs/PoseStamped`` (orientation a quaternion about z).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import IO, Any

import numpy as np
from numpy.typing import NDArray

from gridcover.errors import GridcoverError
from gridcover.grid import Grid, cell_to_world

__all__ = ["WAYPOINT_SUFFIXES", "waypoints", "write_waypoints"]

WAYPOINT_SUFFIXES = (".csv", ".json", ".geojson", ".yaml", ".yml")


def waypoints(path: NDArray[Any], grid: Grid) -> NDArray[np.float64]:
    """``(n, 3)`` array of ``x, y, yaw`` for the ``(n, 2)`` path cells."""
    xy = cell_to_world(path, grid)
    yaw = np.zeros(len(xy))
    if len(xy) > 1:
        d = np.diff(xy, axis=0)
        yaw[:-1] = np.arctan2(d[:, 1], d[:, 0])
        yaw[-1] = yaw[-2]
    elif grid.origin is not None:
        yaw[:] = grid.origin[2]
    return np.column_stack([xy, yaw])


def _rows(f: IO[str], arr: NDArray[np.float64], fmt: str, sep: str) -> None:
    step = 1 << 16
    for i in range(0, len(arr), step):
        chunk = arr[i : i + step]
        f.write(sep.join(fmt % tuple(r) for r in chunk.tolist()))
        if i + step < len(arr):
            f.write(sep)


def write_waypoints(dest: str | Path, result: Any) -> None:
    """Write ``result``'s path as waypoints; the format is the extension's."""
    p = Path(dest)
    suffix = p.suffix.lower()
    if suffix not in WAYPOINT_SUFFIXES:
        raise GridcoverError(
            f"--waypoints {p}: the name must end in {', '.join(WAYPOINT_SUFFIXES)}"
        )
    grid: Grid = result.grid
    wp = waypoints(result.path, grid)
    res = grid.resolution if grid.resolution is not None else 1.0
    origin = list(grid.origin) if grid.origin is not None else [0.0, 0.0, 0.0]
    frame = {
        "frame_id": "map",
        "resolution": res,
        "origin": origin,
        "height": grid.height,
        "width": grid.width,
    }
    with open(p, "w", encoding="utf-8") as f:
        if suffix == ".csv":
            f.write("x,y,yaw\n")
            _rows(f, wp, "%.6f,%.6f,%.6f", "\n")
            f.write("\n")
        elif suffix == ".json":
            f.write('{"frame": ' + json.dumps(frame) + ', "waypoints": [')
            _rows(f, wp, '{"x": %.6f, "y": %.6f, "yaw": %.6f}', ", ")
            f.write("]}\n")
        elif suffix == ".geojson":
            f.write('{"type": "FeatureCollection", "properties": ' + json.dumps(frame))
            f.write(', "features": [{"type": "Feature", "properties": {"kind": "path"}, ')
            f.write('"geometry": {"type": "LineString", "coordinates": [')
            _rows(f, wp[:, :2], "[%.6f, %.6f]", ", ")
            f.write("]}}, ")
            found = cell_to_world(result.obstacles_found, grid)
            f.write('{"type": "Feature", "properties": {"kind": "obstacles_found"}, ')
            f.write('"geometry": {"type": "MultiPoint", "coordinates": [')
            _rows(f, found, "[%.6f, %.6f]", ", ")
            f.write("]}}, ")
            f.write('{"type": "Feature", "properties": {"kind": "unscanned"}, ')
            f.write('"geometry": {"type": "MultiPolygon", "coordinates": [')
            _squares(f, result.unsensed, grid)
            f.write("]}}]}\n")
        else:
            _write_path_yaml(f, wp, frame)


def _squares(f: IO[str], cells: NDArray[Any], grid: Grid) -> None:
    """Each cell as a closed square polygon, corners in world coordinates."""
    rc = np.asarray(cells, dtype=np.float64).reshape(-1, 1, 2)
    offsets = np.array([(0.5, -0.5), (0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5), (0.5, -0.5)])
    corners = cell_to_world((rc + offsets).reshape(-1, 2), grid).reshape(-1, 5, 2)
    step = 1 << 14
    for i in range(0, len(corners), step):
        part = corners[i : i + step].tolist()
        text = ", ".join(
            "[[" + ", ".join(f"[{x:.6f}, {y:.6f}]" for x, y in ring) + "]]" for ring in part
        )
        f.write(("" if i == 0 else ", ") + text)


def _write_path_yaml(f: IO[str], wp: NDArray[np.float64], frame: dict[str, Any]) -> None:
    f.write("# nav_msgs/Path, written by gridcover\n")
    f.write("header:\n  frame_id: map\n")
    f.write(f"resolution: {frame['resolution']!r}\norigin: {frame['origin']!r}\nposes:\n")
    step = 1 << 14
    for i in range(0, len(wp), step):
        out = []
        for x, y, yaw in wp[i : i + step].tolist():
            qz, qw = math.sin(yaw / 2), math.cos(yaw / 2)
            out.append(
                "- header:\n    frame_id: map\n  pose:\n"
                f"    position: {{x: {x:.6f}, y: {y:.6f}, z: 0.0}}\n"
                f"    orientation: {{x: 0.0, y: 0.0, z: {qz:.6f}, w: {qw:.6f}}}\n"
            )
        f.write("".join(out))
