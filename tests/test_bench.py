"""The bench harness: map specs, parallel runs, resume, honest timings, the report.

The timing tests check behaviour — that every planner is warmed before it is timed, that no
timed run compiles or loads compiled code, that ``--repeat`` keeps the median of the clock
readings it took — with spies and a scripted clock, never against the wall clock.
"""

from __future__ import annotations

import ast
import csv
import json
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import gridcover
import gridcover.api
from gridcover import GridcoverError
from gridcover.bench import COLUMNS, bench, expand_maps, pictures, run, write_report
from gridcover.bench.pictures import DATA_DIR, PATHS_DIR, load_paths
from gridcover.bench.report import map_set
from gridcover.cli import main

BENCH_SRC = Path(gridcover.__file__).parent / "bench"
TINY = ["gen:random:size=12:seeds=0-1", "gen:rooms:size=14:seeds=0"]
OPEN8 = ["gen:open:size=8:seeds=0"]


def _read(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_gen_specs_expand():
    specs = expand_maps(["gen:random:density=0.3:size=20x30:seeds=2-4", "gen:maze:size=21"])
    assert [s.id for s in specs][:1] == ["gen:random:density=0.3:size=20x30:seed=2"]
    assert len(specs) == 3 + 5
    for bad, words in [
        ("gen:nope", "unknown generator"),
        ("gen:random:size=x", "integers"),
        ("gen:random:oops", "key=value"),
        ("/no/such/dir", "no such map"),
    ]:
        with pytest.raises(GridcoverError, match=words):
            expand_maps([bad])


def test_bench_runs_in_parallel_and_resumes(tmp_path):
    out = tmp_path / "b"
    maps = ["gen:random:size=24:seeds=0-2", "gen:rooms:size=30:seeds=0"]
    calls = []
    path = bench(
        maps,
        ["tracc", "boustrophedon"],
        out,
        starts=2,
        params={"sweep": ["nearest", "list"]},
        jobs=2,
        progress=lambda d, t: calls.append((d, t)),
    )
    rows = _read(path)
    # 4 maps x 2 starts x (tracc x 2 sweeps + boustrophedon x 1)
    assert len(rows) == 4 * 2 * 3
    assert list(rows[0]) == COLUMNS and rows[0]["schema"] == "gridcover.bench/2"
    assert all(r["verified"] == "True" for r in rows)
    assert all(float(r["wall_seconds"]) >= 0 and r["repeats"] == "1" for r in rows)
    assert calls[-1] == (24, 24)
    summary = (out / "summary.md").read_text()
    assert "| gen:random | tracc sweep=list |" in summary  # one row per parameter set
    assert "| gen:random | tracc sweep=nearest |" in summary
    assert "| gen:rooms | boustrophedon |" in summary
    for png in ("moves_vs_bound.png", "coverage.png", "turns.png", "time.png"):
        assert (out / png).stat().st_size > 1000
    # every map's first start is pictured: its runs' paths saved, one picture per map
    saved = load_paths(out / DATA_DIR)
    assert {(p.map, f"{p.start[0]},{p.start[1]}") for p in saved} == _firsts(maps)
    assert len(saved) == 4 * 3 and len(list((out / PATHS_DIR).glob("*.png"))) == 4
    # a rerun finds nothing to do; a wider one adds only the new runs
    bench(maps, ["tracc", "boustrophedon"], out, starts=2, params={"sweep": ["nearest", "list"]})
    bench(
        [*maps, "gen:maze:size=21:seeds=0"], ["tracc"], out, starts=2, params={"sweep": ["nearest"]}
    )
    assert len(_read(path)) == 24 + 2
    assert len(load_paths(out / DATA_DIR)) == 12 + 1
    assert len(list((out / PATHS_DIR).glob("*.png"))) == 5
    summary = (out / "summary.md").read_text()
    assert (
        "No saved path in a picture for gen:maze:size=21x21:seed=0: boustrophedon, "
        "tracc sweep=list." in summary
    )


def _firsts(maps: list[str]) -> set[tuple[str, str]]:
    """Each map's first start, the one its picture shows: its default start."""
    from gridcover.bench.maps import load_spec, starts_for

    out = set()
    for spec in expand_maps(maps):
        r, c = starts_for(load_spec(spec), 1, spec.id)[0]
        out.add((spec.id, f"{r},{c}"))
    return out


def test_bench_cli_errors(capsys, tmp_path):
    with pytest.raises(SystemExit) as e:
        main(["bench", "gen:random:size=10", "--planners", "tracc,nope", "--out", str(tmp_path)])
    assert e.value.code == 2 and "unknown planner 'nope'" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["bench", *OPEN8, "--repeat", "0", "--out", str(tmp_path)])
    assert e.value.code == 2 and "--repeat" in capsys.readouterr().err


def test_reproduce_writes_the_claims(tmp_path):
    from gridcover.reproduce import reproduce

    text = reproduce(tmp_path / "r.md").read_text()
    assert "| redundancy rate Rr | 45.45 % | 45.45 % |" in text
    assert "boustrophedon 120 moves ÷ TRACC 70 = 1.71×" in text
    assert "| TRACC (this paper) | 100 % | `tracc` | cross | 100.00% (100.00%) |" in text


def test_reproduce_puts_tracc_plus_beside_the_papers_tracc(tmp_path):
    from gridcover.reproduce import _plus_rows

    rows = [r for r in _plus_rows() if r.startswith("| `paper-fig2` |")]
    assert len(rows) == 1
    # the paper's Fig. 2 flow path is 70 moves; both runs verified, so a ratio is given
    cells = [c.strip() for c in rows[0].strip("|").split("|")]
    assert cells[2] == "70" and int(cells[3]) < 70 and cells[4].endswith("×")


# --- honest timings -------------------------------------------------------------------


def test_each_planner_is_warmed_before_its_first_timed_run(tmp_path, monkeypatch):
    """In the process that times them (jobs=1: this one), every planner is warmed up by
    ``gridcover.api.warmup`` — and run with each parameter set on a small field — before
    the first run that is timed; removing the warm-up fails this."""
    monkeypatch.setattr(run, "_WARMED", set())
    log: list[tuple[Any, ...]] = []
    real_warmup, real_cover = gridcover.api.warmup, gridcover.cover

    def warmup(planners: list[str] | None = None, progress: Any = None) -> dict[str, float]:
        log.append(("warmup", tuple(planners or ())))
        return real_warmup(planners, progress)

    def cover(grid: Any, start: Any = None, planner: str = "tracc", **kw: Any) -> Any:
        log.append(("cover", planner, json.dumps(kw, sort_keys=True), grid.shape))
        return real_cover(grid, start=start, planner=planner, **kw)

    monkeypatch.setattr(gridcover.api, "warmup", warmup)
    monkeypatch.setattr(gridcover, "cover", cover)
    bench(TINY, ["tracc", "bsa"], tmp_path, params={"sweep": ["nearest", "list"]}, jobs=1)
    assert [e for e in log if e[0] == "warmup"] == [("warmup", ("tracc",)), ("warmup", ("bsa",))]
    for planner, params in [("tracc", '{"sweep": "nearest"}'), ("tracc", '{"sweep": "list"}'),
                            ("bsa", "{}")]:  # fmt: skip
        warmed = log.index(("warmup", (planner,)))
        runs = [k for k, e in enumerate(log) if e[:3] == ("cover", planner, params)]
        assert runs and warmed < runs[0], (planner, params)
        if params != "{}":  # the parameter set's own untimed run on a 24x24 field
            assert log[runs[0]][3] == (24, 24) and log[runs[1]][3] != (24, 24)
    timed = [e for e in log if e[0] == "cover" and e[3] != (24, 24)]
    assert len(timed) == len(_read(tmp_path / "results.csv")) == 3 * 3


_PROBE = """
import json, sys
from numba.core import caching, event

counts = {"inside": 0, "outside": 0}
timing = [False]

class Compiles(event.Listener):
    def on_start(self, ev):
        counts["inside" if timing[0] else "outside"] += 1
    def on_end(self, ev):
        pass

event.register("numba:compile", Compiles())
load = caching.Cache.load_overload

def counted_load(self, *a, **k):
    got = load(self, *a, **k)
    if got is not None:
        counts["inside" if timing[0] else "outside"] += 1
    return got

caching.Cache.load_overload = counted_load

import gridcover
from gridcover.bench import run

cover = gridcover.cover

def timed_cover(*a, **k):
    timing[0] = True
    try:
        return cover(*a, **k)
    finally:
        timing[0] = False

gridcover.cover = timed_cover  # with no parameter sets, the runner's timed calls only
if sys.argv[2] == "unwarmed":
    run._warm = lambda planner, params: None
run.bench(["gen:rooms:size=20:seeds=0"], ["bsa", "tracc-plus"], sys.argv[1], jobs=1)
print(json.dumps({**counts, **run.STATS}))
"""


@pytest.mark.parametrize("mode", ["warmed", "unwarmed"])
def test_no_timed_run_compiles_or_loads_compiled_code(tmp_path, mode):
    """A fresh process counts numba's compilations and disk-cache loads: with the runner's
    warm-up none falls inside a timed ``cover()``; without it (the control) some do."""
    p = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(_PROBE), str(tmp_path / "b"), mode],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr
    counts = json.loads(p.stdout.strip().splitlines()[-1])
    if mode == "warmed":
        assert counts["inside"] == 0 and counts["outside"] > 0, counts
        assert counts["warmed"] == 2 and counts["timed"] == 2 and counts["discarded"] == 0
    else:
        assert counts["inside"] > 0, counts


class _Clock:
    """A scripted clock: each timed call reads a start and an end, ``durations`` apart."""

    def __init__(self, cpu: list[float], wall: list[float]) -> None:
        self._cpu = iter(self._marks(cpu))
        self._wall = iter(self._marks(wall))

    @staticmethod
    def _marks(durations: list[float]) -> list[float]:
        out: list[float] = []
        t = 100.0
        for d in durations:
            out += [t, t + d]
            t += d + 1
        return out

    def thread_time(self) -> float:
        return next(self._cpu)

    def perf_counter(self) -> float:
        return next(self._wall)


def test_repeat_keeps_the_median_cpu_and_wall_seconds(tmp_path, monkeypatch):
    bench(OPEN8, ["bsa"], tmp_path / "warm", jobs=1)  # warm bsa up in this process first
    monkeypatch.setattr(run, "time", _Clock([0.009, 0.001, 0.002], [0.09, 0.01, 0.02]))
    before = dict(run.STATS)
    path = bench(OPEN8, ["bsa"], tmp_path / "b", jobs=1, repeat=3)
    [row] = _read(path)
    assert row["repeats"] == "3"
    assert float(row["cpu_seconds"]) == pytest.approx(0.002, abs=1e-6)  # not the mean, 0.004
    assert float(row["wall_seconds"]) == pytest.approx(0.02, abs=1e-6)
    assert run.STATS["timed"] - before["timed"] == 3
    assert "each run timed 3 times (the median kept)" in (tmp_path / "b" / "summary.md").read_text()


def test_a_repeat_during_which_numba_compiled_is_timed_again(tmp_path, monkeypatch):
    from numba.core import event

    real = gridcover.cover
    calls: list[int] = []

    def cover(*a: Any, **k: Any) -> Any:
        calls.append(1)
        if len(calls) == 1:  # as if this run compiled something
            with event.trigger_event("numba:compile", data={"dispatcher": None}):
                pass
        return real(*a, **k)

    bench(OPEN8, ["bsa"], tmp_path / "warm", jobs=1)
    monkeypatch.setattr(gridcover, "cover", cover)
    before = dict(run.STATS)
    bench(OPEN8, ["bsa"], tmp_path / "b", jobs=1, repeat=2)
    assert len(calls) == 3
    assert run.STATS["discarded"] - before["discarded"] == 1
    assert run.STATS["timed"] - before["timed"] == 2


def test_repeats_that_disagree_are_an_error(tmp_path, monkeypatch):
    real = gridcover.cover
    calls: list[int] = []

    def cover(grid: Any, start: Any = None, planner: str = "tracc", **k: Any) -> Any:
        calls.append(1)
        return real(grid, start=start if len(calls) == 1 else (4, 4), planner=planner, **k)

    monkeypatch.setattr(gridcover, "cover", cover)
    with pytest.raises(GridcoverError, match=r"repeats of one run differ.*not deterministic"):
        bench(OPEN8, ["bsa"], tmp_path, jobs=1, repeat=2)


def _old_csv(path: Path) -> None:
    """A results.csv as gridcover.bench/1 wrote it: no wall_seconds, no repeats."""
    old = [c for c in COLUMNS if c not in ("wall_seconds", "repeats")]
    with open(path, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=old)
        wr.writeheader()
        row = dict.fromkeys(old, "0")
        row.update(
            schema="gridcover.bench/1", map="a.map", family="x", planner="bsa", params="{}",
            start="0,0", moves=300, coverage=1.0, visit_coverage=1.0, verified="True",
            status="complete", cpu_seconds=4.5, bound_sense=100, bound_visit=300,
        )  # fmt: skip
        wr.writerow(row)


def test_an_older_results_csv_is_refused_with_one_line_and_still_reported(tmp_path, capsys):
    csv_path = tmp_path / "results.csv"
    _old_csv(csv_path)
    before = csv_path.read_bytes()
    with pytest.raises(SystemExit) as e:
        main(["bench", *OPEN8, "--planners", "bsa", "--out", str(tmp_path), "--jobs", "1"])
    err = capsys.readouterr().err
    errors = [line for line in err.splitlines() if line.startswith("gridcover: error: ")]
    assert e.value.code == 2 and len(errors) == 1 and "Traceback" not in err
    assert "gridcover.bench/1" in errors[0] and "may include compiling" in errors[0]
    assert "delete it" in errors[0]
    assert csv_path.read_bytes() == before  # nothing appended to it
    write_report(csv_path, tmp_path)  # the report still reads it, and says what it lacks
    summary = (tmp_path / "summary.md").read_text()
    assert "Rows of schema `gridcover.bench/1` have no wall time" in summary
    assert "| bsa | visit | cross | 1 | 1/1 |" in summary and "| 4500 | 4500 | — | 4.5 |" in summary


# --- the report -------------------------------------------------------------------------


def _summary(tmp_path: Path, runs: list[dict[str, Any]]) -> str:
    """summary.md from results.csv rows: each run's fields over complete defaults."""
    path = tmp_path / "results.csv"
    with open(path, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=COLUMNS)
        wr.writeheader()
        for run_ in runs:
            row = dict.fromkeys(COLUMNS, "0")
            row.update(
                schema="gridcover.bench/2", family="x", params="{}", start="0,0",
                verified="True", status="complete", bound_sense=100, bound_visit=300,
                repeats=1, wall_seconds=0.0, coverage=1.0, visit_coverage=1.0, turns=10,
            )  # fmt: skip
            row.update(run_)
            wr.writerow(row)
    write_report(path, tmp_path)
    return (tmp_path / "summary.md").read_text()


def _run(m: str, pl: str, moves: int, cov: float, cpu: float, **kw: Any) -> dict[str, Any]:
    return {"map": m, "planner": pl, "moves": moves, "coverage": cov, "visit_coverage": cov,
            "cpu_seconds": cpu, **kw}  # fmt: skip


def test_the_which_planner_table_counts_wins_against_complete_runs_only(tmp_path):
    text = _summary(
        tmp_path,
        [
            _run("a.map", "bsa", 300, 1.0, 0.5),
            _run("a.map", "tracc", 240, 1.0, 2.0),
            _run("a.map", "spiral-stc", 50, 0.4, 0.1),  # fewer moves, but incomplete
            _run("b.map", "bsa", 20_000, 1.0, 0.01),
            _run("b.map", "tracc", 22_000, 1.0, 0.044),
            _run("c.map", "bsa", 0, 1.0, 0.0),  # the start alone senses everything
            _run("c.map", "tracc", 0, 1.0, 0.0),
        ],
    )
    assert "## Which planner" in text and "Over the 3 maps" in text
    assert (
        "| tracc | 3/3 | 2.40 | 2/3 | 1.10 (b.map) | 2.00 s (a.map) | 681 | 44.0 | 2.00 |" in text
    )
    assert "| bsa | 3/3 | 3.00 | 2/3 | 1.25 (a.map) | 0.50 s (a.map) | 170 | 10.0 | 0.50 |" in text
    assert "| spiral-stc | 0/1 | nan | 0/1 | nan (-) |" in text


def test_the_per_map_table_puts_the_best_complete_run_in_bold(tmp_path):
    text = _summary(
        tmp_path,
        [
            _run("a.map", "bsa", 300, 1.0, 0.5, turns=30),
            _run("a.map", "tracc", 240, 1.0, 2.0, turns=40, visit_coverage=0.55),
            _run("a.map", "spiral-stc", 50, 0.4, 0.1, turns=5),  # fewest, but incomplete
            _run("b.map", "bsa", 900, 1.0, 0.003, turns=7),
        ],
    )
    assert "## Per map" in text and "## Over starts" not in text  # one start a map
    assert "| map | bsa | spiral-stc | tracc |" in text
    assert (
        "| x/a | 300 ×3.00 · 100/100 % · **30** t · **500** ms "
        "| 50 ×0.50 · 40/40 % · 5 t · 100 ms "
        "| **240** ×2.40 · 100/55 % · 40 t · 2000 ms |"
    ) in text
    assert "| x/b | **900** ×9.00 · 100/100 % · **7** t · **3.00** ms | — | — |" in text


def test_starts_are_reported_by_median_and_interquartile_range(tmp_path):
    text = _summary(
        tmp_path,
        [
            _run("a.map", "bsa", moves, 1.0, cpu, start=start)
            for moves, cpu, start in [(100, 0.001, "0,0"), (200, 0.002, "0,1"), (300, 0.003, "0,2")]
        ],
    )
    assert "## Over starts" in text and "\n3 starts a map (" in text
    [row] = [line for line in text.splitlines() if line.startswith("| bsa | 3 |")]
    assert row.startswith("| bsa | 3 | 2.00 (1.50–2.50) | 100.0% (100.0%–100.0%) |")
    assert row.endswith("| 2.00 (1.50–2.50) | 50.0% |")  # CPU ms; moves' IQR ÷ median
    assert "| x/a | **200** ×2.00 · 100/100 % ·" in text  # the per-map cell: medians
    assert "each the median over the map's starts" in text


def test_the_map_set_is_named_by_its_collections():
    ros = [("../m/ros/aws/map.yaml", "aws"), ("../m/ros/nav2/depot.yaml", "nav2")]
    assert map_set([("../m/movingai/dao/arena.map", "dao"), *ros]) == "movingai/dao, ros"
    assert map_set(ros[:1]) == "ros/aws"
    gen = [("gen:random:size=12x12:seed=0", "gen:random"), ("gen:maze:size=9x9:seed=1", "gen:maze")]
    assert map_set(gen) == "gen:maze, gen:random"


@pytest.fixture
def saved_figures(monkeypatch: pytest.MonkeyPatch) -> dict[str, dict[str, Any]]:
    """What each figure the report saves shows: titles, and the marker lines of its axes."""
    from matplotlib.figure import Figure

    from gridcover.bench import report

    seen: dict[str, dict[str, Any]] = {}

    def record(fig: Figure, name: str) -> None:
        axes = [ax for ax in fig.axes if ax.get_visible()]
        seen[name] = {
            "suptitle": fig.get_suptitle(),
            "titles": [ax.get_title() for ax in axes],
            "markers": [
                {
                    (ln.get_marker(), float(ln.get_ydata()[0]), float(ln.get_xdata()[0]))
                    for ln in ax.get_lines()
                    if ln.get_marker() in ("o", "s") and len(ln.get_xdata()) == 1
                }
                for ax in axes
            ],
        }

    real_savefig, real_save_png = Figure.savefig, report._save_png

    def savefig(self: Figure, fname: Any, *a: Any, **k: Any) -> None:
        if isinstance(fname, (str, Path)):
            record(self, Path(fname).name)
        real_savefig(self, fname, *a, **k)

    def save_png(fig: Figure, dest: Path, dpi: int) -> None:
        record(fig, dest.name)
        real_save_png(fig, dest, dpi)

    monkeypatch.setattr(Figure, "savefig", savefig)
    monkeypatch.setattr(report, "_save_png", save_png)
    return seen


def test_plots_are_titled_by_the_map_set(tmp_path, saved_figures):
    _summary(
        tmp_path,
        [
            _run("../m/movingai/dao/arena.map", "bsa", 300, 1.0, 0.5, family="dao"),
            _run("../m/ros/aws/map.yaml", "bsa", 200, 1.0, 0.5, family="aws"),
            _run("../m/ros/nav2/depot.yaml", "bsa", 100, 1.0, 0.5, family="nav2"),
        ],
    )
    assert (tmp_path / "summary.md").read_text().startswith("# Bench summary: movingai/dao, ros")
    for png in ("moves_vs_bound.png", "coverage.png", "turns.png", "time.png"):
        [title] = saved_figures[png]["titles"]
        assert "movingai/dao, ros — 3 maps, 3 runs" in title, title


def test_one_picture_per_map_with_every_planner_its_start_and_its_end(tmp_path, saved_figures):
    out = tmp_path / "b"
    bench(TINY, ["tracc", "boustrophedon"], out, starts=2, jobs=1)
    saved = load_paths(out / DATA_DIR)
    names = pictures.picture_names([(s.id, s.family) for s in expand_maps(TINY)])
    assert sorted(f.name for f in (out / PATHS_DIR).glob("*.png")) == sorted(names.values())
    for map_id, png in names.items():
        mine = sorted((p for p in saved if p.map == map_id), key=lambda p: p.label)
        assert [p.label for p in mine] == ["boustrophedon", "tracc"]
        fig = saved_figures[png]
        assert (
            map_id in fig["suptitle"]
            and f"({mine[0].start[0]},{mine[0].start[1]})" in (fig["suptitle"])
        )
        assert [t.split(":")[0] for t in fig["titles"]] == ["boustrophedon", "tracc"]
        for p, markers, title in zip(mine, fig["markers"], fig["titles"], strict=True):
            assert markers == {("o", *map(float, p.start)), ("s", *map(float, p.end))}
            assert f"{p.moves} moves" in title and "sensed" in title and "visited" in title
    summary = (out / "summary.md").read_text()
    for map_id, png in names.items():
        assert f"| [{map_id}]({PATHS_DIR}/{png}) |" in summary  # the per-map table links it


def _tiny_bench(out: Path, **kw: Any) -> Path:
    return bench(TINY, ["tracc", "boustrophedon"], out, starts=2, jobs=1, **kw)


def _no_planners(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*a: object, **k: object) -> None:
        raise AssertionError("a planner was run")

    monkeypatch.setattr(gridcover.api, "cover", refuse)
    monkeypatch.setattr(gridcover, "cover", refuse)


def test_report_is_drawn_from_files_alone(tmp_path, monkeypatch):
    out = tmp_path / "b"
    csv_path = _tiny_bench(out)
    _no_planners(monkeypatch)
    again = tmp_path / "again"
    again.mkdir()
    write_report(csv_path, again)  # reads out/results.csv and out/paths/data/
    assert (again / "summary.md").read_text() == (out / "summary.md").read_text()
    pngs = sorted(f.name for f in (out / PATHS_DIR).glob("*.png"))
    assert len(pngs) == 3
    for png in pngs:
        assert (again / PATHS_DIR / png).read_bytes() == (out / PATHS_DIR / png).read_bytes()
    for png in ("moves_vs_bound.png", "coverage.png", "turns.png", "time.png"):
        assert (again / png).stat().st_size > 1000


def test_report_without_path_files_draws_no_pictures(tmp_path, monkeypatch):
    out = tmp_path / "b"
    csv_path = _tiny_bench(out)
    for f in (out / DATA_DIR).iterdir():
        f.unlink()
    _no_planners(monkeypatch)
    again = tmp_path / "again"
    again.mkdir()
    write_report(csv_path, again)
    summary = (again / "summary.md").read_text()
    assert "## Per map family" in summary
    assert "No saved paths (so no picture) for 3 maps: gen:random:size=12x12:seed=0," in summary
    assert not (again / PATHS_DIR).exists()
    assert (again / "coverage.png").stat().st_size > 1000


def test_resumed_bench_keeps_the_saved_paths(tmp_path, monkeypatch):
    out = tmp_path / "b"
    _tiny_bench(out)
    files = {f.name: f.read_bytes() for f in (out / DATA_DIR).iterdir()}
    assert len(files) == 3 * 2  # the maps' first starts only: three maps, two planners
    for f in (out / PATHS_DIR).glob("*.png"):
        f.unlink()
    _no_planners(monkeypatch)  # everything is done: a rerun runs no planner
    calls: list[tuple[int, int]] = []
    _tiny_bench(out, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(0, 0)]
    assert {f.name: f.read_bytes() for f in (out / DATA_DIR).iterdir()} == files
    assert len(list((out / PATHS_DIR).glob("*.png"))) == 3


def test_resumed_bench_saves_missing_paths_of_finished_runs(tmp_path):
    """A folder whose runs are finished but have no path file (one made by an older bench,
    or with them deleted) gets them back on a rerun; its rows stay as they were."""
    out = tmp_path / "b"
    csv_path = _tiny_bench(out)
    before = {p.key: p for p in load_paths(out / DATA_DIR)}
    rows = csv_path.read_text()
    for f in (out / DATA_DIR).iterdir():
        f.unlink()
    _tiny_bench(out)
    after = {p.key: p for p in load_paths(out / DATA_DIR)}
    assert after.keys() == before.keys()
    for k, p in after.items():
        assert np.array_equal(p.path, before[k].path) and p.moves == before[k].moves
    assert csv_path.read_text() == rows
    assert len(list((out / PATHS_DIR).glob("*.png"))) == 3


def test_saved_path_files_match_the_rows(tmp_path):
    out = tmp_path / "b"
    csv_path = _tiny_bench(out)
    rows = {(r["map"], r["planner"], r["params"], r["start"]): r for r in _read(csv_path)}
    saved = load_paths(out / DATA_DIR)
    assert saved
    for p in saved:
        row = rows[p.key]
        assert p.moves == int(row["moves"]) and f"{p.coverage:.6f}" == row["coverage"]
        assert f"{p.visit_coverage:.6f}" == row["visit_coverage"]
        assert p.path.dtype == np.int32 and p.path.shape == (p.moves + 1, 2)  # kept whole
        assert tuple(p.path[0]) == p.start and tuple(p.path[-1]) == p.end
        assert p.scale == 1 and p.free.size == int(row["cells"]) and p.order.size == 0
        assert int((p.free == 255).sum()) == int(row["free"])
        assert p.family == row["family"]


def test_a_long_path_is_saved_as_the_order_it_reached_each_block(tmp_path, monkeypatch):
    monkeypatch.setattr(pictures, "LINE_MAX_MOVES", 10)
    monkeypatch.setattr(pictures, "PICTURE_CELLS", 5)  # 14 cells a side: blocks of 3x3
    out = tmp_path / "b"
    bench(["gen:rooms:size=14:seeds=0"], ["boustrophedon"], out, jobs=1)
    [p] = load_paths(out / DATA_DIR)
    from gridcover.bench.maps import load_spec

    full = gridcover.cover(
        load_spec(expand_maps(["gen:rooms:size=14:seeds=0"])[0]),
        start=p.start,
        planner="boustrophedon",
    ).path
    assert p.scale == 3 and p.free.shape == (5, 5) == p.order.shape and len(p.path) == 0
    assert p.end == tuple(full[-1])
    blocks = full // 3
    first = {}
    for k, (r, c) in enumerate(blocks.tolist()):
        first.setdefault((r, c), k)
    for r in range(5):
        for c in range(5):
            want = 255 if (r, c) not in first else (254 * first[(r, c)]) // (len(full) - 1)
            assert p.order[r, c] == want, (r, c)
    assert p.order[p.start[0] // 3, p.start[1] // 3] == 0


def test_bench_cli_all_planners(tmp_path):
    from gridcover.planners import planner_names

    main(["bench", *OPEN8, "--planners", "all", "--out", str(tmp_path), "--jobs", "1",
          "--repeat", "2"])  # fmt: skip
    rows = _read(tmp_path / "results.csv")
    assert sorted(r["planner"] for r in rows) == sorted(planner_names())
    assert {r["repeats"] for r in rows} == {"2"}
    summary = (tmp_path / "summary.md").read_text()
    assert (
        "## Over all maps" in summary
        and "| spiral-stc | visit | cross (probes mega-cells) | 1 | 1/1 |" in summary
    )


def _imported(path: Path) -> set[str]:
    """Every module a source file imports (``from a import b`` gives ``a`` and ``a.b``)."""
    package = "gridcover.bench"
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = package.rsplit(".", node.level - 1)[0] if node.level else ""
            mod = ".".join(x for x in (base, node.module or "") if x)
            out |= {mod} | {f"{mod}.{a.name}" for a in node.names}
    return out


def test_the_report_imports_no_runner_and_no_planner():
    imported = _imported(BENCH_SRC / "report.py")
    forbidden = {"gridcover", "gridcover.api", "gridcover.sim", "gridcover.bench.run"}
    assert not imported & forbidden, imported & forbidden
    planner_modules = [m for m in imported if m.startswith("gridcover.planners.")]
    assert planner_modules == ["gridcover.planners.PLANNERS"], planner_modules  # the registry
    assert "gridcover.bench.pictures" in imported


def test_the_bench_package_has_no_import_circle():
    names = [f.stem for f in BENCH_SRC.glob("*.py") if f.stem != "__init__"]
    assert sorted(names) == ["maps", "pictures", "report", "run"]
    deps = {
        n: {m for m in names if f"gridcover.bench.{m}" in _imported(BENCH_SRC / f"{n}.py")}
        for n in names
    }
    assert deps["maps"] == set()
    assert deps["pictures"] == set()
    assert "run" not in deps["report"]
    assert not any(m.startswith("gridcover") for m in _imported(BENCH_SRC / "pictures.py"))
    allowed = ("gridcover.errors", "gridcover.grid", "gridcover.io", "gridcover.generate")
    for m in _imported(BENCH_SRC / "maps.py"):
        assert not m.startswith("gridcover") or m.startswith(allowed), m

    def reaches(a: str, b: str, seen: frozenset[str] = frozenset()) -> bool:
        return any(d == b or (d not in seen and reaches(d, b, seen | {d})) for d in deps[a])

    assert not [n for n in names if reaches(n, n)]


def test_a_rerun_says_how_many_runs_it_kept(tmp_path, capsys):
    """A rerun after an upgrade must not pass off old rows as new ones silently."""
    args = ["bench", *OPEN8, "gen:open:size=9:seeds=0", "--planners", "bsa", "--jobs", "1"]
    main([*args[:2], *args[3:], "--out", str(tmp_path)])  # the first map alone
    assert "already in" not in capsys.readouterr().err
    main([*args, "--out", str(tmp_path)])  # both maps: one run kept, one new
    err = capsys.readouterr().err
    assert f"gridcover: 1 of 2 runs are already in {tmp_path / 'results.csv'} and kept" in err
    assert len(_read(tmp_path / "results.csv")) == 2
