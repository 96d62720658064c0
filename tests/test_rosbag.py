"""`gridcover run --rosbag DIR`: the bag, written with rosbags, read back with another reader
(the ``mcap`` package and ``mcap_ros2``'s CDR decoder), checked against the waypoint CSV and
the result of the same run; and the bad inputs.

Under CI (``CI`` set) a missing reader is a failure, not a skip."""

from __future__ import annotations

import csv
import json
import math
import os
import sys
from pathlib import Path

import numpy as np
import pytest

import gridcover
import gridcover.generate
import gridcover.io
from cli_runner import cli
from conftest import drive_robot
from gridcover.grid import FREE, OBSTACLE, OUTSIDE

DATA = Path(__file__).parent / "data"
TOPICS = {
    "/map": "nav_msgs/msg/OccupancyGrid",
    "/coverage/path": "nav_msgs/msg/Path",
    "/coverage/pose": "geometry_msgs/msg/PoseStamped",
    "/coverage/known": "nav_msgs/msg/OccupancyGrid",
}


def _need(what: str) -> None:
    if os.environ.get("CI"):
        pytest.fail(f"{what}; CI must read the bags back (pip install -e '.[test]')")
    pytest.skip(what)


def read_bag(folder: Path) -> dict[str, list[tuple[int, object]]]:
    """Every message of the bag's one MCAP file, decoded by ``mcap_ros2``, by topic:
    ``(log time, message)`` in the file's order; checks each topic's schema name."""
    try:
        from mcap.reader import make_reader
        from mcap_ros2.decoder import DecoderFactory
    except ImportError:
        _need("the second bag reader (mcap, mcap-ros2-support) is not installed")
    files = sorted(folder.glob("*.mcap"))
    assert len(files) == 1, files
    out: dict[str, list[tuple[int, object]]] = {}
    with files[0].open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, msg in reader.iter_decoded_messages(log_time_order=False):
            assert schema.name == TOPICS[channel.topic], channel.topic
            out.setdefault(channel.topic, []).append((message.log_time, msg))
    return out


def _ns(stamp) -> int:
    return stamp.sec * 10**9 + stamp.nanosec


def _yaw(q) -> float:
    assert q.x == 0 and q.y == 0
    return math.atan2(2 * q.w * q.z, 1 - 2 * q.z * q.z)


def _grid_array(msg) -> np.ndarray:
    """An OccupancyGrid's data as an (h, w) array in gridcover's row order (row 0 the top)."""
    a = np.asarray(msg.data, np.int64).reshape(msg.info.height, msg.info.width)
    return a[::-1]


def _run_to_bag(capsys, tmp_path, source: list[str], *extra: str):
    bag, wp, js = tmp_path / "bag", tmp_path / "w.csv", tmp_path / "r.json"
    code, out, err = cli(
        capsys, "run", *source, "--rosbag", str(bag), "--waypoints", str(wp), "--json",
        str(js), "-q", *extra,
    )  # fmt: skip
    assert code == 0, err
    with wp.open() as f:
        rows = np.array(
            [[float(d["x"]), float(d["y"]), float(d["yaw"])] for d in csv.DictReader(f)]
        )
    return read_bag(bag), rows, json.loads(js.read_text()), out


CASES = {
    "ros-yaml-yaw": [str(DATA / "testmap.yaml")],  # resolution 0.1, origin (2, 3, yaw 1 rad)
    "ros-yaml-outside": [str(DATA / "TenByTen.yaml")],  # two cells outside the area
    "scenario": ["--scenario", "paper-fig4"],  # no resolution: cells, origin (0, 0, 0)
}


@pytest.mark.parametrize("case", CASES)
def test_the_bag_agrees_with_the_waypoint_csv_and_the_result(capsys, tmp_path, case):
    speed, every = 0.25, 7
    bag, rows, res, out = _run_to_bag(
        capsys, tmp_path, CASES[case], "--speed", str(speed), "--known-every", str(every)
    )
    grid = gridcover.get_scenario("paper-fig4").grid() if case == "scenario" else None
    if grid is None:
        grid = gridcover.io.load_map(CASES[case][0])
    h, w = grid.shape
    path = np.array(res["path"])
    n = len(path)
    assert len(rows) == n > 10

    # the counts: one map, one path, a pose per path cell, a knowledge every 7 cells + the last
    n_known = len(range(0, n, every)) + (1 if (n - 1) % every else 0)
    counts = {t: len(bag.get(t, [])) for t in TOPICS}
    assert counts == {
        "/map": 1,
        "/coverage/path": 1,
        "/coverage/pose": n,
        "/coverage/known": n_known,
    }
    assert f"{n} /coverage/pose, {n_known} /coverage/known" in out

    # the map: its metadata, and its data in ROS row order (the bottom row first)
    t0, m = bag["/map"][0]
    res_m = grid.resolution or 1.0
    ox, oy, oyaw = grid.origin or (0.0, 0.0, 0.0)
    assert m.header.frame_id == "map" and _ns(m.header.stamp) == t0
    assert (m.info.width, m.info.height) == (w, h)
    assert m.info.resolution == float(np.float32(res_m))  # MapMetaData's resolution: float32
    o = m.info.origin
    assert (o.position.x, o.position.y, o.position.z) == pytest.approx((ox, oy, 0.0))
    assert _yaw(o.orientation) == pytest.approx(oyaw, abs=1e-12)
    want = np.select([grid.cells == FREE, grid.cells == OBSTACLE], [0, 100], -1)
    assert np.array_equal(_grid_array(m), want)
    assert np.asarray(m.data)[0] == want[h - 1, 0]  # data[0] is the lower-left cell

    # the poses: the CSV's x, y and yaw; stamped at the speed along the path, from the map's
    poses = bag["/coverage/pose"]
    got = np.array(
        [[p.pose.position.x, p.pose.position.y, _yaw(p.pose.orientation)] for _, p in poses]
    )
    np.testing.assert_allclose(got[:, :2], rows[:, :2], atol=1e-6, rtol=0)
    dyaw = np.angle(np.exp(1j * (got[:, 2] - rows[:, 2])))
    np.testing.assert_allclose(dyaw, 0, atol=1e-6)
    times = np.array([t for t, _ in poses])
    assert all(_ns(p.header.stamp) == t and p.header.frame_id == "map" for t, p in poses)
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(rows[:, :2], axis=0).T))])
    np.testing.assert_allclose((times - t0) / 1e9, along / speed, atol=1e-5)
    # each pose lies in its path cell of the bag's own map, found the OccupancyGrid's way
    c, s = math.cos(oyaw), math.sin(oyaw)
    lx = c * (got[:, 0] - ox) + s * (got[:, 1] - oy)
    ly = -s * (got[:, 0] - ox) + c * (got[:, 1] - oy)
    xi, yi = np.floor(lx / res_m).astype(int), np.floor(ly / res_m).astype(int)
    assert np.array_equal(np.stack([h - 1 - yi, xi], axis=1), path)
    assert np.all(np.asarray(m.data).reshape(h, w)[yi, xi] == 0)  # free, in the bag's map

    # the path: the same poses, once, at the last pose's time
    t_end, p = bag["/coverage/path"][0]
    assert t_end == times[-1] and p.header.frame_id == "map" and len(p.poses) == n
    assert all(
        (a.pose.position.x, a.pose.position.y, _ns(a.header.stamp))
        == (b.pose.position.x, b.pose.position.y, _ns(b.header.stamp))
        for a, (_, b) in zip(p.poses, poses, strict=True)
    )

    # the knowledge: at every 7th pose's time and the last; grows; agrees with the map
    known = bag["/coverage/known"]
    steps = [*range(0, n, every)] + ([n - 1] if (n - 1) % every else [])
    assert [t for t, _ in known] == [int(times[k]) for k in steps]
    full = _grid_array(m)
    prev = np.zeros((h, w), bool)
    for k, (_, msg) in zip(steps, known, strict=True):
        assert msg.info.width == w and msg.info.height == h and msg.header.frame_id == "map"
        a = _grid_array(msg)
        seen = a != -1
        assert np.array_equal(a[seen], full[seen])  # a known cell has the map's value
        assert not (prev & ~seen).any()  # and stays known
        prev = seen
        # the cross sensor: every cell of the path so far and its in-area neighbours is known
        for r, cc in path[: k + 1]:
            for dr, dc in ((0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)):
                rr, c2 = r + dr, cc + dc
                if 0 <= rr < h and 0 <= c2 < w and full[rr, c2] != -1:
                    assert seen[rr, c2], (k, rr, c2)
        # and nothing else: a known cell is the path's so far or a neighbour of one
        near = np.zeros((h, w), bool)
        for r, cc in path[: k + 1]:
            near[max(r - 1, 0) : r + 2, cc] = True
            near[r, max(cc - 1, 0) : cc + 2] = True
        assert not (seen & ~near).any(), k
    # the last knowledge is the result's: its obstacles found, its unsensed cells unknown
    last = _grid_array(known[-1][1])
    _ends_as_the_result(last, grid, res)


def _ends_as_the_result(last: np.ndarray, grid, res) -> None:
    """The last knowledge is the run's: as many cells known as it sensed, its obstacles found
    the known obstacles, its unsensed cells unknown (the cells no one can sense are too)."""
    inside = grid.cells != OUTSIDE
    assert int(((last != -1) & inside).sum()) == res["metrics"]["sensed"]
    found = {tuple(x) for x in np.argwhere(last == 100).tolist()}
    assert found == {tuple(x) for x in res["obstacles_found"]}
    unknown = {tuple(x) for x in np.argwhere((last == -1) & inside).tolist()}
    assert {tuple(x) for x in res["unsensed"]} <= unknown


def test_outside_cells_are_minus_one(capsys, tmp_path):
    bag, _, _, _ = _run_to_bag(capsys, tmp_path, [str(DATA / "TenByTen.yaml")])
    grid = gridcover.io.load_map(DATA / "TenByTen.yaml")
    outside = grid.cells == OUTSIDE
    assert outside.sum() == 2
    m = _grid_array(bag["/map"][0][1])
    assert np.all(m[outside] == -1) and np.all(m[~outside] >= 0)
    for _, msg in bag["/coverage/known"]:
        assert np.all(_grid_array(msg)[outside] == -1)


def test_known_every_defaults_to_about_100_messages(capsys, tmp_path):
    g = gridcover.generate.random_field(30, 40, density=0.15, seed=3)
    gridcover.io.save_map(g, tmp_path / "m.txt")
    bag, rows, _, _ = _run_to_bag(capsys, tmp_path, [str(tmp_path / "m.txt")])
    n = len(rows)
    k = math.ceil((n - 1) / 100)
    assert n > 300 and k > 1
    assert len(bag["/coverage/known"]) == len(range(0, n, k)) + (1 if (n - 1) % k else 0)
    assert 90 <= len(bag["/coverage/known"]) <= 101
    # and the default speed, 0.5 cells a second here: 2 s a move
    t = [t for t, _ in bag["/coverage/pose"]]
    assert (t[-1] - t[0]) / 1e9 == pytest.approx(2 * (n - 1))


def test_a_wider_sensor_knows_what_the_result_sensed(capsys, tmp_path):
    """disc:3 with line of sight: the reconstructed knowledge ends as the run's own sensing."""
    g = gridcover.generate.random_field(25, 25, density=0.2, seed=7)
    gridcover.io.save_map(g, tmp_path / "m.txt")
    bag, _, res, _ = _run_to_bag(
        capsys, tmp_path, [str(tmp_path / "m.txt")], "--sensor", "disc:3:los"
    )
    _ends_as_the_result(_grid_array(bag["/coverage/known"][-1][1]), g, res)
    assert res["metrics"]["coverage"] == 1.0
    first = _grid_array(bag["/coverage/known"][0][1])
    assert (first != -1).sum() > 5  # the start's footprint, not only its cross


# --- bad input --------------------------------------------------------------------------


def _one_line_error(code: int, err: str, *words: str) -> None:
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gridcover: error: "), err
    assert "Traceback" not in err
    for word in words:
        assert word in lines[0], (word, err)


def test_a_folder_that_is_not_empty_is_refused_unless_overwrite(capsys, tmp_path):
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "notes.txt").write_text("mine")
    code, _, err = cli(capsys, "run", "--rosbag", str(bag), "-q")
    _one_line_error(code, err, "not empty", "--overwrite")
    assert [p.name for p in bag.iterdir()] == ["notes.txt"]
    # --overwrite replaces a bag, never a folder of something else
    code, _, err = cli(capsys, "run", "--rosbag", str(bag), "--overwrite", "-q")
    _one_line_error(code, err, "not a rosbag2 folder")
    assert (bag / "notes.txt").read_text() == "mine"
    # an empty folder is fine; then a second run needs --overwrite, and replaces the bag
    (bag / "notes.txt").unlink()
    code, _, err = cli(capsys, "run", "--rosbag", str(bag), "-q", "--known-every", "5")
    assert code == 0, err
    code, _, err = cli(capsys, "run", "--rosbag", str(bag), "-q")
    _one_line_error(code, err, "not empty")
    code, _, err = cli(
        capsys, "run", "--rosbag", str(bag), "-q", "--overwrite", "--known-every", "40"
    )
    assert code == 0, err
    assert len(read_bag(bag)["/coverage/known"]) == 3  # 79 cells: 0, 40 and the last
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bag"]  # no temporary folder left


@pytest.mark.parametrize("speed", ["0", "-0.5", "nan", "inf"])
def test_a_speed_not_above_zero_is_refused(capsys, tmp_path, speed):
    code, _, err = cli(capsys, "run", "--rosbag", str(tmp_path / "b"), "--speed", speed, "-q")
    _one_line_error(code, err, "--speed")
    assert not (tmp_path / "b").exists()


@pytest.mark.parametrize(
    "args, words",
    [
        (["--known-every", "0", "--rosbag", "B"], ["--known-every"]),
        (["--known-every", "3"], ["--known-every needs --rosbag"]),
        (["--overwrite"], ["--overwrite needs --rosbag"]),
        (["--rosbag", "nowhere/B"], ["does not exist"]),
        (["--rosbag", "FILE"], ["is a file"]),
    ],
)
def test_bag_options_are_checked_before_the_run(capsys, tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    Path("FILE").write_text("x")
    monkeypatch.setattr("gridcover.api.cover", _refuse)
    code, _, err = cli(capsys, "run", *args, "-q")
    _one_line_error(code, err, *words)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["FILE"]


def _refuse(*a, **k):
    raise AssertionError("planning started")


def test_without_rosbags_the_error_names_the_extra(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "rosbags", None)  # import rosbags raises ImportError
    monkeypatch.setitem(sys.modules, "rosbags.rosbag2", None)
    monkeypatch.setattr("gridcover.api.cover", _refuse)
    code, _, err = cli(capsys, "run", "--rosbag", str(tmp_path / "b"), "-q")
    _one_line_error(code, err, "pip install 'gridcover[ros]'")
    assert not (tmp_path / "b").exists()


# --- a journalled mission: gridcover record MISSION.db --rosbag DIR ----------------------


def _mission(j: Path, g, steps: int | None = None, fail_at: int | None = None):
    """A mission on ``g`` journalled at ``j``: to its end or for ``steps`` steps; the move
    of step ``fail_at`` fails (the robot cannot get there)."""
    from gridcover.mission import Mission

    m = Mission(g.shape, g.default_start(), journal=j, outside=g.cells == OUTSIDE)
    drive_robot(m, g.cells, steps, fails=lambda k, _: k == fail_at)
    m.close()
    return m


@pytest.mark.parametrize("steps, fail_at", [(None, None), (20, None), (30, 10)])
def test_a_mission_record_as_a_bag(capsys, tmp_path, steps, fail_at):
    from gridcover.journal import ARRIVED
    from gridcover.journal import read as read_journal

    g = gridcover.io.load_map(DATA / "TenByTen.yaml")
    j = tmp_path / "m.db"
    m = _mission(j, g, steps, fail_at)
    path = m.path
    n = len(path)
    ten = str(DATA / "TenByTen.yaml")
    code, _, err = cli(
        capsys, "record", str(j), "--rosbag", str(tmp_path / "bag"), "--map", ten, "--csv",
        str(tmp_path / "r.csv"),
    )  # fmt: skip
    assert code == 0, err
    bag = read_bag(tmp_path / "bag")
    counts = {t: len(bag.get(t, [])) for t in TOPICS}
    assert counts == {"/map": 1, "/coverage/path": 1, "/coverage/pose": n, "/coverage/known": n}
    assert m.done == (steps is None) and n > 10  # a mission finished, and one stopped early
    # the poses: the path's cell centres in the map's frame, stamped at the arrivals
    events = read_journal(j).events
    arrivals = [round(e.t * 1e9) for e in events if e.kind == ARRIVED]
    times = [t for t, _ in bag["/coverage/pose"]]
    assert times == [round(events[0].t * 1e9), *arrivals]
    xy = np.array([(p.pose.position.x, p.pose.position.y) for _, p in bag["/coverage/pose"]])
    np.testing.assert_allclose(xy, gridcover.grid.cell_to_world(path, g), atol=1e-9)
    m_msg = bag["/map"][0][1]
    assert np.array_equal(
        _grid_array(m_msg), np.select([g.cells == FREE, g.cells == OBSTACLE], [0, 100], -1)
    )
    # the knowledge: grows, agrees with the map (a cell it failed to enter: read free, an
    # obstacle once the move failed), and ends as the record's rows
    with (tmp_path / "r.csv").open() as f:
        rows = list(csv.DictReader(f))
    prev = np.zeros(g.shape, bool)
    full = _grid_array(m_msg)
    failed = np.zeros(g.shape, bool)
    for r in rows:
        failed[int(r["row"]), int(r["col"])] = r["source"] == "failed"
    history = []
    for _, msg in bag["/coverage/known"]:
        a = _grid_array(msg)
        seen = a != -1
        assert np.array_equal(a[seen & ~failed], full[seen & ~failed])
        assert not (prev & ~seen).any()
        prev = seen
        history.append(a[failed].tolist())
    last = _grid_array(bag["/coverage/known"][-1][1])
    want = {(int(r["row"]), int(r["col"])): r["status"] for r in rows}
    got = {
        (r, c): {0: "scanned", 100: "obstacle", -1: "unscanned"}[int(last[r, c])] for r, c in want
    }
    assert got == want
    assert np.all(last[g.cells == OUTSIDE] == -1)
    if fail_at is not None:  # the cell it could not enter: free, then an obstacle from then on
        assert failed.sum() == 1
        values = [v for (v,) in history if v != -1]
        assert values == sorted(values) and values[0] == 0 and values[-1] == 100


def test_a_mission_bag_without_a_map_shows_what_it_read(capsys, tmp_path):
    g = gridcover.io.load_map(DATA / "TenByTen.yaml")
    j = tmp_path / "m.db"
    _mission(j, g)
    code, _, err = cli(capsys, "record", str(j), "--overwrite")
    _one_line_error(code, err, "--overwrite needs --rosbag")
    code, out, err = cli(capsys, "record", str(j), "--rosbag", str(tmp_path / "bag"))
    assert code == 0, err
    assert f"wrote {tmp_path / 'bag'} (rosbag2, MCAP" in out
    bag = read_bag(tmp_path / "bag")
    m = bag["/map"][0][1]
    assert m.info.resolution == 1.0 and m.info.origin.position.x == 0.0
    assert list(m.data) == list(bag["/coverage/known"][-1][1].data)
    code, _, err = cli(capsys, "record", str(j), "--rosbag", str(tmp_path / "bag"))
    _one_line_error(code, err, "not empty")
