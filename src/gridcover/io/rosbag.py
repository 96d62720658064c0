"""A run as a ROS 2 bag: a rosbag2 folder with MCAP storage (``gridcover run --rosbag DIR``).

Written with `rosbags <https://gitlab.com/ternaris/rosbags>`_ (the ``ros`` extra): pure
Python, no ROS installation, and it writes the rosbag2 folder (``metadata.yaml`` beside the
``.mcap`` file) with each topic's message definition, so ``ros2 bag play`` and Foxglove need
nothing else. The topics, all in the frame ``frame_id`` (default ``map``):

* ``/map`` — ``nav_msgs/msg/OccupancyGrid``, the map as loaded, once at the start: the map's
  resolution and origin (ROS map_server's: the lower-left cell's pose; 1 and ``(0, 0, 0)``
  for maps without them), 0 free, 100 obstacle, -1 outside the area. Offered
  transient-local (latched), as ``map_server`` does.
* ``/coverage/pose`` — ``geometry_msgs/msg/PoseStamped``, one per path cell, in order: the
  waypoints of ``--waypoints FILE.csv`` (:func:`gridcover.io.waypoints.waypoints`, cells
  mode: the same x, y and yaw), stamped as if driven at ``speed`` (m/s; cells/s on maps
  without a resolution) from the start.
* ``/coverage/known`` — ``nav_msgs/msg/OccupancyGrid`` of what the robot knows: the cells its
  sensor has seen by then with the map's value, -1 for every cell not seen yet (and for
  outside cells), at every ``known_every``-th path cell from the start and at the last one.
* ``/coverage/path`` — ``nav_msgs/msg/Path``, the whole path (the same poses), once at the end.

The row order is ROS's: an OccupancyGrid's ``data`` starts at the origin's row, the bottom of
the map, where gridcover's row 0 is the top — the rows are flipped.

The knowledge is rebuilt from the path: a cell is known from the first step at which it lies
in the visible footprint of a cell entered (the verifier's own sensing,
:mod:`gridcover.verify`, for any sensor and line of sight), with the map's value. A run
with ``faults=`` may have read some cells wrong; the bag shows what a perfect sensor read.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gridcover.errors import GridcoverError, MissingExtraError
from gridcover.grid import FREE, OBSTACLE, Grid
from gridcover.io.waypoints import check_frame_id, waypoints
from gridcover.journal import ARRIVED, FAILED, READING
from gridcover.route import check_speed

__all__ = [
    "DEFAULT_SPEED",
    "KNOWN_MESSAGES",
    "TOPICS",
    "BagSummary",
    "check_rosbag_dir",
    "default_known_every",
    "known_steps",
    "write_mission_rosbag",
    "write_rosbag",
]

DEFAULT_SPEED = 0.5  #: m/s (cells/s on maps without a resolution) the poses are stamped at
KNOWN_MESSAGES = 100  #: about how many /coverage/known messages a run gets by default
#: the topics written, and their message types
TOPICS = {
    "/map": "nav_msgs/msg/OccupancyGrid",
    "/coverage/path": "nav_msgs/msg/Path",
    "/coverage/pose": "geometry_msgs/msg/PoseStamped",
    "/coverage/known": "nav_msgs/msg/OccupancyGrid",
}


@dataclass(frozen=True)
class BagSummary:
    """What :func:`write_rosbag` wrote: the folder, and the messages on each topic."""

    path: Path
    counts: dict[str, int]
    known_every: int
    duration: float  #: seconds from the first message to the last

    def describe(self) -> str:
        """``wrote DIR (rosbag2, MCAP): 1 /map, 57 /coverage/pose, ...``"""
        parts = ", ".join(f"{n} {t}" for t, n in self.counts.items())
        return f"wrote {self.path} (rosbag2, MCAP; {self.duration:.1f} s): {parts}"


def _rosbags() -> Any:
    try:
        import rosbags.rosbag2
        import rosbags.typesys
    except ImportError as e:  # the ros extra
        raise MissingExtraError("ros", "--rosbag", e.name or "rosbags") from None
    return rosbags


def check_rosbag_dir(out_dir: str | Path, *, overwrite: bool = False) -> Path:
    """Refuse, before any work, a bag folder that cannot be written: one whose parent folder
    does not exist, a file, or a folder that is not empty — unless ``overwrite`` and it is a
    rosbag2 folder (a ``metadata.yaml`` and files only: gridcover never deletes anything
    else). Also checks that ``rosbags`` is installed. Returns the path."""
    _rosbags()
    p = Path(out_dir)
    parent = p.absolute().parent
    if not parent.is_dir():
        raise GridcoverError(f"--rosbag {out_dir}: the folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise GridcoverError(f"--rosbag {out_dir}: cannot write into the folder {parent}")
    if p.exists() and not p.is_dir():
        raise GridcoverError(f"--rosbag {out_dir}: is a file; give a folder name")
    if p.is_dir() and any(p.iterdir()):
        if not overwrite:
            raise GridcoverError(
                f"--rosbag {out_dir}: the folder is not empty; give --overwrite to replace it"
            )
        if not (p / "metadata.yaml").is_file() or any(q.is_dir() for q in p.iterdir()):
            raise GridcoverError(
                f"--rosbag {out_dir}: not a rosbag2 folder (a metadata.yaml and files only); "
                "--overwrite replaces only a bag"
            )
    return p


def default_known_every(path_cells: int) -> int:
    """The ``known_every`` that gives about :data:`KNOWN_MESSAGES` knowledge messages."""
    return max(1, math.ceil((path_cells - 1) / KNOWN_MESSAGES))


def known_steps(grid: Grid, result: Any) -> NDArray[np.int64]:
    """``(h, w)``: for each cell, the index of the first path cell from which the robot's
    sensor saw it (its own entry counts), :data:`numpy.iinfo(np.int64).max` if never.

    The verifier's footprints and line of sight (:mod:`gridcover.verify`), on ``grid`` with
    the result's sensor."""
    from gridcover.verify import first_seen

    seen: NDArray[np.int64] = first_seen(
        grid, result.path, getattr(result, "sensor", None) or "cross"
    )
    return seen


def occupancy(cells: NDArray[Any]) -> NDArray[np.int8]:
    """A grid's cell codes as an OccupancyGrid's ``data``: 0 free, 100 obstacle, -1 else
    (outside), rows flipped to ROS's order (the bottom row first), flattened.

    >>> occupancy(np.array([[0, 1], [2, 0]], np.uint8)).tolist()  # top row: free, obstacle
    [-1, 0, 0, 100]
    """
    c = np.asarray(cells)
    out = np.full(c.shape, -1, np.int8)
    out[c == FREE] = 0
    out[c == OBSTACLE] = 100
    return np.ascontiguousarray(out[::-1]).reshape(-1)


def _snapshots(grid: Grid, seen: NDArray[np.int64], steps: list[int]) -> Iterator[NDArray[np.int8]]:
    full = occupancy(grid.cells)
    order = seen[::-1].reshape(-1)  # the same flip as occupancy()
    for k in steps:
        yield np.where(order <= k, full, np.int8(-1)).astype(np.int8)


def _quaternion(yaw: float) -> tuple[float, float]:
    return math.sin(yaw / 2), math.cos(yaw / 2)


def write_rosbag(
    out_dir: str | Path,
    result: Any,
    *,
    speed: float = DEFAULT_SPEED,
    known_every: int | None = None,
    overwrite: bool = False,
    frame_id: str = "map",
    start_ns: int | None = None,
) -> BagSummary:
    """Write ``result`` (a :class:`~gridcover.result.CoverageResult`) as a rosbag2 folder
    with MCAP storage at ``out_dir`` (the module docstring says what it holds).

    Parameters
    ----------
    speed
        The nominal speed the poses are stamped at: metres per second, or cells per second
        on a map without a resolution.
    known_every
        A ``/coverage/known`` message every this many path cells (and one at the last);
        default :func:`default_known_every`: about :data:`KNOWN_MESSAGES` of them.
    overwrite
        Replace a bag already at ``out_dir`` (see :func:`check_rosbag_dir`).
    start_ns
        The start's time stamp, nanoseconds since the Unix epoch (default: now).

    The bag is written into a new folder beside ``out_dir`` and moved there when complete,
    so a failure leaves no half-written bag (and the old one, with ``overwrite``).
    """
    _rosbags()
    out = check_rosbag_dir(out_dir, overwrite=overwrite)
    check_speed(speed, None)
    grid: Grid = result.grid
    path = np.asarray(result.path)
    n = len(path)
    if n == 0:
        raise GridcoverError("the result's path is empty: nothing to write")
    if known_every is None:
        known_every = default_known_every(n)
    if known_every < 1:
        raise GridcoverError(f"--known-every {known_every}: expected a whole number >= 1")
    wp = waypoints(path, grid, "cells")
    dist = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(wp[:, :2], axis=0).T))])
    t0 = time.time_ns() if start_ns is None else int(start_ns)
    stamps = t0 + np.rint(dist / speed * 1e9).astype(np.int64)
    steps = list(range(0, n, known_every))
    if steps[-1] != n - 1:
        steps.append(n - 1)
    known = zip(steps, _snapshots(grid, known_steps(grid, result), steps), strict=True)
    counts = _write(out, grid, occupancy(grid.cells), wp, stamps, t0, known, frame_id)
    return BagSummary(out, counts, known_every, (int(stamps[-1]) - t0) / 1e9)


def write_mission_rosbag(
    out_dir: str | Path,
    path: NDArray[Any],
    events: Sequence[Any],
    shape: tuple[int, int],
    *,
    grid: Grid | None = None,
    outside: NDArray[np.bool_] | None = None,
    walls: NDArray[np.bool_] | None = None,
    overwrite: bool = False,
    frame_id: str = "map",
) -> BagSummary:
    """A journalled mission (``gridcover record MISSION.db --rosbag DIR``) as a bag: the
    same topics as :func:`write_rosbag`, stamped with the journal's own times.

    ``path`` is the mission's path (:attr:`gridcover.Mission.path`), ``events`` the
    journal's rows in order (:func:`gridcover.journal.read`), ``shape`` the mission's,
    ``outside`` and ``walls`` the masks of its map. A pose is stamped at the robot's arrival
    there (the start at the journal's first row); a ``/coverage/known`` message goes with
    every pose, at its time: every reading made before the robot arrived at the next pose
    (read free then an obstacle, or a move that failed: an obstacle), the map's walls known
    from the start. ``/map`` is ``grid`` (``--map``: the map, in its world frame), else the
    mission's own map at its end: what was read and the walls, -1 for the cells never read
    and outside.
    """
    _rosbags()
    out = check_rosbag_dir(out_dir, overwrite=overwrite)
    path = np.asarray(path).reshape(-1, 2)
    n = len(path)
    h, w = shape
    if grid is not None and grid.shape != (h, w):
        raise GridcoverError(f"a {grid.height}x{grid.width} map, the mission is {h}x{w}")
    arrivals = [e for e in events if e.kind == ARRIVED]
    cells = [int(r) * w + int(c) for r, c in path[1:].tolist()]
    if n == 0 or [e.cell for e in arrivals] != cells:
        raise GridcoverError(
            f"the journal's {len(arrivals)} arrivals are not the mission's {max(n - 1, 0)} moves"
        )
    t0 = round((events[0].t if events else time.time()) * 1e9)
    stamps = np.array([t0] + [round(e.t * 1e9) for e in arrivals], np.int64)
    stamps = np.maximum.accumulate(stamps)  # a clock stepped back never reorders the bag
    know = np.full(h * w, -1, np.int8)
    if walls is not None:
        know[walls.reshape(-1)] = 100
    hidden = outside.reshape(-1) if outside is not None else np.zeros(h * w, bool)

    def snapshot() -> NDArray[np.int8]:
        k = np.where(hidden, np.int8(-1), know).reshape(h, w)
        return np.ascontiguousarray(k[::-1]).reshape(-1)  # ROS's row order

    snaps: list[tuple[int, NDArray[np.int8]]] = []
    for e in events:
        if e.kind == ARRIVED:
            snaps.append((len(snaps), snapshot()))
        elif e.kind == READING:
            know[e.cell] = 100 if e.value or know[e.cell] == 100 else 0
        elif e.kind == FAILED:
            know[e.cell] = 100
    snaps.append((len(snaps), snapshot()))
    frame = grid if grid is not None else Grid(np.zeros((h, w), np.uint8))
    map_data = occupancy(grid.cells) if grid is not None else snaps[-1][1]
    wp = waypoints(path, frame, "cells")
    counts = _write(out, frame, map_data, wp, stamps, t0, iter(snaps), frame_id)
    return BagSummary(out, counts, 1, (int(stamps[-1]) - t0) / 1e9)


def _write(
    out: Path,
    grid: Grid,
    map_data: NDArray[np.int8],
    wp: NDArray[np.float64],
    stamps: NDArray[np.int64],
    t0: int,
    known: Iterator[tuple[int, NDArray[np.int8]]],
    frame_id: str,
) -> dict[str, int]:
    """Write the bag into a temporary folder beside ``out`` and move it there."""
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    check_frame_id(frame_id)
    ts = get_typestore(Stores.ROS2_JAZZY)
    T = ts.types
    res = float(grid.resolution) if grid.resolution is not None else 1.0
    ox, oy, oyaw = grid.origin if grid.origin is not None else (0.0, 0.0, 0.0)

    def stamp(ns: int) -> Any:
        return T["builtin_interfaces/msg/Time"](sec=int(ns // 10**9), nanosec=int(ns % 10**9))

    def header(ns: int) -> Any:
        return T["std_msgs/msg/Header"](stamp=stamp(ns), frame_id=frame_id)

    def pose(x: float, y: float, yaw: float) -> Any:
        qz, qw = _quaternion(yaw)
        return T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=qz, w=qw),
        )

    def grid_msg(ns: int, data: NDArray[np.int8]) -> Any:
        info = T["nav_msgs/msg/MapMetaData"](
            map_load_time=stamp(t0),
            resolution=res,
            width=grid.width,
            height=grid.height,
            origin=pose(ox, oy, oyaw),
        )
        return T["nav_msgs/msg/OccupancyGrid"](header=header(ns), info=info, data=data)

    infinite = QosTime(sec=2147483647, nsec=4294967295)  # RMW_DURATION_INFINITE
    latched = Qos(
        QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
        infinite, infinite, QosLiveliness.AUTOMATIC, infinite, False,
    )  # fmt: skip
    counts = dict.fromkeys(TOPICS, 0)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.absolute().parent))
    bag = tmp / out.name  # rosbags names the .mcap after its folder
    try:
        with Writer(bag, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
            conns = {
                topic: writer.add_connection(
                    topic,
                    msgtype,
                    typestore=ts,
                    offered_qos_profiles=[latched] if topic == "/map" else [],
                )
                for topic, msgtype in TOPICS.items()
            }

            def put(topic: str, ns: int, msg: Any) -> None:
                writer.write(conns[topic], ns, ts.serialize_cdr(msg, TOPICS[topic]))
                counts[topic] += 1

            put("/map", t0, grid_msg(t0, map_data))
            poses = []
            nxt = next(known, None)
            for i, (x, y, yaw) in enumerate(wp.tolist()):
                ns = int(stamps[i])
                ps = T["geometry_msgs/msg/PoseStamped"](header=header(ns), pose=pose(x, y, yaw))
                poses.append(ps)
                put("/coverage/pose", ns, ps)
                if nxt is not None and nxt[0] == i:
                    put("/coverage/known", ns, grid_msg(ns, nxt[1]))
                    nxt = next(known, None)
            end = int(stamps[-1])
            put("/coverage/path", end, T["nav_msgs/msg/Path"](header=header(end), poses=poses))
        if out.exists():  # checked: an empty folder, or a bag and --overwrite
            out.rename(tmp / "old")
        bag.rename(out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return counts
