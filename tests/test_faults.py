"""The simulator's sensor fault model: cover(..., faults="miss=P, flip=P, seed=S")."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gridcover
from gridcover.errors import InvalidParameterError
from gridcover.faults import COUNTERS, FaultModel, parse_faults, run_faulty
from gridcover.generate import random_field
from gridcover.grid import OBSTACLE, OUTSIDE
from gridcover.verify import fault_cost, verify

SETTINGS = settings(
    max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)
PLANNERS = st.sampled_from(["tracc", "bsa", "boustrophedon"])
SENSORS = st.sampled_from(["cross", "square"])


def _field(seed: int) -> gridcover.Grid:
    return random_field(9, 11, seed=seed)


@pytest.mark.parametrize(
    ("spec", "want"),
    [
        ("", FaultModel()),
        ("miss=0.05, flip=0.01, seed=7", FaultModel(0.05, 0.01, 7)),
        (" seed = 3 ,flip=1", FaultModel(0.0, 1.0, 3)),
        ("miss=0", FaultModel()),
    ],
)
def test_parse_good(spec: str, want: FaultModel) -> None:
    assert parse_faults(spec) == want


@pytest.mark.parametrize(
    "spec",
    ["miss=1", "miss=2", "flip=-0.1", "flip=1.5", "miss=nan", "seed=x", "seed=1.5", "foo=1",
     "miss=0.1, miss=0.2", "miss", "miss=0.1;flip=0.2", 3],
)  # fmt: skip
def test_parse_bad_is_one_line(spec: object) -> None:
    with pytest.raises(InvalidParameterError) as e:
        parse_faults(spec)  # type: ignore[arg-type]
    msg = str(e.value)
    assert "\n" not in msg and "miss=P, flip=P, seed=S" in msg


def test_cover_bad_spec_and_unsupported_options() -> None:
    g = _field(0)
    with pytest.raises(InvalidParameterError, match="miss=P, flip=P, seed=S"):
        gridcover.cover(g, faults="miss=5")
    for kw in ({"end": (0, 0)}, {"robot_radius": 0.6}):
        with pytest.raises(InvalidParameterError, match=r"faults= runs without .*a mission has"):
            gridcover.cover(g, planner="tracc", faults="miss=0.1", **kw)


@pytest.mark.parametrize("planner", ["tracc", "tracc-plus"])
def test_faults_with_diagonal_motion(planner: str) -> None:
    g = _field(4)
    clean = gridcover.cover(g, planner=planner, motion=8)
    assert np.array_equal(
        gridcover.cover(g, planner=planner, motion=8, faults="miss=0, flip=0").path, clean.path
    )  # a perfect sensor: the mission makes cover()'s diagonal path
    r = gridcover.cover(g, planner=planner, motion=8, faults="miss=0.2, flip=0.05, seed=3")
    assert r.motion == 8 and verify(g, r).ok


def test_faults_with_a_move_budget() -> None:
    g = _field(5)
    spec = "miss=0.2, flip=0.02, seed=4"
    full = gridcover.cover(g, planner="tracc", faults=spec)
    n = full.metrics["moves"] // 2
    cut = gridcover.cover(g, planner="tracc", faults=spec, budget=n)
    assert cut.status == "budget_exhausted" and cut.metrics["moves"] == n
    assert np.array_equal(cut.path, full.path[: n + 1])  # the same run, stopped
    assert verify(g, cut).ok


def test_progress_is_accepted_and_outside_cells_never_asked() -> None:
    cells = np.array(_field(2).cells)
    cells[:, -2:] = OUTSIDE
    g = gridcover.Grid(cells)
    calls: list[object] = []
    r, fs = run_faulty(g, g.default_start(), "tracc", {}, None, "miss=0.3, flip=0.1, seed=5")
    assert not any(c[1] >= cells.shape[1] - 2 for c in fs.first_read)
    assert verify(g, r).ok
    again = gridcover.cover(
        g, faults="miss=0.3, flip=0.1, seed=5", progress=lambda *a: calls.append(a)
    )
    assert np.array_equal(again.path, r.path)
    assert calls == []  # a mission runs step by step: no progress reports


def test_faults_none_is_todays_cover(monkeypatch: pytest.MonkeyPatch) -> None:
    """faults=None never touches the fault model or a Mission: the plain simulation."""
    import gridcover.faults as F

    g = _field(1)
    before = gridcover.cover(g, planner="bsa")

    def boom(*a: object, **k: object) -> None:
        raise AssertionError("the fault model ran")

    monkeypatch.setattr(F, "run_faulty", boom)
    monkeypatch.setattr(F, "Mission", boom)
    after = gridcover.cover(g, planner="bsa", faults=None)
    assert np.array_equal(before.path, after.path)
    assert np.array_equal(before.step_kinds, after.step_kinds)
    assert before.status == after.status and before.stats == after.stats
    m1 = {k: v for k, v in before.metrics.items() if k != "seconds"}
    m2 = {k: v for k, v in after.metrics.items() if k != "seconds"}
    assert m1 == m2
    assert not any(k.startswith("faults") for k in after.stats)


def _add_up(stats: dict[str, object]) -> None:
    s = {k: int(stats[k]) for k in COUNTERS}  # type: ignore[call-overload]
    assert s["faults_asked"] == s["faults_missed"] + s["faults_delivered"]
    assert s["faults_flipped"] == s["faults_flipped_free"] + s["faults_false_obstacles"]
    assert s["faults_flipped_free"] == (
        s["faults_reread"] + s["faults_failed_moves"] + s["faults_uncorrected"]
    )
    assert int(stats.get("failed_moves", 0)) == s["faults_failed_moves"]  # type: ignore[call-overload]
    assert int(stats.get("contradictions", 0)) <= s["faults_reread"]  # type: ignore[call-overload]


@SETTINGS
@given(
    field=st.integers(0, 50),
    seed=st.integers(0, 2**31),
    miss=st.floats(0.0, 0.9),
    planner=PLANNERS,
    sensor=SENSORS,
)
def test_misses_only(field: int, seed: int, miss: float, planner: str, sensor: str) -> None:
    """Missed readings are asked again: the run is the fault-free one, complete and legal,
    and never enters a cell before it was read."""
    g = _field(field)
    clean = gridcover.cover(g, planner=planner, sensor=sensor)
    r, fs = run_faulty(g, g.default_start(), planner, {}, sensor, f"miss={miss!r}, seed={seed}")
    v = verify(g, r, require_complete=True)
    assert v.ok, str(v)
    assert r.status == "complete" == clean.status
    assert np.array_equal(r.path, clean.path)
    # stop k is made standing on path[k - 1]; the move to path[j] is decided at stop j
    for j, cell in enumerate(map(tuple, r.path.tolist())):
        if j:
            assert fs.first_read[cell] <= j, (cell, j)
    assert r.stats["faults_missed"] + r.stats["faults_delivered"] == r.stats["faults_asked"]
    assert r.stats["faults_flipped"] == 0
    cost = fault_cost(g, r, clean)
    assert cost.extra_moves == 0 and cost.extra_unsensed == 0 and cost.verdict.ok


@SETTINGS
@given(
    field=st.integers(0, 50),
    seed=st.integers(0, 2**31),
    miss=st.floats(0.0, 0.3),
    flip=st.floats(0.0, 0.2),
    planner=PLANNERS,
    sensor=SENSORS,
)
def test_flips(field: int, seed: int, miss: float, flip: float, planner: str, sensor: str) -> None:
    """With flips the run is legal (never on a true obstacle), the counters add up, and a
    seed gives the same run."""
    g = _field(field)
    spec = f"miss={miss!r}, flip={flip!r}, seed={seed}"
    r, fs = run_faulty(g, g.default_start(), planner, {}, sensor, spec)
    assert not (g.cells[r.path[:, 0], r.path[:, 1]] == OBSTACLE).any()
    v = verify(g, r)
    assert v.ok, str(v)
    _add_up(r.stats)
    for j, cell in enumerate(map(tuple, r.path.tolist())):
        if j:
            assert cell in fs.first_read
    again = gridcover.cover(g, planner=planner, sensor=sensor, faults=spec)
    assert np.array_equal(r.path, again.path)
    assert r.stats == again.stats and r.status == again.status
    clean = gridcover.cover(g, planner=planner, sensor=sensor)
    cost = fault_cost(g, r, clean)
    assert cost.extra_moves == v.moves - verify(g, clean).moves
    assert cost.extra_unsensed == r.unsensed.shape[0] - clean.unsensed.shape[0]


def test_both_corrections_happen() -> None:
    """Over a few seeded runs, obstacles read as free are caught both ways — re-read beside
    the robot again, and a failed move — and a free cell read as an obstacle costs."""
    totals = dict.fromkeys(COUNTERS, 0)
    extra = 0
    for seed in range(6):
        g = _field(seed)
        r = gridcover.cover(g, planner="tracc", faults=f"miss=0.1, flip=0.1, seed={seed}")
        _add_up(r.stats)
        for k in COUNTERS:
            totals[k] += int(r.stats[k])
        cost = fault_cost(g, r, gridcover.cover(g, planner="tracc"))
        assert cost.verdict.ok
        extra += abs(cost.extra_moves) + cost.extra_unsensed
    assert totals["faults_reread"] > 0
    assert totals["faults_failed_moves"] > 0
    assert totals["faults_false_obstacles"] > 0
    assert extra > 0  # the faults cost something
    assert "faults cost" in str(cost) and "\n" not in str(cost)


def test_run_takes_faults_and_reports_them(capsys, tmp_path):
    from cli_runner import cli

    out = tmp_path / "r.json"
    spec = "miss=0.1, flip=0.05, seed=3"
    code, text, err = cli(capsys, "run", "--scenario", "paper-fig4", "--faults", spec,
                          "--json", str(out))  # fmt: skip
    assert code == 0, err
    g = gridcover.get_scenario("paper-fig4").grid()
    r = gridcover.cover(g, faults=spec)
    line = next(x for x in text.splitlines() if x.startswith("faults ("))
    assert f"{r.stats['faults_asked']} readings asked" in line
    assert f"{r.stats['faults_missed']} missed" in line
    import json

    assert json.loads(out.read_text())["path"] == r.path.tolist()
    code, _text, err = cli(capsys, "run", "--scenario", "paper-fig4", "--faults", "miss=2",
                           "--json", str(tmp_path / "bad.json"))  # fmt: skip
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "bad.json").exists()
