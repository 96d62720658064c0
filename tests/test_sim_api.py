"""The simulator server's API (gridcover.web): fields, runs, exports, limits and refusals."""

from __future__ import annotations

import base64
import json
import re
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

with warnings.catch_warnings():  # newer Starlette prefers httpx2 to httpx; either works
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient

import gridcover
import gridcover.planners
import gridcover.sensors
from gridcover.generate import GENERATORS
from gridcover.web import Limits, create_app
from gridcover.web.app import STATIC

DATA = Path(__file__).parent / "data"
LIMITS = Limits(max_body_bytes=2 << 20, max_cells=1_000_000, max_image_pixels=2_000_000, workers=2)


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(limits=LIMITS)) as c:
        yield c


def field(grid: gridcover.Grid, start=None) -> dict:
    s = start if start is not None else grid.default_start()
    return {
        "name": grid.name,
        "height": grid.height,
        "width": grid.width,
        "cells": base64.b64encode(np.ascontiguousarray(grid.cells).tobytes()).decode(),
        "start": [int(s[0]), int(s[1])],
    }


def i32(s: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(s), "<i4")


def fig4() -> gridcover.Grid:
    return gridcover.get_scenario("paper-fig4").grid()


def error_of(r) -> str:
    body = r.json()
    assert set(body) == {"error"} and body["error"], body
    assert "\n" not in body["error"]
    return body["error"]


# ------------------------------------------------------------------ the page and its assets


def test_page_and_assets_are_served_from_the_package(client):
    r = client.get("/")
    assert r.status_code == 200 and "text/html" in r.headers["content-type"]
    assert "default-src 'self'" in r.headers["content-security-policy"]
    assert '<select id="scenario">' in r.text and 'role="log"' in r.text
    for name in ("sim.js", "sim.css", "icon.svg"):
        assert client.get(f"/static/{name}").status_code == 200
    # no CDN: nothing the page loads comes from another host
    for f in STATIC.iterdir():
        text = f.read_text(encoding="utf-8")
        assert not re.search(r"(src|href)=[\"']?(https?:)?//", text), f.name
        assert "import(" not in text and "@import" not in text, f.name


def test_static_files_ship_with_the_package():
    import tomllib

    cfg = tomllib.loads((Path(__file__).parent.parent / "pyproject.toml").read_text())
    assert "web/static/*" in cfg["tool"]["setuptools"]["package-data"]["gridcover"]
    web = " ".join(cfg["project"]["optional-dependencies"]["web"])  # the server: an extra
    for dep in ("starlette", "uvicorn", "python-multipart"):
        assert dep in web


def test_meta_declares_planners_from_the_registry(client):
    m = client.get("/api/meta").json()
    names = [p["name"] for p in m["planners"]]
    assert names == gridcover.planner_names()
    tracc = m["planners"][0]
    kinds = {p["name"]: p["kind"] for p in tracc["params"]}
    assert kinds == {"sweep": "choice", "skip_sensed": "bool", "replan": "choice"}
    assert [s["name"] for s in m["scenarios"]] == gridcover.scenario_names()
    assert set(m["generators"]) == set(GENERATORS)
    assert m["limits"]["max_cells"] == LIMITS.max_cells
    assert m["initial"] is None


def test_initial_map_is_offered(tmp_path):
    g = gridcover.Grid(np.zeros((3, 4), np.uint8), start=(1, 2), name="m.txt")
    app = create_app(g, limits=LIMITS, pool=gridcover.web.runner.RunPool())  # pool not started
    with TestClient(app) as c:
        init = c.get("/api/meta").json()["initial"]
    assert (init["height"], init["width"], init["start"]) == (3, 4, [1, 2])


# ------------------------------------------------------------------ fields


def test_scenario(client):
    j = client.get("/api/scenario/paper-fig4").json()
    cells = np.frombuffer(base64.b64decode(j["cells"]), np.uint8).reshape(11, 11)
    assert np.array_equal(cells, fig4().cells) and j["start"] == [0, 0]
    r = client.get("/api/scenario/nope")
    assert r.status_code == 404 and "paper-fig4" in error_of(r)


@pytest.mark.parametrize("kind", sorted(GENERATORS))
def test_generate(client, kind):
    j = client.post(
        "/api/generate", json={"kind": kind, "height": 30, "width": 40, "seed": 3}
    ).json()
    g = GENERATORS[kind](30, 40, seed=3)
    assert base64.b64decode(j["cells"]) == g.cells.tobytes()


@pytest.mark.parametrize(
    ("body", "status", "words"),
    [
        ({"kind": "lava", "height": 5, "width": 5}, 400, "kind must be one of"),
        ({"kind": "random", "height": "5", "width": 5}, 400, "height must be an integer"),
        ({"kind": "random", "height": 0, "width": 5}, 400, "must lie in"),
        ({"kind": "random", "height": 2000, "width": 2000}, 413, "over the limit"),
        ({"kind": "random", "height": 5, "width": 5, "density": 2}, 400, "density"),
    ],
)
def test_generate_refusals(client, body, status, words):
    r = client.post("/api/generate", json=body)
    assert r.status_code == status and words in error_of(r)


def upload(client, *paths: Path, names=None, extra=None):
    files = [
        ("files", ((names or {}).get(p.name, p.name), p.read_bytes(), "application/octet-stream"))
        for p in paths
    ]
    return client.post("/api/upload", files=files, data=extra or {})


def test_upload_text_movingai_and_ros(client, tmp_path):
    txt = tmp_path / "f.txt"
    txt.write_text("..#\n.S.\n?..\n")
    j = upload(client, txt).json()
    assert (j["height"], j["width"], j["start"]) == (3, 3, [1, 1])
    assert list(base64.b64decode(j["cells"])) == [0, 0, 1, 0, 0, 0, 2, 0, 0]
    j = upload(client, DATA / "arena.map").json()
    assert (j["height"], j["width"]) == gridcover.io.load_map(DATA / "arena.map").shape
    j = upload(client, DATA / "testmap.yaml", DATA / "testmap.png").json()
    want = gridcover.io.load_map(DATA / "testmap.yaml")
    assert base64.b64decode(j["cells"]) == want.cells.tobytes()
    assert j["resolution"] == pytest.approx(0.1) and j["name"] == "testmap.yaml"
    both = (DATA / "testmap.yaml", DATA / "testmap.png")
    j = upload(client, *both, extra={"cell_pixels": "2"}).json()
    assert (j["height"], j["width"]) == gridcover.io.load_map(
        DATA / "testmap.yaml", cell_pixels=2
    ).shape


def test_upload_refusals(client, tmp_path):
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\x00garbage" * 20)
    r = upload(client, bad)
    assert r.status_code == 400 and "bad.png" in error_of(r) and str(tmp_path) not in error_of(r)
    r = upload(client, DATA / "testmap.yaml")
    assert r.status_code == 400 and "upload it with the YAML" in error_of(r)
    ragged = tmp_path / "r.txt"
    ragged.write_text("...\n..\n")
    assert "not rectangular" in error_of(upload(client, ragged))
    r = upload(client, DATA / "arena.map", DATA / "lak105d.map")
    assert r.status_code == 400 and "one map file" in error_of(r)
    r = upload(client, DATA / "arena.map", names={"arena.map": "..hidden"})
    assert r.status_code == 400 and "file name" in error_of(r)
    many = [DATA / n for n in ("arena.map", "lak105d.map", "testmap.png", "testmap2.png")]
    r = upload(client, *many, DATA / "TenByTen.pgm")
    assert r.status_code == 400
    r = client.post("/api/upload", content=b"not a form", headers={"content-type": "text/plain"})
    assert r.status_code == 400
    # an image whose header claims too many pixels is refused before it is decoded
    from PIL import Image

    big = tmp_path / "big.png"
    Image.new("L", (1500, 1500), 255).save(big)
    r = upload(client, big)
    assert r.status_code == 413 and "cell pixels" in error_of(r)
    # a YAML pointing at a file elsewhere on the server reads only the uploaded one
    y = tmp_path / "y.yaml"
    y.write_text((DATA / "testmap.yaml").read_text().replace('"testmap.png"', '"/etc/testmap.png"'))
    j = upload(client, y, DATA / "testmap.png").json()
    assert j["height"] == gridcover.io.load_map(DATA / "testmap.yaml").height


# ------------------------------------------------------------------ runs


def test_run_fig4_matches_the_library(client):
    r = client.post("/api/run", json={"field": field(fig4()), "planner": "tracc"})
    assert r.status_code == 200
    j = r.json()
    want = gridcover.cover(fig4(), planner="tracc")
    path = i32(j["path"])
    assert [f"C{i + 1}" for i in path] == want.ids()
    assert list(np.frombuffer(base64.b64decode(j["kinds"]), np.uint8)) == want.step_kinds.tolist()
    assert [f"C{i + 1}" for i in i32(j["blocked"])] == ["C41"]
    assert j["meta"]["metrics"]["moves"] == 78 and j["meta"]["status"] == "complete"
    assert sorted(i32(j["obstacles_found"]) + 1) == [5, 30, 40, 42, 52, 58, 86, 95]


def test_run_params_budget_and_other_planners(client):
    body = {"field": field(fig4()), "planner": "tracc", "params": {"sweep": "list"}}
    j = client.post("/api/run", json=body).json()
    assert j["meta"]["params"]["sweep"] == "list"
    j = client.post("/api/run", json={"field": field(fig4()), "budget": 10}).json()
    assert j["meta"]["status"] == "budget_exhausted" and len(i32(j["path"])) == 11
    for name in gridcover.planner_names():
        j = client.post("/api/run", json={"field": field(fig4()), "planner": name}).json()
        assert j["meta"]["planner"] == name
        assert len(i32(j["path"])) == j["meta"]["metrics"]["moves"] + 1


def test_result_export_is_the_json_contract(client):
    r = client.post("/api/result", json={"field": field(fig4())})
    assert r.status_code == 200 and "attachment" in r.headers["content-disposition"]
    got = r.json()
    want = gridcover.cover(fig4()).to_dict()
    assert got["schema"] == "gridcover.result/1"
    for key in ("path", "step_kinds", "blocked", "unsensed", "obstacles_found", "status"):
        assert got[key] == want[key], key


def _same_run(j: dict, want: gridcover.CoverageResult) -> None:
    """The API's compact run is the library's result for the same inputs."""
    w = want.grid.width
    flat = want.path[:, 0] * w + want.path[:, 1]
    assert i32(j["path"]).tolist() == flat.tolist()
    assert list(np.frombuffer(base64.b64decode(j["kinds"]), np.uint8)) == want.step_kinds.tolist()
    for key in ("unsensed", "blocked", "obstacles_found"):
        cells = getattr(want, key)
        assert i32(j[key]).tolist() == (cells[:, 0] * w + cells[:, 1]).tolist(), key
    meta = want.to_dict_meta()
    assert j["meta"]["sensor"] == meta["sensor"] and j["meta"]["status"] == meta["status"]
    assert j["meta"].get("motion", 4) == meta.get("motion", 4)
    got_m = {k: v for k, v in j["meta"]["metrics"].items() if k != "seconds"}
    assert got_m == {k: v for k, v in meta["metrics"].items() if k != "seconds"}


def _rooms() -> gridcover.Grid:
    return GENERATORS["rooms"](24, 30, seed=5)


@pytest.mark.parametrize("sensor", ["disc:2", "square", "square:2", "disc:3:los"])
@pytest.mark.parametrize("make", [fig4, _rooms], ids=["fig4", "rooms"])
def test_run_with_a_sensor_matches_the_library(client, sensor, make):
    g = make()
    r = client.post("/api/run", json={"field": field(g), "planner": "tracc", "sensor": sensor})
    assert r.status_code == 200, r.text
    j = r.json()
    want = gridcover.cover(g, start=g.default_start(), planner="tracc", sensor=sensor)
    _same_run(j, want)
    assert j["meta"]["sensor"] == gridcover.sensors.parse_sensor(sensor).name
    # the footprint the page draws and senses with is the library's sensor
    sens = gridcover.sensors.parse_sensor(sensor)
    fp = j["footprint"]
    assert fp["name"] == sens.name and fp["los"] == sens.los
    assert fp["offsets"] == sens.offsets.tolist() and fp["offsets"][0] == [0, 0]
    if sens.los:
        ptr, cells = sens.rays
        assert fp["ray_ptr"] == ptr.tolist() and fp["ray_cells"] == cells.tolist()
    else:
        assert fp["ray_ptr"] is None


def test_a_sensor_changes_the_run(client):
    """Not a vacuous match: the sensors give different runs on the same field."""
    g = _rooms()
    got = {
        s: i32(client.post("/api/run", json={"field": field(g), "sensor": s}).json()["path"])
        for s in ("cross", "disc:2", "square")
    }
    assert len({a.tobytes() for a in got.values()}) == 3
    j = client.post("/api/run", json={"field": field(g)}).json()
    assert j["meta"]["sensor"] == "cross" and len(j["footprint"]["offsets"]) == 5


def test_a_sensor_wider_than_the_field_is_capped_as_the_library_caps_it(client):
    g = gridcover.Grid(np.zeros((3, 4), np.uint8))
    j = client.post("/api/run", json={"field": field(g), "sensor": "disc:9"}).json()
    want = gridcover.cover(g, sensor="disc:9")
    assert j["meta"]["sensor"] == want.sensor == j["footprint"]["name"]
    _same_run(j, want)


def test_meta_lists_each_planners_sensors_and_motions(client):
    m = client.get("/api/meta").json()
    for p in m["planners"]:
        spec = gridcover.planners.PLANNERS[p["name"]]
        assert p["sensors"] == list(spec.sensors), p["name"]
        assert p["motions"] == list(spec.motions), p["name"]


def _motion8_planners() -> list[str]:
    return [n for n, s in gridcover.planners.PLANNERS.items() if 8 in s.motions]


def test_run_with_motion_8_matches_the_library(client):
    names = _motion8_planners()
    if not names:
        pytest.skip("no planner declares motion 8 yet")
    g = _rooms()
    for name in names:
        for sensor in ("cross", "disc:2:los"):
            body = {"field": field(g), "planner": name, "sensor": sensor, "motion": 8}
            r = client.post("/api/run", json=body)
            assert r.status_code == 200, r.text
            want = gridcover.cover(g, planner=name, sensor=sensor, motion=8)
            _same_run(r.json(), want)
            assert r.json()["meta"]["motion"] == 8
            assert want.metrics["length"] > want.metrics["moves"]  # it took diagonal steps
    r = client.post("/api/result", json={"field": field(g), "sensor": "disc:2", "motion": 8})
    got = r.json()
    want = gridcover.cover(g, sensor="disc:2", motion=8)
    assert (got["sensor"], got["motion"]) == ("disc:2", 8)
    assert got["path"] == want.path.tolist()


@pytest.fixture
def cross_only():
    """A planner that declares only the cross and 4 moves (BSA's kernel)."""
    from gridcover.planners import PlannerSpec, register, unregister

    register(
        PlannerSpec(
            "cross-only",
            "BSA, declared for the cross only",
            "test",
            "gridcover.planners.bsa",
            sensors=("cross",),
            motions=(4,),
        )
    )
    yield "cross-only"
    unregister("cross-only")


def test_an_unsupported_sensor_or_motion_is_refused_clearly(client, cross_only):
    f = field(fig4())
    r = client.post("/api/run", json={"field": f, "planner": cross_only, "sensor": "disc:2"})
    assert r.status_code == 400
    msg = error_of(r)
    assert "cross-only does not run with sensor disc:2" in msg and "supports: cross" in msg
    r = client.post("/api/run", json={"field": f, "planner": cross_only, "motion": 8})
    assert r.status_code == 400 and "does not run with motion 8" in error_of(r)
    four_only = [n for n, s in gridcover.planners.PLANNERS.items() if 8 not in s.motions]
    r = client.post("/api/run", json={"field": f, "planner": four_only[0], "motion": 8})
    assert r.status_code == 400
    assert f"{four_only[0]} does not run with motion 8 (it supports: 4)" in error_of(r)
    # the export is refused the same way
    r = client.post("/api/result", json={"field": f, "planner": cross_only, "sensor": "square"})
    assert r.status_code == 400 and "does not run with sensor square" in error_of(r)
    # what the planner declares passes the server's check (the worker processes, started
    # before the test registered it, do not know the planner: that is their refusal)
    r = client.post("/api/run", json={"field": f, "planner": cross_only, "sensor": "cross"})
    assert "does not run with" not in error_of(r)


@pytest.mark.parametrize(
    ("body", "words"),
    [
        ({"sensor": "disc"}, "disc needs a radius"),
        ({"sensor": "disc:0"}, "at least 1"),
        ({"sensor": "square:2.5"}, "whole number"),
        ({"sensor": "ring:2"}, "expected cross, square"),
        ({"sensor": "disc:NaN"}, "radius"),
        ({"sensor": "cross:3"}, "cross takes no radius"),
        ({"sensor": 3}, "sensor must be a spec"),
        ({"sensor": ["disc", 2]}, "sensor must be a spec"),
        ({"motion": 6}, "motion must be 4 or 8"),
        ({"motion": "8"}, "motion must be 4 or 8"),
        ({"motion": True}, "motion must be 4 or 8"),
    ],
)
def test_bad_sensor_and_motion_are_one_line_refusals(client, body, words):
    r = client.post("/api/run", json={"field": field(fig4()), **body})
    assert r.status_code == 400, r.text
    assert words in error_of(r)


def _bad_cells(n: int) -> str:
    return base64.b64encode(bytes([3]) * n).decode()


@pytest.mark.parametrize(
    ("body", "status", "words"),
    [
        (b"{{{{{", 400, "malformed JSON"),
        (b"", 400, "empty request body"),
        (b"[1, 2]", 400, "JSON object"),
        (b'"field"', 400, "JSON object"),
        ({"feild": {}}, 400, "unknown field"),
        ({}, 400, "field must be an object"),
        ({"field": {"height": 11, "width": 11}}, 400, "base64"),
        ({"field": {"height": 11, "width": 11, "cells": "@@@"}}, 400, "not valid base64"),
        ({"field": {"height": 2, "width": 2, "cells": "AAAA"}}, 400, "expected 2*2 = 4"),
        ({"field": {"height": 2, "width": 2, "cells": _bad_cells(4)}}, 400, "values must be"),
        ({"field": {"height": True, "width": 2, "cells": "AAAAAA=="}}, 400, "integer"),
        ({"field": {"height": 1001, "width": 1000, "cells": ""}}, 413, "over the limit"),
        ({"planner": "nope"}, 400, "unknown planner"),
        ({"planner": 3}, 400, "planner must be"),
        ({"params": {"sweep": "spiral"}}, 400, "choose one of"),
        ({"params": {"speed": 1}}, 400, "has no parameter"),
        ({"params": [1]}, 400, "params must be"),
        ({"budget": -1}, 400, "budget"),
        ({"start": "x"}, 400, "unknown field"),
    ],
)
def test_run_refusals(client, body, status, words):
    if isinstance(body, dict) and ("planner" in body or "params" in body or "budget" in body):
        body = {"field": field(fig4()), **body}
    kw = {"content": body} if isinstance(body, bytes) else {"json": body}
    r = client.post("/api/run", **kw, headers={"content-type": "application/json"})
    assert r.status_code == status, r.text
    assert words in error_of(r)


def test_run_refuses_bad_starts(client):
    f = field(fig4())
    cases = (([0, 4], "C5 is an obstacle"), ([11, 0], "outside the 11x11"), ("0,0", "[row"))
    for start, words in cases:
        f["start"] = start
        r = client.post("/api/run", json={"field": f})
        assert r.status_code == 400 and words in error_of(r)


def test_body_over_the_limit_is_refused(client):
    r = client.post("/api/run", content=b"x" * (LIMITS.max_body_bytes + 1))
    assert r.status_code == 413 and "MiB limit" in error_of(r)

    def chunks():  # no Content-Length: counted as it arrives
        for _ in range(LIMITS.max_body_bytes // 65536 + 2):
            yield b" " * 65536

    r = client.post("/api/run", content=chunks())
    assert r.status_code == 413
    r = client.post(
        "/api/upload", content=chunks(), headers={"content-type": "multipart/form-data; boundary=x"}
    )
    assert r.status_code == 413


def test_unknown_routes_and_methods(client):
    assert client.get("/api/nothing").status_code == 404
    r = client.get("/api/run")
    assert r.status_code == 405 and error_of(r)


def test_a_run_past_the_time_out_is_stopped_and_the_server_goes_on():
    lim = Limits(run_timeout=0.01, workers=1)
    g = GENERATORS["random"](1000, 1000, seed=0)
    with TestClient(create_app(limits=lim)) as c:
        # the first run waits for the worker to warm up; the time-out counts from the send
        r = c.post("/api/run", json={"field": field(g)})
        assert r.status_code == 422 and "limit" in error_of(r)
        r = c.post("/api/run", json={"field": field(g)})
        assert r.status_code == 422
        # the small run may or may not fit in 10 ms, but it is answered, not dropped
        r = c.post("/api/run", json={"field": field(fig4())})
        assert r.status_code in (200, 422)
        assert c.get("/api/meta").status_code == 200


def test_a_run_past_the_queue_bound_is_a_429_with_retry_after():
    pool = gridcover.web.runner.RunPool(workers=1, max_waiting=0)  # not started: none free
    with TestClient(create_app(limits=LIMITS, pool=pool)) as c:
        r = c.post("/api/run", json={"field": field(fig4())})
        assert r.status_code == 429 and int(r.headers["retry-after"]) >= 1
        assert "waiting" in error_of(r)
        h = c.get("/api/health").json()
    assert h["refused"] == 1 and h["peak_admitted"] == 0 and h["max_admitted"] == 1
    assert (h["running"], h["waiting"]) == (0, 0)


def test_health_is_ready_only_once_the_workers_have_compiled_every_planner():
    """``ready`` is false while the worker starts and compiles, true after; once it is true,
    no run of any planner, sensor kind or motion waits for a compilation."""
    pool = gridcover.web.runner.RunPool(workers=1)
    assert pool.status()["ready"] is False  # not started
    pool.start()
    try:
        with TestClient(create_app(limits=LIMITS, pool=pool)) as c:
            h = c.get("/api/health").json()  # the worker is still spawning (importing numba)
            assert h["ready"] is False and h["workers_warm"] == 0, h
            t0 = time.monotonic()
            while not (h := c.get("/api/health").json())["ready"]:
                assert time.monotonic() - t0 < 300, f"not ready within 300 s: {h}"
                time.sleep(0.1)
            assert (h["workers"], h["workers_ready"], h["workers_warm"]) == (1, 1, 1)
            f = field(fig4())
            for spec in gridcover.planners.PLANNERS.values():
                for sensor in ("cross", "square:1"):
                    for motion in getattr(spec, "motions", (4,)):
                        body = {"field": f, "planner": spec.name, "sensor": sensor}
                        r = c.post("/api/run", json={**body, "motion": motion})
                        assert r.status_code == 200, (spec.name, sensor, motion, r.text)
            h = c.get("/api/health").json()
            assert h["compiles"] == 0 and h["ready"] is True, h
    finally:
        pool.close()
    assert pool.status()["ready"] is False


def test_result_json_is_written_by_result_py():
    """The export streams through CoverageResult.write_json (not a second writer)."""
    from gridcover.web.runner import execute

    job = {
        "op": "json",
        "height": 11,
        "width": 11,
        "cells": fig4().cells.tobytes(),
        "start": [0, 0],
        "planner": "tracc",
        "params": {},
    }
    got = json.loads(execute(job))
    assert got["path"] == gridcover.cover(fig4()).path.tolist()


# ------------------------------------------------------------------ architecture


def _imports(path: Path) -> set[str]:
    import ast

    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("gridcover"):
            parts = node.module.split(".")
            out.add(parts[1] if len(parts) > 1 else "")
        elif isinstance(node, ast.Import):
            out |= {a.name.split(".")[1] for a in node.names if a.name.startswith("gridcover.")}
    return out


def test_web_imports_only_the_public_layers_and_nothing_imports_it():
    src = Path(gridcover.__file__).parent
    allowed = {"", "api", "errors", "grid", "io", "generate", "scenarios", "planners", "result"}
    for f in sorted((src / "web").glob("*.py")):
        assert _imports(f) - allowed - {"web"} == set(), f.name
    for f in sorted(src.rglob("*.py")):
        if "web" in f.relative_to(src).parts or f.name == "cli.py":
            continue
        assert "web" not in _imports(f), f"{f.relative_to(src)} imports gridcover.web"
