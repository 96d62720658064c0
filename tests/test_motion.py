"""Motion models (issue 13): the diagonal step of motion 8 (never cutting a corner), the
walks' diagonal shortcuts, and every planner that declares motion 8 under every sensor —
complete, never into an unsensed or obstacle cell, no corner cutting, deterministic,
paused or not — plus the CLI's --motion and --sensor."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gridcover
from cli_runner import cli
from gridcover import knowledge as K
from gridcover.errors import InvalidParameterError
from gridcover.motion import diagonal_sides, parse_motion
from gridcover.planners import PLANNERS, get_planner
from gridcover.sim import begin, drive, new_agent, plan_walk, step, walk, walking, wanted
from gridcover.trace import RUN_ILLEGAL, RUN_OK, STEP_DETOUR, STEP_FLOW

DIAGONAL = [name for name, spec in PLANNERS.items() if 8 in spec.motions]
SENSORS = ["cross", "square", "disc:2", "disc:3:los"]


def _truth(cells: np.ndarray) -> np.ndarray:
    t = np.ascontiguousarray(cells, np.uint8).reshape(-1)
    t.setflags(write=False)
    return t


def test_the_motion_models_and_their_errors():
    assert [parse_motion(x) for x in (4, 8, "4", " 8 ", None)] == [4, 8, 4, 8, 4]
    for bad in (6, "6", "eight", 0, True, "4.5"):
        with pytest.raises(InvalidParameterError, match=r"use 4 .* or 8"):
            parse_motion(bad)
    assert diagonal_sides(5, 6, 12) == (7, 11)  # (1,1) -> (2,2): beside it (1,2), (2,1)
    assert diagonal_sides(5, 6, 7) == (-1, -1)  # a cardinal step
    assert diagonal_sides(5, 9, 15) == (-1, -1)  # (1,4) -> (3,0): no neighbour (a wrap)


def test_the_planners_declare_their_motions():
    assert DIAGONAL == ["tracc", "tracc-plus"]
    with pytest.raises(InvalidParameterError, match="bsa does not run with motion 8"):
        gridcover.cover(np.zeros((4, 4), bool), planner="bsa", motion=8)
    assert get_planner("tracc").check_motion("8") == 8


def _agent_on(cells: np.ndarray, motion: int, sensor: str = "square"):
    h, w = cells.shape
    truth = np.ascontiguousarray(cells, np.uint8).reshape(-1).copy()  # writable: the footprint
    ag = new_agent(h, w, -1, 64, sensor=sensor, motion=motion)
    begin(ag, truth, 0)
    return ag, truth


def test_a_diagonal_step_needs_motion_8_and_both_side_cells_known_free():
    open3 = np.zeros((3, 3), np.uint8)
    ag, truth = _agent_on(open3, 4)
    assert step(ag, truth, 4, STEP_FLOW) == -RUN_ILLEGAL  # motion 4: not a neighbour
    ag, truth = _agent_on(open3, 8)
    assert step(ag, truth, 4, STEP_FLOW) >= 0  # (0,0) -> (1,1), both sides free
    assert ag.path[: ag.ctl[0]].tolist() == [0, 4]
    assert step(ag, truth, 0, STEP_FLOW) >= 0  # and back
    assert step(ag, truth, 8, STEP_FLOW) == -RUN_ILLEGAL  # two rows: not a neighbour
    corner = np.array([[0, 1, 0], [0, 0, 0], [0, 0, 0]], np.uint8)
    ag, truth = _agent_on(corner, 8)
    assert step(ag, truth, 4, STEP_FLOW) == -RUN_ILLEGAL  # (0,1) beside it is an obstacle
    ag, truth = _agent_on(open3, 8, sensor="cross")
    assert ag.know[4] == K.UNKNOWN
    assert step(ag, truth, 4, STEP_FLOW) == -RUN_ILLEGAL  # not sensed yet
    ag.know[4] = K.FREE
    ag.know[1] = K.UNKNOWN
    assert step(ag, truth, 4, STEP_FLOW) == -RUN_ILLEGAL  # a side cell not known free
    ag.know[1] = K.FREE
    assert step(ag, truth, 4, STEP_FLOW) >= 0


def _walk_on(cells: np.ndarray, plan_cells: list[int], motion: int) -> list[int]:
    ag, truth = _agent_on(cells, motion, sensor="square:3")
    plan = np.array(plan_cells + [0] * 8, np.int32)
    plan_walk(ag, len(plan_cells), STEP_DETOUR, -1, False)
    while walking(ag):
        assert walk(ag, truth, plan, -1) == RUN_OK
    return ag.path[: ag.ctl[0]].tolist()


def test_a_walk_takes_diagonal_shortcuts_through_known_free_cells():
    w = 6
    ell = [1, 2, 3, 3 + w, 3 + 2 * w, 3 + 3 * w]  # (0,0) -> (0,3) -> (3,3), 6 moves
    open6 = np.zeros((6, 6), np.uint8)
    assert _walk_on(open6, ell, 4) == [0, *ell]
    assert _walk_on(open6, ell, 8) == [0, 1 + w, 2 + 2 * w, 3 + 3 * w]  # 3 diagonal moves
    walled = open6.copy()
    walled[1:3, 1] = 1  # the diagonal way is shut: the shortcut goes round it, or not at all
    path = _walk_on(walled, ell, 8)
    assert path[-1] == 3 + 3 * w and len(path) - 1 < len(ell)
    for a, b in itertools.pairwise(path):
        ra, ca, rb, cb = a // w, a % w, b // w, b % w
        assert max(abs(ra - rb), abs(ca - cb)) == 1 and walled[rb, cb] == 0
        if ra != rb and ca != cb:
            assert walled[ra, cb] == 0 and walled[rb, ca] == 0


fields = st.tuples(
    st.integers(3, 18), st.integers(3, 18), st.floats(0.0, 0.35), st.integers(0, 10**6)
).map(lambda t: (np.random.default_rng(t[3]).random((t[0], t[1])) < t[2]).astype(np.uint8))


def _no_corner_cut(cells: np.ndarray, path: np.ndarray) -> bool:
    d = np.diff(path, axis=0)
    if not (np.abs(d).max(axis=1, initial=1) == 1).all():
        return False
    diag = (d[:, 0] != 0) & (d[:, 1] != 0)
    a, dd = path[:-1][diag], d[diag]
    return bool(
        (cells[a[:, 0] + dd[:, 0], a[:, 1]] == 0).all()
        and (cells[a[:, 0], a[:, 1] + dd[:, 1]] == 0).all()
    )


@pytest.mark.parametrize("planner", DIAGONAL)
@given(cells=fields, sensor=st.sampled_from(SENSORS))
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_every_diagonal_planner_under_every_sensor(planner, cells, sensor):
    cells[0, 0] = 0
    r = gridcover.cover(cells, start=(0, 0), planner=planner, sensor=sensor, motion=8)
    assert r.motion == 8 and r.sensor == sensor
    assert (cells[r.path[:, 0], r.path[:, 1]] == 0).all()
    assert _no_corner_cut(cells, r.path)
    v = gridcover.verify(cells, r)  # sensed before entered, motion 8's steps, the claims
    assert v.ok, v.reasons
    assert r.status == "complete"
    again = gridcover.cover(cells, start=(0, 0), planner=planner, sensor=sensor, motion=8)
    assert np.array_equal(again.path, r.path)


@pytest.mark.parametrize("planner", DIAGONAL)
@pytest.mark.parametrize("sensor", ["cross", "disc:2:los"])
def test_a_diagonal_run_pauses_before_each_move_and_resumes_exactly(planner, sensor):
    """Pausing before every move (the walks' shortcuts decided at a pause) gives the run
    without pauses, and each move is asked for once."""
    from gridcover.generate import rooms

    grid = rooms(24, 30, 2)
    spec = get_planner(planner)
    params = spec.resolve_params({}) | {"_reach": 2 if sensor != "cross" else 1}
    kernel = spec.load()
    truth = np.ascontiguousarray(grid.cells).reshape(-1)
    truth = truth.copy() if sensor != "cross" else _truth(grid.cells)
    plain = drive(kernel, truth, 24, 30, 0, params, -1, sensor=sensor, motion=8)
    asked: list[int] = []

    def on_pause(ag):
        asked.append(wanted(ag))
        return True

    paused = drive(kernel, truth, 24, 30, 0, params, -1, on_pause=on_pause, sensor=sensor, motion=8)
    assert paused.status == plain.status == RUN_OK
    assert np.array_equal(paused.path, plain.path)
    assert asked == plain.path[1:].tolist()
    steps = np.diff(np.stack(np.divmod(plain.path, 30), axis=1), axis=0)
    assert ((steps[:, 0] != 0) & (steps[:, 1] != 0)).any()  # it did step diagonally


def test_diagonal_moves_shorten_a_run_and_its_length_counts_them():
    from gridcover.generate import rooms

    g = rooms(48, 48, 3)
    four = gridcover.cover(g, start=(0, 0), planner="tracc-plus")
    eight = gridcover.cover(g, start=(0, 0), planner="tracc-plus", motion=8)
    assert eight.metrics["moves"] < four.metrics["moves"]
    d = np.abs(np.diff(eight.path, axis=0)).sum(axis=1)
    assert eight.metrics["length"] == pytest.approx((d == 1).sum() + np.sqrt(2) * (d == 2).sum())
    assert four.metrics["length"] == four.metrics["moves"]


def test_the_cross_with_motion_4_is_unchanged_by_naming_them():
    g = gridcover.get_scenario("paper-fig4").grid()
    plain = gridcover.cover(g)
    named = gridcover.cover(g, sensor="cross", motion=4)
    assert np.array_equal(plain.path, named.path) and plain.metrics == named.metrics | {
        "seconds": plain.metrics["seconds"]
    }


def test_run_takes_sensor_and_motion_and_records_them(capsys, tmp_path):
    g = gridcover.get_scenario("paper-fig4").grid()
    field = tmp_path / "fig4.txt"
    gridcover.save_map(g, field)
    out = tmp_path / "r.json"
    code, text, err = cli(
        capsys, "run", str(field), "--sensor", "square", "--motion", "8",
        "--json", str(out), "-q",
    )  # fmt: skip
    assert code == 0, err
    d = json.loads(out.read_text())
    assert (d["sensor"], d["motion"]) == ("square", 8)
    assert "verified" in text and "motion 8" in text
    code, text, err = cli(capsys, "verify", str(field), str(out))
    assert code == 0 and "motion 8" in text, err
    d["path"][1] = [1, 1]  # a diagonal from C1 into C13 with C2 unsensed... not a legal step
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(d))
    code, text, err = cli(capsys, "verify", str(field), str(bad))
    assert code == 1


@pytest.mark.parametrize(
    "args",
    [
        ["--sensor", "disc:0"],
        ["--sensor", "disc:-1"],
        ["--sensor", "square:x"],
        ["--sensor", "ring:2"],
        ["--sensor", "disc:2:lost"],
        ["--motion", "6"],
        ["--planner", "bsa", "--motion", "8"],
    ],
)
def test_run_refuses_a_bad_model_in_one_line_and_writes_nothing(capsys, tmp_path, args):
    out = tmp_path / "r.json"
    code, _text, err = cli(capsys, "run", "--scenario", "paper-fig4", "--json", str(out), *args)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not out.exists()


def test_bench_sweeps_sensors_and_motions_where_planners_support_them(capsys, tmp_path):
    code, _text, err = cli(
        capsys, "bench", "gen:open:size=12:seeds=1", "--planners", "tracc,bsa",
        "--sensor", "cross,disc:2", "--motion", "4,8", "--out", str(tmp_path), "--jobs", "1",
    )  # fmt: skip
    assert code == 0, err
    assert "bsa not run with motion 8" in err
    import csv

    with open(tmp_path / "results.csv") as f:
        rows = list(csv.DictReader(f))
    runs = sorted((r["planner"], r["params"]) for r in rows)
    assert len(runs) == 4 + 2  # tracc: 2 sensors x 2 motions; bsa: 2 sensors x motion 4
    assert all(r["verified"] == "True" for r in rows)
    assert any('"motion": "8"' in p for _, p in runs)
    summary = (tmp_path / "summary.md").read_text()
    assert "| tracc motion=8 sensor=disc:2 | sense | disc:2 |" in summary  # the run's sensor
    code, _text, err = cli(capsys, "bench", "gen:open:size=8", "--planners", "bsa",
                          "--motion", "8", "--out", str(tmp_path / "b"))  # fmt: skip
    assert code == 2 and "no planner of the bench runs with motion 8" in err


def test_warmup_with_a_sensor_runs_the_footprint_variant(capsys, monkeypatch):
    """`gridcover warmup --sensor SPEC` runs each planner with the cross and with SPEC (the
    footprint variant is another compiled signature, which the cross's run does not load)."""
    import gridcover.api as api

    calls: list[tuple[str, object]] = []
    real = api.cover

    def spy(grid, *a, **kw):
        calls.append((kw.get("planner"), kw.get("sensor")))
        return real(grid, *a, **kw)

    monkeypatch.setattr(api, "cover", spy)
    code, text, err = cli(capsys, "warmup", "--planners", "tracc-plus", "--sensor", "square")
    assert code == 0 and "tracc-plus" in text, err
    assert calls == [("tracc-plus", None), ("tracc-plus", "square")]
    calls.clear()
    code, text, err = cli(capsys, "warmup", "--planners", "tracc")
    assert code == 0 and calls == [("tracc", None)]
    code, _text, err = cli(capsys, "warmup", "--planners", "tracc", "--sensor", "ring:2")
    assert code == 2 and "expected cross" in err
