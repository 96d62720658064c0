"""Waypoints a robot can follow: corner-only simplification, route length and time, the
nav_msgs/msg/Path YAML, GeoJSON in WGS84 or the map frame, and the CLI's option checks."""

from __future__ import annotations

import csv
import itertools
import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

import gridcover
from cli_runner import cli
from gridcover import Grid
from gridcover.grid import cell_to_world, world_to_cell
from gridcover.io.waypoints import (
    GeoOrigin,
    map_to_wgs84,
    parse_geo_origin,
    waypoints,
    write_waypoints,
)
from gridcover.route import expand, keep_indices, plan_route, quarter_turns, spacing_moves

DATA = Path(__file__).parent / "data"
STEPS = np.array([(0, 1), (1, 0), (0, -1), (-1, 0)])


def walk(start: tuple[int, int], dirs: list[int]) -> np.ndarray:
    """A 4-neighbour path from ``start`` taking the moves ``dirs`` (indices into STEPS)."""
    moves = STEPS[np.asarray(dirs, dtype=np.int64)].reshape(-1, 2)
    return np.concatenate([[start], start + np.cumsum(moves, axis=0)]).astype(np.int64)


# runs of one heading, so that straights, corners and U-turns all occur
runs = st.lists(st.tuples(st.integers(0, 3), st.integers(1, 30)), min_size=0, max_size=25)


def dirs_of(rs: list[tuple[int, int]]) -> list[int]:
    return [d for d, k in rs for _ in range(k)]


def fake_result(path: np.ndarray, grid: Grid) -> SimpleNamespace:
    empty = np.zeros((0, 2), np.int64)
    return SimpleNamespace(grid=grid, path=path, obstacles_found=empty, unsensed=empty)


# --- corner simplification ------------------------------------------------------------


@settings(max_examples=300, deadline=None)
@given(runs, st.sampled_from([0, 1, 2, 3, 7, 40]))
def test_corners_pass_through_exactly_the_path_cells(rs, every):
    path = walk((0, 0), dirs_of(rs))
    n = len(path)
    kept = keep_indices(path, "corners", every)
    assert kept[0] == 0 and kept[-1] == n - 1 and np.all(np.diff(kept) > 0)
    # the polyline through the kept cells' centres passes the same cells, in order
    assert np.array_equal(expand(path[kept]), path)
    steps = np.diff(path, axis=0)
    turns = {i for i in range(1, n - 1) if not np.array_equal(steps[i - 1], steps[i])}
    assert turns <= set(kept.tolist())  # every heading change is a waypoint
    ks = kept.tolist()
    for a, b in itertools.pairwise(ks):
        if every:
            assert b - a <= every  # the spacing bound: at most `every` moves apart
        if 0 < b < n - 1 and b not in turns:
            assert every and b - a == every  # any other waypoint is a spacing one
    if not every:
        assert set(ks) == {0, n - 1} | turns  # heading changes only


def test_corners_by_hand():
    # east 3, south 2 (a corner), north 1 (a U-turn), west 4
    path = walk((5, 5), [0, 0, 0, 1, 1, 3, 2, 2, 2, 2])
    assert keep_indices(path, "corners").tolist() == [0, 3, 5, 6, 10]
    assert keep_indices(path, "corners", 3).tolist() == [0, 3, 5, 6, 9, 10]
    assert keep_indices(path, "cells").tolist() == list(range(11))
    assert keep_indices(path[:1], "corners").tolist() == [0]
    with pytest.raises(gridcover.GridcoverError):
        keep_indices(path, "straights")
    assert expand(np.array([(0, 0), (2, 2), (2, 3)])).tolist() == [[0, 0], [1, 1], [2, 2], [2, 3]]
    with pytest.raises(ValueError):
        expand(np.array([(0, 0), (1, 2)]))  # neither axis-aligned nor 45°


def test_spacing_in_metres_becomes_moves():
    g = Grid(np.zeros((4, 4), np.uint8), resolution=0.05, origin=(0.0, 0.0, 0.0))
    assert spacing_moves(2.0, g) == 40  # 2 / 0.05, not 39 from rounding
    tenth = Grid(np.zeros((2, 2), np.uint8), resolution=0.1, origin=(0.0, 0.0, 0.0))
    assert spacing_moves(0.3, tenth) == 3  # 0.3 / 0.1 is 2.9999999999999996
    assert spacing_moves(0.01, g) == 1 and spacing_moves(0, g) == 0
    assert spacing_moves(5, Grid(np.zeros((2, 2), np.uint8))) == 5  # no resolution: cells


@settings(max_examples=100, deadline=None)
@given(
    runs,
    st.sampled_from([0.05, 0.1, 0.25, 1.0]),
    st.floats(-math.pi, math.pi),
    st.floats(-50, 50),
    st.floats(0, 3),
)
def test_corner_waypoints_map_back_to_the_path(rs, res, yaw, ox, spacing):
    """End to end through world coordinates: the CSV's corner waypoints, taken back to
    cells and joined by straight lines, are the path's cells; no two are further apart than
    the spacing."""
    path = walk((0, 0), dirs_of(rs))
    path -= path.min(axis=0)
    h, w = (path.max(axis=0) + 1).tolist()
    g = Grid(np.zeros((h, w), np.uint8), resolution=res, origin=(ox, -ox / 2, yaw))
    wp = waypoints(path, g, "corners", spacing)
    cells = world_to_cell(wp[:, :2], g)
    assert np.array_equal(expand(cells), path)
    gaps = np.hypot(*np.diff(wp[:, :2], axis=0).T)
    if spacing >= res:
        assert np.all(gaps <= spacing + 1e-9)
    # each yaw heads to the next waypoint; the last keeps the one it arrived with
    if len(wp) > 1:
        d = np.diff(wp[:, :2], axis=0)
        want = np.append(np.arctan2(d[:, 1], d[:, 0]), math.atan2(d[-1, 1], d[-1, 0]))
        assert np.allclose(np.cos(wp[:, 2] - want), 1.0)


def test_default_spacing_is_two_metres_with_a_resolution_and_none_without():
    path = walk((0, 0), [0] * 100)
    g = Grid(np.zeros((1, 101), np.uint8), resolution=0.05, origin=(0.0, 0.0, 0.0))
    assert len(waypoints(path, g, "corners")) == 4  # 0, 40, 80 moves, and the end
    assert len(waypoints(path, Grid(np.zeros((1, 101), np.uint8)), "corners")) == 2
    assert len(waypoints(path, g, "corners", 0)) == 2 and len(waypoints(path, g)) == 101


# --- length and time ----------------------------------------------------------------


def test_length_and_time_of_a_hand_made_path():
    # east 4, north 3, a U-turn, south 1, west 2: 10 moves; 90° + 180° + 90° = 4 quarters
    path = walk((5, 1), [0, 0, 0, 0, 3, 3, 3, 1, 2, 2])
    g = Grid(np.zeros((8, 8), np.uint8), resolution=0.1, origin=(0.0, 0.0, 0.3))
    assert quarter_turns(path) == 4
    r = plan_route(path, g, speed=0.5, turn_time=1.5)
    assert (r.moves, r.unit, r.quarter_turns) == (10, "m", 4)
    assert r.length == pytest.approx(1.0)
    assert r.seconds == pytest.approx(1.0 / 0.5 + 4 * 1.5)  # 8 s
    d = r.to_dict()
    assert d == {
        "length": 1.0,
        "unit": "m",
        "moves": 10,
        "quarter_turns": 4,
        "diagonals": 0,
        "speed": 0.5,
        "turn_time": 1.5,
        "seconds": 8.0,
    }
    assert "length 1.00 m" in r.describe() and "estimated 8.0 s" in r.describe()
    bare = plan_route(path, Grid(np.zeros((8, 8), np.uint8)), speed=2.0)
    assert (bare.unit, bare.length, bare.seconds) == ("cells", 10.0, 5.0)
    assert "no resolution" in bare.describe() and "cells/s" in bare.describe()
    assert plan_route(path, g).seconds is None
    assert "--speed" in plan_route(path, g).describe()


def test_quarter_turns_count_a_u_turn_twice_where_the_metrics_count_it_once():
    g = gridcover.get_scenario("paper-fig4").grid()
    r = gridcover.cover(g)
    s = np.diff(r.path.astype(np.int64), axis=0)
    dot = (s[1:] * s[:-1]).sum(axis=1)
    assert quarter_turns(r.path) == r.metrics["turns"] + int(np.count_nonzero(dot < 0))
    assert quarter_turns(walk((0, 0), [0, 2, 0])) == 4
    assert quarter_turns(walk((0, 0), [0])) == 0


# --- nav_msgs/msg/Path YAML ----------------------------------------------------------

# The message definitions (ROS 2 Humble), written down because rosidl is not installed:
#   nav_msgs/msg/Path:           std_msgs/Header header, geometry_msgs/PoseStamped[] poses
#   std_msgs/msg/Header:         builtin_interfaces/Time stamp, string frame_id
#   builtin_interfaces/msg/Time: int32 sec, uint32 nanosec
#   geometry_msgs/msg/PoseStamped: std_msgs/Header header, geometry_msgs/Pose pose
#   geometry_msgs/msg/Pose:      geometry_msgs/Point position, geometry_msgs/Quaternion orientation
#   geometry_msgs/msg/Point:     float64 x, y, z
#   geometry_msgs/msg/Quaternion: float64 x, y, z, w
TIME = {"sec": int, "nanosec": int}
HEADER = {"stamp": TIME, "frame_id": str}
POSE = {
    "position": {"x": float, "y": float, "z": float},
    "orientation": {"x": float, "y": float, "z": float, "w": float},
}
POSE_STAMPED = {"header": HEADER, "pose": POSE}
PATH_MSG = {"header": HEADER, "poses": [POSE_STAMPED]}


def conforms(value, schema, where="msg"):
    """Assert ``value`` has exactly ``schema``'s fields and types (as ros2 topic pub needs)."""
    if isinstance(schema, dict):
        assert isinstance(value, dict), where
        assert set(value) == set(schema), f"{where}: {sorted(value)} != {sorted(schema)}"
        for k, sub in schema.items():
            conforms(value[k], sub, f"{where}.{k}")
    elif isinstance(schema, list):
        assert isinstance(value, list), where
        for i, v in enumerate(value):
            conforms(v, schema[0], f"{where}[{i}]")
    else:
        assert type(value) is schema, f"{where}: {value!r} is not {schema.__name__}"


def test_conforms_catches_an_extra_key_and_a_wrong_type():
    good = {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "map"}
    conforms(good, HEADER)
    with pytest.raises(AssertionError):
        conforms(good | {"resolution": 0.1}, HEADER)
    with pytest.raises(AssertionError):
        conforms({"stamp": {"sec": 0, "nanosec": 0}, "frame_id": 1}, HEADER)


@pytest.mark.parametrize("mode", ["cells", "corners"])
def test_yaml_is_exactly_a_nav_msgs_path(tmp_path, mode):
    g = gridcover.io.load_map(DATA / "testmap.yaml")
    r = gridcover.cover(g, start=tuple(np.argwhere(g.cells == 0)[0]))
    f = tmp_path / "p.yaml"
    n = write_waypoints(f, r, mode=mode, frame_id="robot1/map")
    msg = yaml.safe_load(f.read_text())
    conforms(msg, PATH_MSG)
    assert msg["header"] == {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "robot1/map"}
    assert len(msg["poses"]) == n
    assert {p["header"]["frame_id"] for p in msg["poses"]} == {"robot1/map"}
    wp = waypoints(r.path, g, mode)
    xy = np.array([[p["pose"]["position"][k] for k in "xy"] for p in msg["poses"]])
    assert np.allclose(xy, wp[:, :2], atol=1e-4)
    q = np.array([[p["pose"]["orientation"][k] for k in "xyzw"] for p in msg["poses"]])
    assert np.allclose(np.linalg.norm(q, axis=1), 1, atol=1e-5) and not q[:, :2].any()
    yaw = 2 * np.arctan2(q[:, 2], q[:, 3])  # the heading to the next waypoint
    d = np.diff(xy, axis=0)
    assert np.allclose(np.cos(yaw[:-1] - np.arctan2(d[:, 1], d[:, 0])), 1, atol=1e-6)
    text = f.read_text()
    assert text.startswith("# nav_msgs/msg/Path") and "resolution" not in msg


def test_yaml_frame_id_that_yaml_would_read_as_a_number_is_quoted(tmp_path):
    g = Grid(np.zeros((2, 2), np.uint8), resolution=1.0, origin=(0.0, 0.0, 0.0))
    for fid in ("123", "true", "1.5"):
        write_waypoints(tmp_path / "p.yaml", fake_result(walk((0, 0), [0]), g), frame_id=fid)
        msg = yaml.safe_load((tmp_path / "p.yaml").read_text())
        assert msg["header"]["frame_id"] == fid
        conforms(msg, PATH_MSG)


# --- GeoJSON -------------------------------------------------------------------------


def test_wgs84_numbers_for_known_offsets():
    def lonlat(x, y, geo):
        return map_to_wgs84(np.array([[x, y]]), geo)[0]

    eq = GeoOrigin(0.0, 0.0)  # heading 90: x east, y north
    lon, lat = lonlat(1000.0, 0.0, eq)
    assert lon == pytest.approx(1000 / 111_319.49, rel=1e-6) and abs(lat) < 1e-12
    assert lon * 111.32 == pytest.approx(1.0, rel=1e-4)  # 111.32 km per degree at the equator
    lon, lat = lonlat(0.0, 1000.0, eq)
    assert lat == pytest.approx(1000 / 110_574.3, rel=1e-5) and abs(lon) < 1e-12
    # at 60° N a degree of longitude is half as long, one of latitude a little longer
    lon, lat = lonlat(1000.0, 1000.0, GeoOrigin(60.0, 10.0))
    assert (lon - 10.0) * 55_800 == pytest.approx(1000, rel=1e-3)
    assert (lat - 60.0) * 111_412 == pytest.approx(1000, rel=1e-3)
    # the heading turns the map: 0 puts x north, 180 x south (and y east)
    lon, lat = lonlat(1000.0, 0.0, GeoOrigin(0.0, 0.0, 0.0))
    assert lat == pytest.approx(1000 / 110_574.3, rel=1e-5) and abs(lon) < 1e-12
    lon, lat = lonlat(0.0, 1000.0, GeoOrigin(0.0, 0.0, 180.0))
    assert lon == pytest.approx(1000 / 111_319.49, rel=1e-6) and abs(lat) < 1e-12


def haversine(lon1, lat1, lon2, lat2, r=6_371_008.8):
    p1, p2 = np.radians(lat1), np.radians(lat2)
    a = (
        np.sin((p2 - p1) / 2) ** 2
        + np.cos(p1) * np.cos(p2) * np.sin(np.radians(lon2 - lon1) / 2) ** 2
    )
    return 2 * r * np.arcsin(np.sqrt(a))


@settings(max_examples=100, deadline=None)
@given(
    st.floats(-80, 80), st.floats(-180, 180), st.floats(0, 360),
    st.floats(-3000, 3000), st.floats(-3000, 3000),
)  # fmt: skip
def test_wgs84_keeps_distances_over_a_few_km(lat, lon, heading, x, y):
    lonlat = map_to_wgs84(np.array([[0.0, 0.0], [x, y]]), GeoOrigin(lat, lon, heading))
    assert np.allclose(lonlat[0], [lon, lat], atol=1e-9)
    d = float(haversine(lon, lat, lonlat[1, 0], lonlat[1, 1]))
    # a sphere's distance against the ellipsoid's: the radii differ by up to 0.7 %
    assert d == pytest.approx(math.hypot(x, y), rel=1e-2, abs=1e-3)


def test_geojson_in_wgs84_with_a_geo_origin_and_in_the_map_frame_without(tmp_path):
    g = gridcover.io.load_map(DATA / "testmap.yaml")
    r = gridcover.cover(g, start=tuple(np.argwhere(g.cells == 0)[0]))
    geo = GeoOrigin(48.8584, 2.2945, 30.0)
    write_waypoints(tmp_path / "w.geojson", r, mode="corners", geo=geo)
    gj = json.loads((tmp_path / "w.geojson").read_text())
    assert "crs" not in gj and gj["type"] == "FeatureCollection"
    assert gj["properties"]["geo_origin"] == {"lat": 48.8584, "lon": 2.2945, "heading": 30.0}
    line = np.array(gj["features"][0]["geometry"]["coordinates"])
    want = map_to_wgs84(waypoints(r.path, g, "corners")[:, :2], geo)
    assert np.allclose(line, want, atol=1e-8)
    assert np.all(np.abs(line[:, 0] - 2.2945) < 0.01) and np.all(
        np.abs(line[:, 1] - 48.8584) < 0.01
    )
    found = np.array(gj["features"][1]["geometry"]["coordinates"]).reshape(-1, 2)
    assert np.allclose(found, map_to_wgs84(cell_to_world(r.obstacles_found, g), geo), atol=1e-8)

    write_waypoints(tmp_path / "m.geojson", r)
    gj = json.loads((tmp_path / "m.geojson").read_text())
    assert gj["crs"] == {"type": "name", "properties": {"name": "gridcover:map-frame-metres"}}
    line = np.array(gj["features"][0]["geometry"]["coordinates"])
    assert np.allclose(line, cell_to_world(r.path, g), atol=1e-6)

    bare = Grid(np.zeros((3, 3), np.uint8))
    write_waypoints(tmp_path / "b.geojson", fake_result(walk((1, 1), []), bare))
    gj = json.loads((tmp_path / "b.geojson").read_text())
    assert gj["crs"]["properties"]["name"] == "gridcover:map-frame-cells"
    assert gj["features"][0]["geometry"]["coordinates"] == [[1.5, 1.5], [1.5, 1.5]]  # ≥ 2
    with pytest.raises(gridcover.GridcoverError, match="resolution"):
        write_waypoints(tmp_path / "b.geojson", fake_result(walk((1, 1), []), bare), geo=geo)
    with pytest.raises(gridcover.GridcoverError, match="geojson"):
        write_waypoints(tmp_path / "b.yaml", fake_result(walk((1, 1), []), bare), geo=geo)


def test_parse_geo_origin():
    assert parse_geo_origin("1.5,-2") == GeoOrigin(1.5, -2.0, 90.0)
    assert parse_geo_origin(" 10 , 20 , -90 ") == GeoOrigin(10.0, 20.0, 270.0)
    for bad in ("", "1", "1,2,3,4", "a,b", "nan,1", "90,0", "-91,0", "0,181", "1,2,inf"):
        with pytest.raises(gridcover.GridcoverError, match="--geo-origin"):
            parse_geo_origin(bad)


# --- CSV and JSON follow the mode -----------------------------------------------------


def test_csv_and_json_follow_the_mode(tmp_path):
    g = gridcover.io.load_map(DATA / "testmap.yaml")
    r = gridcover.cover(g, start=tuple(np.argwhere(g.cells == 0)[0]))
    n_cells = write_waypoints(tmp_path / "c.csv", r)
    n = write_waypoints(tmp_path / "k.csv", r, mode="corners", spacing=0.3)
    assert n_cells == len(r.path) > n > 1
    with (tmp_path / "k.csv").open() as f:
        rows = [(float(d["x"]), float(d["y"])) for d in csv.DictReader(f)]
    assert len(rows) == n
    assert np.array_equal(expand(world_to_cell(np.array(rows), g)), r.path)
    write_waypoints(tmp_path / "k.json", r, mode="corners", spacing=0.3, frame_id="odom")
    js = json.loads((tmp_path / "k.json").read_text())
    assert js["mode"] == "corners" and js["spacing"] == pytest.approx(0.3)
    assert js["frame"]["frame_id"] == "odom" and len(js["waypoints"]) == n


# --- the command line -----------------------------------------------------------------


@pytest.fixture
def no_planning(monkeypatch):
    """Make any planning fail loudly: an option error must come before it."""

    def refuse(*a, **k):
        raise AssertionError("planning started")

    monkeypatch.setattr("gridcover.api.cover", refuse)


MAP = str(DATA / "testmap.yaml")


def test_the_no_planning_fixture_stops_a_good_run(capsys, no_planning):
    with pytest.raises(AssertionError, match="planning started"):
        cli(capsys, "run", MAP, "--waypoints", "x.csv", "--waypoints-mode", "corners")


@pytest.mark.parametrize(
    ("args", "want"),
    [
        (["--waypoints-mode", "corners"], "--waypoints-mode needs --waypoints FILE"),
        (["--geo-origin", "1,2"], "--geo-origin needs --waypoints FILE"),
        (["--frame-id", "odom"], "--frame-id needs --waypoints FILE"),
        (["--waypoint-spacing", "1"], "--waypoint-spacing needs --waypoints FILE"),
        (["--waypoints", "p.yaml", "--geo-origin", "1,2"], "geo-references a .geojson"),
        (["--waypoints", "p.geojson", "--geo-origin", "abc"], "expected LAT,LON"),
        (["--waypoints", "p.geojson", "--geo-origin", "95,2"], "latitude must be inside"),
        (["--waypoints", "p.geojson", "--geo-origin", "1,2,3,4"], "expected LAT,LON"),
        (["--waypoints", "p.csv", "--waypoint-spacing", "1"], "thins the straights"),
        (
            ["--waypoints", "p.csv", "--waypoints-mode", "corners", "--waypoint-spacing", "-1"],
            "expected metres >= 0",
        ),
        (["--waypoints", "p.csv", "--frame-id", "odom"], "a .csv waypoint file names no frame"),
        (["--waypoints", "p.yaml", "--frame-id", "/map"], "no leading /"),
        (["--speed", "0"], "--speed 0.0: expected metres per second above 0"),
        (["--speed", "-1"], "--speed -1.0: expected"),
        (["--speed", "nan"], "--speed nan: expected"),
        (["--turn-time", "1"], "--turn-time needs --speed"),
        (["--speed", "1", "--turn-time", "-2"], "--turn-time -2.0: expected seconds >= 0"),
    ],
)
def test_bad_route_options_are_refused_before_planning(capsys, tmp_path, no_planning, args, want):
    args = [str(tmp_path / a) if a.startswith("p.") else a for a in args]
    code, out, err = cli(capsys, "run", MAP, *args)
    assert code == 2 and out == "", err
    assert err.startswith("gridcover: error: ") and err.count("\n") == 1
    assert want in err
    assert not list(tmp_path.iterdir())  # nothing written


def test_geo_origin_on_a_map_without_metres_is_refused_before_planning(
    capsys, tmp_path, no_planning
):
    f = tmp_path / "p.geojson"
    code, out, err = cli(capsys, "run", "--waypoints", str(f), "--geo-origin", "1,2")
    assert (code, out) == (2, "")
    assert err == (
        "gridcover: error: --geo-origin needs a map with a resolution (metres per cell); "
        "text and MovingAI maps and the scenarios have none\n"
    )


def test_run_prints_and_saves_the_route(capsys, tmp_path):
    j, y, npz = tmp_path / "r.json", tmp_path / "p.yaml", tmp_path / "r.npz"
    args = ["run", MAP, "--json", str(j), "--out", str(npz), "--waypoints", str(y)]
    code, out, err = cli(
        capsys, *args, "--waypoints-mode", "corners", "--speed", "0.5", "--turn-time", "2"
    )
    assert code == 0, err
    d = gridcover.read_result(j)  # the gridcover.result/1 reader still reads it
    route = d["metrics"]["route"]
    moves, quarters = route["moves"], route["quarter_turns"]
    assert moves == d["metrics"]["moves"] == len(d["path"]) - 1
    assert route["length"] == pytest.approx(moves * 0.1) and route["unit"] == "m"
    assert route["seconds"] == pytest.approx(moves * 0.1 / 0.5 + 2 * quarters, abs=1e-3)
    assert (route["speed"], route["turn_time"]) == (0.5, 2.0)
    n = len(yaml.safe_load(y.read_text())["poses"])
    assert route["waypoints"] == {"file": str(y), "mode": "corners", "spacing": 2.0, "count": n}
    assert n < len(d["path"])
    assert gridcover.read_result(npz)["metrics"]["route"] == route
    g = gridcover.io.load_map(MAP)
    assert gridcover.verify(g, d).ok
    line = next(ln for ln in out.splitlines() if ln.startswith("route: "))
    assert f"length {moves * 0.1:.2f} m ({moves} moves of 0.1 m), {quarters} quarter turns" in line
    assert "estimated" in line and "at 0.5 m/s + 2 s a quarter turn" in line
    assert f"wrote {y} ({n} waypoints, corners mode)" in out

    code, out, _ = cli(capsys, "run", "--json", str(j))  # a scenario: no metres, no speed
    route = json.loads(j.read_text())["metrics"]["route"]
    assert route["unit"] == "cells" and route["seconds"] is None and route["waypoints"] is None
    assert "route: length 78 cells (78 moves; the map has no resolution)" in out


def test_a_yaml_too_big_for_one_shell_argument_gets_a_note(capsys, tmp_path):
    m, y = tmp_path / "open.txt", tmp_path / "p.yaml"
    gridcover.write_text(Grid(np.zeros((40, 40), np.uint8)), m)
    code, _, err = cli(capsys, "run", str(m), "--waypoints", str(y), "-q")
    assert code == 0 and y.stat().st_size > 131072
    assert "128 KiB" in err and "--waypoints-mode corners writes far fewer" in err
    corners = ["--waypoints-mode", "corners"]
    code, _, err = cli(capsys, "run", str(m), "--waypoints", str(y), *corners, "-q")
    assert code == 0 and y.stat().st_size < 131072 and "KiB" not in err


def test_a_diagonal_route_counts_root_two_and_half_quarter_turns():
    """Motion 8: a diagonal move is √2 cells long, a 45° heading change half a quarter turn,
    and corners-mode waypoints through 45° straights expand back to every path cell."""
    path = np.array([(0, 0), (0, 1), (1, 2), (2, 3), (2, 4), (3, 4)])
    g = Grid(np.zeros((5, 5), np.uint8), resolution=0.5, origin=(0.0, 0.0, 0.0))
    r = plan_route(path, g, speed=1.0, turn_time=2.0)
    assert r.moves == 5 and r.diagonals == 2
    assert r.length == pytest.approx((3 + 2 * np.sqrt(2)) * 0.5)
    assert r.quarter_turns == 2  # 45° + 45° + 90°: four half quarter turns
    assert plan_route(path[:3], g).quarter_turns == 0.5
    assert "2 of them diagonal" in r.describe()
    kept = keep_indices(path, "corners")
    assert expand(path[kept]).tolist() == path.tolist()
