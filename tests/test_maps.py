"""Real maps: loaders per map_server / MovingAI rules, coarsening, world frame, waypoints."""

from __future__ import annotations

import csv
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

import gridcover
from conftest import DATA
from gridcover import FREE, OBSTACLE, OUTSIDE, Grid, MapFormatError
from gridcover.grid import cell_to_world, coarsen, world_to_cell
from gridcover.io import load_map, save_map
from gridcover.io.movingai import parse_movingai
from gridcover.io.waypoints import write_waypoints

SHARED = Path(__file__).resolve().parents[2] / "shared" / "maps"
MOVINGAI = sorted((SHARED / "movingai").rglob("*.map"))
ROS = sorted((SHARED / "ros").rglob("*.yaml"))
needs_shared = pytest.mark.skipif(not SHARED.exists(), reason="shared/maps is not beside the clone")


def expected_movingai(path: Path) -> np.ndarray:
    """Plain reading of the format, independent of the loader."""
    lines = path.read_bytes().decode().splitlines()
    h, w = int(lines[1].split()[1]), int(lines[2].split()[1])
    rows = lines[4 : 4 + h]
    return np.array([[0 if ch in ".GS" else 1 for ch in row[:w]] for row in rows], np.uint8)


def expected_ros(path: Path) -> np.ndarray:
    """map_server's rule for the grey/opaque images in shared/maps, written out plainly."""
    meta = yaml.safe_load(path.read_text())
    img = path.parent / Path(meta["image"]).name
    im = Image.open(img)
    a = np.asarray(im).astype(float)
    # every colour image here is grey, with alpha opaque where it has one
    shade = a.mean(axis=2) / 255.0 if a.ndim == 3 else a / 255.0
    occ = shade if int(meta["negate"]) else 1 - shade
    out = np.full(shade.shape, OUTSIDE, np.uint8)
    out[occ > float(meta["occupied_thresh"])] = OBSTACLE
    out[occ < float(meta["free_thresh"])] = FREE
    return out


@needs_shared
@pytest.mark.parametrize("path", MOVINGAI, ids=lambda p: p.name)
def test_every_movingai_map_loads_with_the_formats_counts(path):
    g = load_map(path)
    assert np.array_equal(g.cells, expected_movingai(path))


@needs_shared
@pytest.mark.parametrize("path", ROS, ids=lambda p: p.name)
def test_every_ros_map_loads_with_map_server_counts(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        g = load_map(path)
    assert np.array_equal(g.cells, expected_ros(path))
    meta = yaml.safe_load(path.read_text())
    assert g.resolution == pytest.approx(float(meta["resolution"]))
    assert g.origin == pytest.approx(tuple(float(x) for x in meta["origin"]))


def largest_start(g: Grid) -> tuple[int, int]:
    from scipy import ndimage

    lab, _ = ndimage.label(g.cells == FREE)
    sizes = np.bincount(lab.ravel())
    sizes[0] = 0
    cells = np.argwhere(lab == int(np.argmax(sizes)))
    return tuple(int(x) for x in cells[np.argmin(cells.sum(axis=1))])


@needs_shared
@pytest.mark.parametrize("path", MOVINGAI + ROS, ids=lambda p: p.name)
def test_tracc_covers_every_shared_map(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        g = load_map(path)
    if g.size > 600_000:
        g = coarsen(g, math.ceil(math.sqrt(g.size / 600_000)))
    r = gridcover.cover(g, start=largest_start(g))
    v = gridcover.verify(g, r, require_complete=True)
    assert v.ok, str(v)


def test_fixture_quirks():
    with pytest.warns(UserWarning, match="does not exist; using map_office_raw.pgm"):
        g = load_map(DATA / "office" / "map_office_raw.yaml")
    assert g.shape == (384, 384)
    t = load_map(DATA / "testmap.yaml")  # quoted strings, yaw 1.0
    assert t.origin == (2.0, 3.0, 1.0) and t.meta["mode"] == "trinary"
    n = load_map(DATA / "testmap2.yaml")  # negate 1: dark is free
    raw = np.asarray(Image.open(DATA / "testmap2.png").convert("L"))
    assert ((raw == 0) == (n.cells == FREE)).all()
    ten = load_map(DATA / "TenByTen.yaml")  # intermediate greys are unknown = outside
    assert ten.outside_count == 2
    a = load_map(DATA / "arena.map")
    assert a.obstacle_count == 347  # obstacles are T only


def test_movingai_quirks_and_refusals():
    body = b"type octile\r\nheight 2\r\nwidth 3\r\nmap\r\n.@T\r\nGSW"  # CRLF, no final newline
    g = parse_movingai(body)
    assert g.cells.tolist() == [[0, 1, 1], [0, 0, 1]]
    for data, words in [
        (b"type octile-corner\nheight 2\nwidth 2\nmap\n00\n00\n", "unsupported MovingAI type"),
        (b"type octile\nheight 5\nwidth 3\nmap\n...\n...\n", "truncated"),
        (b"type octile\nheight 999999999\nwidth 999999999\nmap\n.\n", "cap"),
        (b"type octile\nheight 1\nwidth 3\nmap\n.x.\n", "unknown MovingAI terrain"),
        (b"height 1\nwidth 1\nmap\n.\n", "type octile"),
    ]:
        with pytest.raises(MapFormatError, match=words):
            parse_movingai(data, "m.map")


def test_yaml_refusals(tmp_path):
    good = "image: TenByTen.pgm\nresolution: 1.0\norigin: [0, 0, 0]\nnegate: 0\n"
    cases = {
        "- a\n- b\n": "must be a mapping",
        good + "occupied_thresh: 0.65\n": "lacks required key",
        good + "occupied_thresh: 0.2\nfree_thresh: 0.5\n": "thresholds must satisfy",
        good + "occupied_thresh: 1.5\nfree_thresh: 0.1\n": "thresholds must satisfy",
        good.replace("TenByTen.pgm", "nothere.pgm")
        + "occupied_thresh: .6\nfree_thresh: .2\n": "not found",
        good + "occupied_thresh: .6\nfree_thresh: .2\nmode: fancy\n": "mode must be",
        "!!python/object/apply:os.system ['true']\n": "not valid YAML",
        "image: [unclosed\n": "not valid YAML",
    }
    (tmp_path / "TenByTen.pgm").write_bytes((DATA / "TenByTen.pgm").read_bytes())
    for i, (text, words) in enumerate(cases.items()):
        f = tmp_path / f"m{i}.yaml"
        f.write_text(text)
        with pytest.raises(MapFormatError, match=words):
            load_map(f)


def test_image_maps_threshold_and_alpha(tmp_path):
    a = np.zeros((2, 3, 4), np.uint8)
    a[..., :3] = np.array([[0, 100, 255], [200, 60, 255]], np.uint8)[..., None]
    a[..., 3] = 255
    a[1, 2, 3] = 0  # transparent: outside
    Image.fromarray(a, "RGBA").save(tmp_path / "m.png")
    g = load_map(tmp_path / "m.png")
    assert g.cells.tolist() == [[1, 1, 0], [0, 1, 2]]
    g = load_map(tmp_path / "m.png", threshold=0.7)
    assert g.cells.tolist() == [[1, 0, 0], [0, 1, 2]]
    Image.fromarray(np.array([[0, 255]], np.uint8), "L").convert("P").save(tmp_path / "p.png")
    assert load_map(tmp_path / "p.png").cells.tolist() == [[1, 0]]
    (tmp_path / "p2.pgm").write_bytes(b"P2\n# comment\n2 1\n1000\n0 1000\n")  # ASCII, 16-bit
    assert load_map(tmp_path / "p2.pgm").cells.tolist() == [[1, 0]]


def test_coarsening_rules_and_frame():
    cells = np.array([[0, 0, 1, 0, 2], [0, 0, 0, 0, 0], [0, 2, 0, 0, 0]], np.uint8)
    g = Grid(cells, resolution=0.5, origin=(1.0, 2.0, 0.0))
    c = coarsen(g, 2)
    # blocks: [0 0;0 0]=free, [1 0;0 0]=obstacle, [2;0]+pad=outside; [0 2;pad]=outside, ...
    assert c.cells.tolist() == [[FREE, OBSTACLE, OUTSIDE], [OUTSIDE, OUTSIDE, OUTSIDE]]
    assert c.resolution == 1.0
    # each coarse cell keeps the world position of the cells it covers
    fine = cell_to_world([(0, 0), (1, 1)], g).mean(axis=0)
    assert np.allclose(cell_to_world([(0, 0)], c)[0], fine)


@settings(max_examples=200, deadline=None)
@given(
    st.integers(1, 50),
    st.integers(1, 50),
    st.floats(0.01, 2.0),
    st.floats(-100, 100),
    st.floats(-100, 100),
    st.floats(-math.pi, math.pi),
)
def test_cell_to_world_and_back(h, w, res, ox, oy, yaw):
    g = Grid(np.zeros((h, w), np.uint8), resolution=res, origin=(ox, oy, yaw))
    rc = np.argwhere(np.ones((h, w), bool))
    xy = cell_to_world(rc, g)
    assert np.array_equal(world_to_cell(xy, g), rc)
    # the lower-left cell's centre is half a cell from the origin along both map axes
    ll = cell_to_world([(h - 1, 0)], g)[0] - (ox, oy)
    c, s = math.cos(yaw), math.sin(yaw)
    assert np.allclose(ll, (0.5 * res * (c - s), 0.5 * res * (s + c)))


def test_round_trips(tmp_path):
    rng = np.random.default_rng(1)
    cells = rng.integers(0, 3, size=(7, 9)).astype(np.uint8)
    g = Grid(cells, resolution=0.05, origin=(-1.5, 2.25, 0.5))
    save_map(g, tmp_path / "m.yaml")
    back = load_map(tmp_path / "m.yaml")
    assert np.array_equal(back.cells, cells) and back.origin == g.origin
    assert back.resolution == g.resolution
    two = Grid(np.minimum(cells, 1))
    save_map(two, tmp_path / "m.map")
    assert np.array_equal(load_map(tmp_path / "m.map").cells, two.cells)
    save_map(g, tmp_path / "m.txt")
    assert np.array_equal(load_map(tmp_path / "m.txt").cells, cells)


def test_waypoints_in_every_format(tmp_path):
    g = load_map(DATA / "testmap.yaml")
    r = gridcover.cover(g, start=largest_start(g))
    for ext in (".csv", ".json", ".geojson", ".yaml"):
        write_waypoints(tmp_path / f"w{ext}", r)
    with (tmp_path / "w.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(r.path)
    x0, y0 = cell_to_world(r.path[:1], g)[0]
    assert abs(float(rows[0]["x"]) - x0) < 1e-6 and abs(float(rows[0]["y"]) - y0) < 1e-6
    # yaw points along the first move
    x1, y1 = cell_to_world(r.path[1:2], g)[0]
    assert abs(float(rows[0]["yaw"]) - math.atan2(y1 - y0, x1 - x0)) < 1e-6
    gj = json.loads((tmp_path / "w.geojson").read_text())
    kinds = [f["properties"]["kind"] for f in gj["features"]]
    assert kinds == ["path", "obstacles_found", "unscanned"]
    assert len(gj["features"][0]["geometry"]["coordinates"]) == len(r.path)
    js = json.loads((tmp_path / "w.json").read_text())
    assert len(js["waypoints"]) == len(r.path)
    y = yaml.safe_load((tmp_path / "w.yaml").read_text())
    assert y["header"]["frame_id"] == "map" and len(y["poses"]) == len(r.path)


SUFFIXES = [".txt", ".map", ".yaml", ".png", ".pgm"]


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=300), st.sampled_from(SUFFIXES))
def test_any_bytes_give_a_grid_or_a_gridcover_error(tmp_path_factory, data, suffix):
    f = tmp_path_factory.mktemp("fuzz") / f"m{suffix}"
    f.write_bytes(data)
    try:
        g = load_map(f)
    except gridcover.GridcoverError:
        return
    assert isinstance(g, Grid) and g.size > 0


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 10**9), st.integers(1, 10**9), st.binary(max_size=50))
def test_headers_claiming_huge_sizes_are_refused_before_allocating(h, w, tail):
    data = f"type octile\nheight {h}\nwidth {w}\nmap\n".encode() + tail
    try:
        g = parse_movingai(data)
    except MapFormatError:
        return
    assert g.size == h * w <= len(tail)


BAD = {
    "trunc.pgm": b"P5\n100 100\n255\n" + b"\x00" * 10,
    "huge.pgm": b"P5\n1000000000 1000000000\n255\n\x00",
    "garbage.map": bytes(range(256)) * 4,
    "wrongh.map": b"type octile\nheight 5\nwidth 3\nmap\n...\n...\n",
    "corner.map": b"type octile-corner\nheight 2\nwidth 2\nmap\n00\n00\n",
    "hugeh.map": b"type octile\nheight 999999999\nwidth 999999999\nmap\n.\n",
    "noimage.yaml": b"resolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.65\n"
    b"free_thresh: 0.196\nnegate: 0\n",
    "missing.yaml": b"image: nothere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
    b"occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n",
    "notmap.yaml": b"- a\n- b\n",
    "evil.yaml": b"!!python/object/apply:os.system ['touch /tmp/gridcover-test-pwned']\n",
    "trunc.png": b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00",
    "range.yaml": b"image: x.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 1.65\n"
    b"free_thresh: 0.196\nnegate: 0\n",
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_map_files_fail_cleanly_from_the_cli(capsys, tmp_path, name):
    from gridcover.cli import main

    f = tmp_path / name
    f.write_bytes(BAD[name])
    try:
        main(["run", str(f)])
        code = 0
    except SystemExit as e:
        code = int(e.code or 0)
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gridcover: error: ") and name in lines[0]
    assert not Path("/tmp/gridcover-test-pwned").exists()


def test_start_outside_the_area_fails_cleanly(capsys):
    from gridcover.cli import main

    g = load_map(DATA / "TenByTen.yaml")
    r, c = (int(x) for x in np.argwhere(g.cells == OUTSIDE)[0])
    with pytest.raises(SystemExit) as e:
        main(["run", str(DATA / "TenByTen.yaml"), "--start", f"{r},{c}"])
    assert e.value.code == 2
    assert "is outside the area" in capsys.readouterr().err


def test_info_convert_and_coarse_run(capsys, tmp_path):
    from gridcover.cli import main

    main(["info", str(DATA / "testmap.yaml")])
    out = capsys.readouterr().out
    assert "10 rows x 10 columns" in out and "resolution: 0.1 m" in out and "largest:" in out
    main(["convert", str(DATA / "lak105d.map"), str(tmp_path / "lak.yaml")])
    assert load_map(tmp_path / "lak.yaml").shape == (25, 31)
    wp = tmp_path / "w.csv"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = largest_start(load_map(DATA / "office" / "map_office_raw.yaml", cell_size=0.2))
    main(
        [
            "run",
            str(DATA / "office" / "map_office_raw.yaml"),
            "--cell-size",
            "0.2",
            "--start",
            f"{s[0]},{s[1]}",
            "--waypoints",
            str(wp),
            "-q",
        ]
    )
    out, err = capsys.readouterr()
    assert "verified" in out and "warning" in err
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert load_map(DATA / "office" / "map_office_raw.yaml", cell_size=0.2).shape == (96, 96)


def test_overlay_figure(tmp_path, capsys):
    from gridcover.cli import main

    out = tmp_path / "ov.png"
    main(["run", str(DATA / "testmap.yaml"), "--overlay", str(out), "-q"])
    with Image.open(out) as im:
        assert im.width > 500
    with pytest.raises(SystemExit) as e:
        main(["run", "--scenario", "paper-fig2", "--overlay", str(out)])
    assert e.value.code == 2 and "needs a map with an image" in capsys.readouterr().err
