"""TRACC-Sim end to end: `gridcover sim` in a real headless Chromium (Debian's), via Playwright.

Under CI (``CI`` set) a missing chromium or playwright is a failure, not a skip. The run of
paper-fig4 saves ``docs/figures/sim.png``, the screenshot the README shows.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import shutil
import socket
import threading
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest

import gridcover
import gridcover.generate
import gridcover.io
from sim_server import running_server

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).parent / "data"
CHROMIUM = "/usr/bin/chromium"
SHOT = ROOT / "docs" / "figures" / "sim.png"
READY_WITHIN = 300.0  # s: the server's workers compiling, before any test's time-out


def _need(what: str) -> None:
    if os.environ.get("CI"):
        pytest.fail(f"{what}; CI must run the browser tests (.ci/run installs chromium)")
    pytest.skip(what)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim") / "server.log"
    with running_server(out, READY_WITHIN) as (url, _pid):
        yield url + "/"


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _need("playwright is not installed (pip install -e '.[test]')")
    if not Path(CHROMIUM).exists() and not shutil.which("chromium"):
        _need(f"{CHROMIUM} is missing (apt-get install chromium)")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox", "--disable-gpu"])
        yield b
        b.close()


@pytest.fixture
def page(browser, server):
    ctx = browser.new_context(viewport={"width": 1400, "height": 900})
    p = ctx.new_page()
    errors: list[str] = []
    p.on("pageerror", lambda e: errors.append(str(e)))
    p.on(
        "console",  # a refused request (4xx) is logged by the browser; the page shows it
        lambda m: (
            errors.append(m.text)
            if m.type == "error" and "Failed to load resource" not in m.text
            else None
        ),
    )
    p.goto(server)
    p.wait_for_selector("body[data-ready='1']")
    yield p
    ctx.close()
    assert not errors, errors


def wait_status(page, prefix: str, timeout: float = 60_000) -> str:
    page.wait_for_function(
        "(p) => document.getElementById('status').textContent.startsWith(p)",
        arg=prefix,
        timeout=timeout,
    )
    return page.inner_text("#status")


def metric(page, pane: str, name: str) -> str:
    return page.locator(f"#{pane} .metrics dt:text-is('{name}') + dd").inner_text()


def log_ids(page, name: str = "Traversal log") -> list[str]:
    return page.get_by_role("log", name=name, exact=True).inner_text().split()


def click_cell(page, r: int, c: int, h: int = 11, w: int = 11, pane: str = "paneA") -> None:
    """Click the centre of cell (r, c) as the page lays the field out (fit, centred)."""
    box = page.locator(f"#{pane} canvas").bounding_box()
    cs = min(box["width"] / w, box["height"] / h) * 0.98
    x = box["x"] + box["width"] / 2 + (c + 0.5 - w / 2) * cs
    y = box["y"] + box["height"] / 2 + (r + 0.5 - h / 2) * cs
    page.mouse.click(x, y)


def test_paper_fig4_runs_to_c111_with_c41_not_scanned(page):
    page.get_by_label("Scenario").select_option("paper-fig4")
    page.get_by_role("button", name="Run").click()
    wait_status(page, "tracc: complete")
    page.get_by_role("button", name="To end").click()
    want = gridcover.cover(gridcover.get_scenario("paper-fig4").grid())
    assert log_ids(page) == want.ids()  # C1 … C111, as the agent moved
    assert page.locator("canvas").count() >= 1
    body = page.inner_text("body")
    assert "C41 (blocked)" in body
    m = want.metrics
    assert metric(page, "paneA", "Moves") == str(m["moves"])
    assert metric(page, "paneA", "Turns") == str(m["turns"])
    assert metric(page, "paneA", "Sensing coverage") == f"{100 * m['coverage']:.2f} %"
    assert metric(page, "paneA", "Visit coverage") == f"{100 * m['visit_coverage']:.2f} %"
    assert metric(page, "paneA", "Not scanned") == str(len(want.unsensed))
    assert metric(page, "paneA", "Redundancy Rr") == f"{100 * m['flow_redundancy']:.2f} %"
    assert metric(page, "paneA", "Obstacles found") == "8"
    assert metric(page, "paneA", "Status") == "complete"
    page.mouse.move(5, 5)
    SHOT.parent.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOT))
    # step back and forward: the log and the metrics follow
    page.get_by_role("button", name="Step back").click()
    assert log_ids(page)[-1] == "C112" and metric(page, "paneA", "Moves") == "77"
    assert metric(page, "paneA", "Status") == "running"
    page.get_by_role("button", name="Step forward").click()
    assert log_ids(page)[-1] == "C111"
    page.get_by_role("button", name="To start").click()
    assert log_ids(page) == ["C1"] and metric(page, "paneA", "Sensing coverage") != "100.00 %"
    page.locator("#scrub").evaluate(
        "(el) => { el.value = '40'; el.dispatchEvent(new Event('input')); }"
    )
    assert len(log_ids(page)) == 41 and page.inner_text("#stepLabel") == "step 40 / 78"


def test_edit_the_field_and_run_again(page):
    page.get_by_label("Scenario").select_option("paper-fig4")
    wait_status(page, "paper-fig4")
    page.get_by_label("Erase", exact=True).check()
    click_cell(page, 2, 7)  # C30: opens C41's top side
    page.get_by_label("Obstacle", exact=True).check()
    click_cell(page, 0, 1)  # C2
    assert page.get_by_label("Scenario").input_value() == ""
    page.get_by_role("button", name="Run").click()
    wait_status(page, "tracc: complete")
    page.get_by_role("button", name="To end").click()
    grid = gridcover.get_scenario("paper-fig4").grid().cells.copy()
    grid[2, 7], grid[0, 1] = 0, 1
    want = gridcover.cover(grid, start=(0, 0))
    assert log_ids(page) == want.ids()
    assert "C2" not in log_ids(page)
    assert "Not scanned: none" in page.inner_text("#paneA .unscanned")
    assert metric(page, "paneA", "Moves") == str(want.metrics["moves"])
    # the start tool moves the start
    page.get_by_label("Start", exact=True).check()
    click_cell(page, 5, 5)
    page.get_by_role("button", name="Run").click()
    wait_status(page, "tracc:")
    page.get_by_role("button", name="To end").click()
    assert log_ids(page)[0] == "C61"


def test_compare_two_planners_in_step(page):
    page.get_by_label("Scenario").select_option("paper-fig3")
    wait_status(page, "paper-fig3")
    page.get_by_label("Second planner").select_option("boustrophedon")
    page.get_by_role("button", name="Compare").click()
    wait_status(page, "tracc: complete")
    assert page.locator("#paneB").is_visible()
    g = gridcover.get_scenario("paper-fig3").grid()
    a, b = gridcover.cover(g, planner="tracc"), gridcover.cover(g, planner="boustrophedon")
    page.get_by_role("button", name="Pause").click()
    page.get_by_role("button", name="To start").click()
    for _ in range(5):
        page.get_by_role("button", name="Step forward").click()
    assert log_ids(page, "Traversal log") == a.ids()[:6]
    assert log_ids(page, "Traversal log B") == b.ids()[:6]
    page.get_by_role("button", name="To end").click()
    assert log_ids(page, "Traversal log") == a.ids()
    assert log_ids(page, "Traversal log B") == b.ids()
    assert metric(page, "paneB", "Moves") == str(b.metrics["moves"])
    assert "boustrophedon" in page.inner_text("#paneB .pane-title")
    longest = max(a.metrics["moves"], b.metrics["moves"])
    assert page.inner_text("#stepLabel") == f"step {longest} / {longest}"


def test_permalink_restores_field_and_settings(page, browser):
    page.get_by_label("Scenario").select_option("paper-fig2")
    wait_status(page, "paper-fig2")
    page.get_by_label("Obstacle", exact=True).check()
    click_cell(page, 4, 4)
    page.locator("#pA-sweep").select_option(label="list")
    page.get_by_role("button", name="Run").click()
    wait_status(page, "tracc: complete")
    page.get_by_role("button", name="Permalink").click()
    page.wait_for_function("() => document.getElementById('permalinkOut').value !== ''")
    url = page.locator("#permalinkOut").input_value()
    assert "#v=1" in url and "src=z" in url
    other = browser.new_page(viewport={"width": 1200, "height": 800})
    other.goto(url)
    wait_status(other, "tracc: complete")
    other.get_by_role("button", name="To end").click()
    grid = np.zeros((11, 11), np.uint8)
    grid[4, 4] = 1
    want = gridcover.cover(grid, start=(0, 0), sweep="list")
    assert log_ids(other) == want.ids()
    assert other.locator("#pA-sweep option:checked").inner_text() == "list"
    other.close()


def test_exports_png_and_result_json(page):
    page.get_by_label("Scenario").select_option("paper-fig3")
    page.get_by_role("button", name="Run").click()
    wait_status(page, "tracc: complete")
    with page.expect_download() as d:
        page.get_by_role("button", name="PNG").click()
    png = Path(d.value.path()).read_bytes()
    assert png.startswith(b"\x89PNG")
    with page.expect_download() as d:
        page.get_by_role("button", name="Result JSON").click()
    got = json.loads(Path(d.value.path()).read_text())
    assert got["schema"] == "gridcover.result/1"
    assert got["path"] == gridcover.cover(gridcover.get_scenario("paper-fig3").grid()).path.tolist()


def test_upload_ros_yaml_with_its_image_and_see_errors(page):
    page.locator("#upload").set_input_files([str(DATA / "testmap.yaml"), str(DATA / "testmap.png")])
    wait_status(page, "loaded testmap.yaml")
    want = gridcover.io.load_map(DATA / "testmap.yaml")
    assert page.locator("#rows").input_value() == str(want.height)
    page.locator("#upload").set_input_files([str(DATA / "testmap.yaml")])
    msg = wait_status(page, "error:")
    assert "upload it with the YAML" in msg


def test_a_1000_by_1000_field_generates_runs_and_plays(page):
    page.locator("#rows").fill("1000")
    page.locator("#cols").fill("1000")
    page.locator("#genKind").select_option("rooms")
    page.get_by_role("button", name="Generate").click()
    wait_status(page, "generated rooms-1000x1000")
    page.get_by_role("button", name="Run").click()
    wait_status(page, "tracc:")
    # it plays by itself, many steps a frame
    page.wait_for_function(
        "() => parseInt(document.getElementById('scrub').value) > 1000", timeout=30_000
    )
    page.get_by_role("button", name="To end").click()
    n = int(page.locator("#scrub").get_attribute("max"))
    want = gridcover.cover(gridcover.generate.rooms(1000, 1000, seed=1))
    assert n == want.metrics["moves"]
    assert metric(page, "paneA", "Moves") == f"{n:,}"
    ids = log_ids(page)
    assert ids[-1] == want.ids(want.path[-1:])[0]
    assert ids[:3] == ["…", f"{n + 1 - 400:,}", "earlier"]  # the log keeps the last 400 cells
    page.get_by_role("button", name="Step back").click()
    assert metric(page, "paneA", "Moves") == f"{n - 1:,}"


def test_server_survives_garbage_and_serves_users_concurrently(server):
    port = int(server.rsplit(":", 1)[1].strip("/"))
    for junk in (
        b"GARBAGE\r\n\r\n",
        b"POST /api/run HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\n\r\n{{{{{",
        b"POST /api/run HTTP/1.1\r\nHost: x\r\nContent-Length: 99\r\n\r\n{",  # cut short
        b"\x00\xff" * 500,
    ):
        c = socket.create_connection(("127.0.0.1", port), timeout=5)
        c.sendall(junk)
        c.settimeout(2)
        with contextlib.suppress(OSError):
            c.recv(1000)
        c.close()

    def run(seed: int, out: dict) -> None:
        g = gridcover.generate.random_field(60, 70, seed=seed)
        body = {
            "field": {
                "height": 60,
                "width": 70,
                "cells": base64.b64encode(g.cells.tobytes()).decode(),
                "start": [0, 0],
            }
        }
        req = urllib.request.Request(
            server + "api/run",
            data=json.dumps(body).encode(),
            headers={"Content-Type": "application/json"},
        )
        with urllib.request.urlopen(req, timeout=60) as r:
            out[seed] = json.loads(r.read())["meta"]["metrics"]["moves"]

    got: dict[int, int] = {}
    threads = [threading.Thread(target=run, args=(s, got)) for s in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(90)
    for s in range(6):
        g = gridcover.generate.random_field(60, 70, seed=s)
        assert got[s] == gridcover.cover(g).metrics["moves"], s
    with urllib.request.urlopen(server, timeout=5) as r:
        assert r.status == 200


# ------------------------------------------------------------------ sensors and motion

SENSOR_SHOT = ROOT / "docs" / "figures" / "sim-sensor.png"


def pick_robot(page, kind: str, radius: int | None = None, los: bool = False, motion: int = 4):
    page.locator("#pA-sensor").select_option(kind)
    if radius is not None:
        page.locator("#pA-radius").fill(str(radius))
    page.locator("#pA-los").set_checked(los)
    if motion != 4:
        page.locator("#pA-motion").select_option(str(motion))


def seek(page, k: int) -> None:
    page.locator("#scrub").evaluate(
        "(el, k) => { el.value = String(k); el.dispatchEvent(new Event('input')); }", k
    )


def footprint_at(grid: np.ndarray, sensor, r: int, c: int) -> list[tuple[int, int, bool]]:
    """The footprint's cells on the grid from (r, c), each with whether it is in sight, by
    the sensor's own tables: an obstacle on the ray hides a cell; off-grid cells block
    nothing."""
    h, w = grid.shape
    ptr, rays = sensor.rays
    out = []
    for q, (dr, dc) in enumerate(sensor.offsets.tolist()):
        if not (0 <= r + dr < h and 0 <= c + dc < w):
            continue
        ray = rays[ptr[q] : ptr[q + 1]].tolist() if sensor.los else []
        hidden = any(0 <= r + a < h and 0 <= c + b < w and grid[r + a, c + b] == 1 for a, b in ray)
        out.append((r + dr, c + dc, not hidden))
    return out


PIXEL = """(cv, a) => {  // the canvas pixel near the bottom-right corner of cell (r, c)
  const [r, c, h, w] = a, cs = Math.min(cv.width / w, cv.height / h) * 0.98;
  const x = Math.round(cv.width / 2 + (c + 0.85 - w / 2) * cs);
  const y = Math.round(cv.height / 2 + (r + 0.85 - h / 2) * cs);
  return Array.from(cv.getContext("2d").getImageData(x, y, 1, 1).data);
}"""


def pixel(page, r: int, c: int, h: int, w: int) -> list[int]:
    return page.locator("#paneA canvas").evaluate(PIXEL, [r, c, h, w])


def test_pickers_offer_what_each_planner_declares(page):
    from gridcover.planners import PLANNERS

    for name, spec in PLANNERS.items():
        page.locator("#planner").select_option(name)
        kinds = page.locator("#pA-sensor option").evaluate_all("(os) => os.map((o) => o.value)")
        assert kinds == [k for k in ("cross", "square", "disc") if k in spec.sensors], name
        motions = page.locator("#pA-motion option").evaluate_all("(os) => os.map((o) => o.value)")
        assert motions == [str(m) for m in spec.motions], name
        assert page.locator("#pA-motion").is_disabled() == (len(spec.motions) < 2), name
    page.locator("#planner").select_option("tracc")
    pick_robot(page, "disc", 3, los=True)
    assert page.inner_text("#pA-spec") == "disc:3:los"
    pick_robot(page, "square", 1)
    assert page.inner_text("#pA-spec") == "square"
    pick_robot(page, "cross")
    assert page.locator("#pA-radius").is_disabled() and page.inner_text("#pA-spec") == "cross"


def test_a_sensor_run_draws_its_footprint_and_matches_the_library(page):
    from gridcover.sensors import parse_sensor

    page.get_by_label("Scenario").select_option("paper-fig4")
    wait_status(page, "paper-fig4")
    pick_robot(page, "disc", 3, los=True)
    page.get_by_role("button", name="Run").click()
    wait_status(page, "tracc: complete")
    page.get_by_role("button", name="Pause").click()
    g = gridcover.get_scenario("paper-fig4").grid()
    want = gridcover.cover(g, sensor="disc:3:los")
    sens = parse_sensor("disc:3:los")
    assert "sensor disc:3:los" in page.inner_text("#paneA .pane-sub")
    # a step where an obstacle hides part of the footprint
    path = want.path.tolist()
    k = next(
        j
        for j, (r, c) in enumerate(path)
        if j > 3 and not all(seen for *_, seen in footprint_at(g.cells, sens, r, c))
    )
    seek(page, k)
    r, c = path[k]
    cells = footprint_at(g.cells, sens, r, c)
    n, seen = len(cells), sum(x[2] for x in cells)
    ds = page.locator("#paneA").evaluate("(e) => ({...e.dataset})")
    assert ds == {"footprint": "disc:3:los", "footprintCells": str(n), "footprintSeen": str(seen)}
    # drawn: a cell of the footprint in sight is shaded, one outside it is not
    inside = next((i, j) for i, j, ok in cells if ok and (i, j) != (r, c))
    on_fp = {(i, j) for i, j, _ in cells}
    outside = next((i, j) for i in range(11) for j in range(11) if (i, j) not in on_fp)
    on_in, on_out = pixel(page, *inside, 11, 11), pixel(page, *outside, 11, 11)
    page.get_by_label("footprint", exact=True).uncheck()
    off_in, off_out = pixel(page, *inside, 11, 11), pixel(page, *outside, 11, 11)
    assert on_out == off_out
    assert on_in != off_in and on_in[0] - on_in[2] > off_in[0] - off_in[2] + 20  # orange tint
    page.get_by_label("footprint", exact=True).check()
    # at the end the page's knowledge is the run's: the same cells sensed and not
    page.get_by_role("button", name="To end").click()
    assert log_ids(page) == want.ids()
    m = want.metrics
    assert metric(page, "paneA", "Moves") == str(m["moves"])
    assert metric(page, "paneA", "Sensing coverage") == f"{100 * m['coverage']:.2f} %"
    assert metric(page, "paneA", "Sensed") == f"{m['sensed']} / {m['sensable']}"
    assert metric(page, "paneA", "Not scanned") == str(len(want.unsensed))
    assert metric(page, "paneA", "Redundancy Rr") == f"{100 * m['flow_redundancy']:.2f} %"
    assert metric(page, "paneA", "Obstacles found") == str(len(want.obstacles_found))
    assert metric(page, "paneA", "Turns") == str(m["turns"])


def _length(x: float) -> str:
    return str(round(x)) if abs(x - round(x)) < 1e-9 else f"{x:.2f}"


def test_motion_8_with_a_line_of_sight_disc_on_a_field_with_obstacles(page):
    from gridcover.planners import PLANNERS

    motion = 8 if 8 in PLANNERS["tracc"].motions else 4
    page.locator("#rows").fill("24")
    page.locator("#cols").fill("32")
    page.locator("#genKind").select_option("random")
    page.locator("#genSeed").fill("4")
    page.get_by_role("button", name="Generate").click()
    wait_status(page, "generated random-24x32")
    pick_robot(page, "disc", 3, los=True, motion=motion)
    page.get_by_role("button", name="Run").click()
    wait_status(page, "tracc: complete")
    page.get_by_role("button", name="Pause").click()
    g = gridcover.generate.random_field(24, 32, seed=4)
    kw = {"motion": 8} if motion == 8 else {}
    want = gridcover.cover(g, start=(0, 0), sensor="disc:3:los", **kw)
    page.get_by_role("button", name="To end").click()
    assert log_ids(page) == want.ids()
    m = want.metrics
    for name, key in (("Moves", "moves"), ("Turns", "turns"), ("Visited", "visited")):
        assert metric(page, "paneA", name) == str(m[key]), name
    assert metric(page, "paneA", "Length") == _length(m.get("length", m["moves"]))
    assert metric(page, "paneA", "Sensing coverage") == f"{100 * m['coverage']:.2f} %"
    assert metric(page, "paneA", "Not scanned") == str(len(want.unsensed))
    assert metric(page, "paneA", "Redundancy Rr") == f"{100 * m['flow_redundancy']:.2f} %"
    if motion == 8:
        assert m["length"] > m["moves"]  # diagonal steps, drawn corner to corner
        assert f"motion {motion}" in page.inner_text("#paneA .pane-sub")
    seek(page, round(0.4 * m["moves"]))
    page.mouse.move(5, 5)
    SENSOR_SHOT.parent.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SENSOR_SHOT))


def test_bad_sensor_input_is_a_message_in_the_page(page):
    page.get_by_label("Scenario").select_option("paper-fig4")
    wait_status(page, "paper-fig4")
    pick_robot(page, "disc", 0)
    page.get_by_role("button", name="Run").click()
    msg = wait_status(page, "error:")
    assert "disc:0" in msg and "at least 1" in msg and "Traceback" not in msg
    pick_robot(page, "square", 1)
    page.locator("#pA-radius").fill("2.5")
    page.get_by_role("button", name="Run").click()
    page.wait_for_function("() => document.getElementById('status').textContent.includes('2.5')")
    assert "whole number" in page.inner_text("#status")
    # a permalink asking for what the planner does not run with says so
    url = page.url.split("#")[0] + "#v=1&src=scenario:paper-fig4&p=bsa&s=disc:2&m=8"
    page.goto("about:blank")
    page.goto(url)
    page.wait_for_selector("body[data-ready='1']")
    msg = wait_status(page, "error:")
    assert "bsa does not run with" in msg and "motion 8" in msg


def test_compare_two_sensors_and_the_permalink_keeps_them(page, browser):
    from gridcover.planners import PLANNERS

    motion = 8 if 8 in PLANNERS["tracc"].motions else 4
    page.get_by_label("Scenario").select_option("paper-fig3")
    wait_status(page, "paper-fig3")
    pick_robot(page, "disc", 2, motion=motion)
    page.get_by_label("Second planner").select_option("tracc")
    page.locator("#pB-sensor").select_option("square")
    page.locator("#pB-radius").fill("1")  # square:1 is the square
    page.get_by_role("button", name="Compare").click()
    wait_status(page, "tracc: complete")
    page.get_by_role("button", name="Pause").click()
    page.get_by_role("button", name="To end").click()
    g = gridcover.get_scenario("paper-fig3").grid()
    kw = {"motion": 8} if motion == 8 else {}
    a = gridcover.cover(g, sensor="disc:2", **kw)
    b = gridcover.cover(g, sensor="square")
    assert log_ids(page, "Traversal log") == a.ids()
    assert log_ids(page, "Traversal log B") == b.ids()
    assert "sensor square · motion 4" in page.inner_text("#paneB .pane-sub")
    for pane, want in (("paneA", a), ("paneB", b)):
        assert metric(page, pane, "Turns") == str(want.metrics["turns"])
        assert metric(page, pane, "Not scanned") == str(len(want.unsensed))
    assert page.locator("#paneB").evaluate("(e) => e.dataset.footprint") == "square"
    page.get_by_role("button", name="Permalink").click()
    page.wait_for_function("() => document.getElementById('permalinkOut').value !== ''")
    url = page.locator("#permalinkOut").input_value()
    other = browser.new_page(viewport={"width": 1200, "height": 800})
    other.goto(url)
    wait_status(other, "tracc: complete")
    assert other.inner_text("#pA-spec") == "disc:2" and other.inner_text("#pB-spec") == "square"
    assert other.locator("#pA-motion").input_value() == str(motion)
    other.get_by_role("button", name="To end").click()
    assert log_ids(other, "Traversal log") == a.ids()
    assert log_ids(other, "Traversal log B") == b.ids()
    other.close()
