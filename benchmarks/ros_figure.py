"""docs/figures/ros-office.png: a bag written by ``gridcover run --rosbag``, drawn from the
bag's own data as read back by a second reader (``mcap`` with ``mcap_ros2``'s decoder).

    .venv/bin/python benchmarks/ros_figure.py [OUT.png]

Runs TRACC on the office map of tests/data (0.25 m cells), writes the bag into a temporary
folder, and draws two panels: ``/map`` with ``/coverage/path`` (what Foxglove's 3D panel
shows at the end of the bag), and the ``/coverage/known`` message half-way through with the
``/coverage/pose`` messages up to it. Nothing is taken from the run itself: only the bag.
"""

from __future__ import annotations

import math
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.transforms import Affine2D
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

import gridcover
from gridcover.io.rosbag import write_rosbag

ROOT = Path(__file__).resolve().parent.parent
MAP = ROOT / "tests" / "data" / "office" / "map_office_raw.yaml"
OUT = ROOT / "docs" / "figures" / "ros-office.png"
START_NS = 1_767_225_600 * 10**9  # 2026-01-01 00:00 UTC: the same bag every time


def read(folder: Path) -> dict[str, list[tuple[int, object]]]:
    (mcap_file,) = folder.glob("*.mcap")
    out: dict[str, list[tuple[int, object]]] = {}
    with mcap_file.open("rb") as f:
        for _, channel, message, msg in make_reader(
            f, decoder_factories=[DecoderFactory()]
        ).iter_decoded_messages():
            out.setdefault(channel.topic, []).append((message.log_time, msg))
    return out


def draw_grid(ax, msg, cmap) -> None:
    """An OccupancyGrid in the map frame: its data from the origin's row up, turned by the
    origin's yaw about the origin."""
    info = msg.info
    a = np.asarray(msg.data, np.int16).reshape(info.height, info.width)
    codes = np.where(a < 0, 0, np.where(a >= 50, 2, 1))  # unknown, free, obstacle
    ox, oy = info.origin.position.x, info.origin.position.y
    q = info.origin.orientation
    yaw = math.atan2(2 * q.w * q.z, 1 - 2 * q.z * q.z)
    res = info.resolution
    ax.imshow(
        codes,
        origin="lower",
        cmap=cmap,
        vmin=0,
        vmax=2,
        interpolation="nearest",
        extent=(ox, ox + info.width * res, oy, oy + info.height * res),
        transform=Affine2D().rotate_around(ox, oy, yaw) + ax.transData,
    )


def main(out: Path = OUT) -> None:
    grid = gridcover.load_map(MAP, cell_size=0.25)
    result = gridcover.cover(grid, planner="tracc")
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "office"
        write_rosbag(bag, result, start_ns=START_NS)
        msgs = read(bag)
    (_, m), (_, path) = msgs["/map"][0], msgs["/coverage/path"][0]
    known = msgs["/coverage/known"]
    t_mid, k_mid = known[len(known) // 2]
    poses = [p for t, p in msgs["/coverage/pose"] if t <= t_mid]
    cmap = ListedColormap(["#c8c8c8", "#ffffff", "#202020"])
    fig, axes = plt.subplots(1, 2, figsize=(12, 6), constrained_layout=True)
    xy = np.array([(p.pose.position.x, p.pose.position.y) for p in path.poses])
    draw_grid(axes[0], m, cmap)
    axes[0].plot(xy[:, 0], xy[:, 1], color="#1f77b4", lw=0.8)
    axes[0].plot(*xy[0], "o", color="#2ca02c", ms=6, label="start")
    axes[0].plot(*xy[-1], "s", color="#d62728", ms=6, label="end")
    axes[0].set_title(f"/map + /coverage/path\n({len(path.poses)} poses, TRACC, 0.25 m cells)")
    axes[0].legend(loc="lower right")
    draw_grid(axes[1], k_mid, cmap)
    pxy = np.array([(p.pose.position.x, p.pose.position.y) for p in poses])
    axes[1].plot(pxy[:, 0], pxy[:, 1], color="#1f77b4", lw=0.8)
    last = poses[-1].pose
    yaw = 2 * math.atan2(last.orientation.z, last.orientation.w)
    axes[1].arrow(
        last.position.x, last.position.y, 0.6 * math.cos(yaw), 0.6 * math.sin(yaw),
        width=0.12, color="#d62728",
    )  # fmt: skip
    secs = (t_mid - msgs["/map"][0][0]) / 1e9
    axes[1].set_title(
        f"/coverage/known, message {len(known) // 2 + 1} of {len(known)} (t = {secs:.0f} s)\n"
        "+ /coverage/pose up to it"
    )
    for ax in axes:
        ax.set_xlabel("x (m, frame map)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal")
        ax.autoscale()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else OUT)
