"""The bench harness: expansion of map specs, parallel runs, resume, summary and plots."""

from __future__ import annotations

import ast
import csv
from pathlib import Path

import numpy as np
import pytest

import gridcover
import gridcover.api
from gridcover import GridcoverError
from gridcover.bench import COLUMNS, bench, expand_maps, write_report
from gridcover.bench.pictures import PATHS_DIR, load_paths
from gridcover.cli import main

BENCH_SRC = Path(gridcover.__file__).parent / "bench"
TINY = ["gen:random:size=12:seeds=0-1", "gen:rooms:size=14:seeds=0"]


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
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    # 4 maps x 2 starts x (tracc x 2 sweeps + boustrophedon x 1)
    assert len(rows) == 4 * 2 * 3
    assert set(COLUMNS) <= set(rows[0]) and rows[0]["schema"] == "gridcover.bench/1"
    assert all(r["verified"] == "True" for r in rows)
    assert calls[-1] == (24, 24)
    summary = (out / "summary.md").read_text()
    assert "| gen:random | tracc sweep=list |" in summary  # one row per parameter set
    assert "| gen:random | tracc sweep=nearest |" in summary
    assert "| gen:rooms | boustrophedon |" in summary
    for png in ("moves_vs_bound.png", "coverage.png", "turns.png", "paths.png"):
        assert (out / png).stat().st_size > 1000
    # the pictured runs' paths are saved: every parameter set on one map and start
    saved = load_paths(out / PATHS_DIR)
    assert sorted(p.label for p in saved) == [
        "boustrophedon",
        "tracc sweep=list",
        "tracc sweep=nearest",
    ]
    assert len({(p.map, p.start) for p in saved}) == 1
    assert f"`paths.png`: each planner's path on `{saved[0].map}`" in summary
    # a rerun finds nothing to do; a wider one adds only the new runs
    bench(maps, ["tracc", "boustrophedon"], out, starts=2, params={"sweep": ["nearest", "list"]})
    bench(
        [*maps, "gen:maze:size=21:seeds=0"], ["tracc"], out, starts=2, params={"sweep": ["nearest"]}
    )
    with open(path, newline="") as f:
        assert len(list(csv.DictReader(f))) == 24 + 2
    # the maze is smaller, so it is pictured now, for the one planner that ran there; the
    # first map's paths stay
    saved = load_paths(out / PATHS_DIR)
    assert len(saved) == 3 + 1
    summary = (out / "summary.md").read_text()
    assert "path on `gen:maze:size=21x21:seed=0` from (" in summary
    assert "No saved path there for: boustrophedon, tracc sweep=list." in summary


def test_bench_cli_errors(capsys, tmp_path):
    with pytest.raises(SystemExit) as e:
        main(["bench", "gen:random:size=10", "--planners", "tracc,nope", "--out", str(tmp_path)])
    assert e.value.code == 2 and "unknown planner 'nope'" in capsys.readouterr().err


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


def _choice_rows(tmp_path: Path, runs: list[tuple[str, str, int, float, float]]) -> str:
    """summary.md from results.csv rows (map, planner, moves, coverage, cpu s)."""
    path = tmp_path / "results.csv"
    with open(path, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=COLUMNS)
        wr.writeheader()
        for m, pl, moves, cov, cpu in runs:
            row = dict.fromkeys(COLUMNS, "0")
            row.update(
                schema="gridcover.bench/1", map=m, family="x", planner=pl, params="{}",
                start="0,0", moves=moves, coverage=cov, visit_coverage=cov, verified="True",
                status="complete", cpu_seconds=cpu, bound_sense=100, bound_visit=300,
            )  # fmt: skip
            wr.writerow(row)
    write_report(path, tmp_path)
    return (tmp_path / "summary.md").read_text()


def test_the_which_planner_table_counts_wins_against_complete_runs_only(tmp_path):
    text = _choice_rows(
        tmp_path,
        [
            ("a.map", "bsa", 300, 1.0, 0.5),
            ("a.map", "tracc", 240, 1.0, 2.0),
            ("a.map", "spiral-stc", 50, 0.4, 0.1),  # fewer moves, but incomplete
            ("b.map", "bsa", 20_000, 1.0, 0.01),
            ("b.map", "tracc", 22_000, 1.0, 0.044),
            ("c.map", "bsa", 0, 1.0, 0.0),  # the start alone senses everything
            ("c.map", "tracc", 0, 1.0, 0.0),
        ],
    )
    assert "## Which planner" in text and "Over the 3 maps" in text
    assert "| tracc | 3/3 | 2.40 | 2/3 | 1.10 (b.map) | 2.00 s (a.map) | 2.00 |" in text
    assert "| bsa | 3/3 | 3.00 | 2/3 | 1.25 (a.map) | 0.50 s (a.map) | 0.50 |" in text
    assert "| spiral-stc | 0/1 | nan | 0/1 | nan (-) |" in text


def test_bench_cli_all_planners(tmp_path):
    from gridcover.planners import planner_names

    main(
        [
            "bench",
            "gen:open:size=8:seeds=0",
            "--planners",
            "all",
            "--out",
            str(tmp_path),
            "--jobs",
            "1",
        ]
    )
    with open(tmp_path / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert sorted(r["planner"] for r in rows) == sorted(planner_names())
    summary = (tmp_path / "summary.md").read_text()
    assert (
        "## Over all maps" in summary
        and "| spiral-stc | visit | cross (probes mega-cells) | 1 | 1/1 |" in summary
    )


def _tiny_bench(out: Path, **kw) -> Path:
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
    write_report(csv_path, again)  # reads out/results.csv and out/paths/
    assert (again / "summary.md").read_text() == (out / "summary.md").read_text()
    assert (again / "paths.png").read_bytes() == (out / "paths.png").read_bytes()
    for png in ("moves_vs_bound.png", "coverage.png", "turns.png"):
        assert (again / png).stat().st_size > 1000


def test_report_without_path_files_skips_paths_png(tmp_path, monkeypatch):
    out = tmp_path / "b"
    csv_path = _tiny_bench(out)
    for f in (out / PATHS_DIR).iterdir():
        f.unlink()
    _no_planners(monkeypatch)
    again = tmp_path / "again"
    again.mkdir()
    write_report(csv_path, again)
    summary = (again / "summary.md").read_text()
    assert "## Per map family" in summary
    assert "`paths.png` not drawn: no saved paths in `paths/`" in summary
    assert not (again / "paths.png").exists()
    assert (again / "coverage.png").stat().st_size > 1000


def test_resumed_bench_keeps_the_saved_paths(tmp_path, monkeypatch):
    out = tmp_path / "b"
    _tiny_bench(out)
    files = {f.name: f.read_bytes() for f in (out / PATHS_DIR).iterdir()}
    assert len(files) == 2  # the pictured runs only: two planners, one map and start
    (out / "paths.png").unlink()
    _no_planners(monkeypatch)  # everything is done: a rerun runs no planner
    calls: list[tuple[int, int]] = []
    _tiny_bench(out, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(0, 0)]
    assert {f.name: f.read_bytes() for f in (out / PATHS_DIR).iterdir()} == files
    assert (out / "paths.png").stat().st_size > 1000
    assert (
        "`paths.png`: each planner's path on `gen:random:size=12x12:seed="
        in (out / "summary.md").read_text()
    )


def test_resumed_bench_saves_missing_paths_of_finished_runs(tmp_path):
    """A folder whose pictured runs are finished but have no path file (one made before path
    files, or with them deleted) gets them back on a rerun; its rows stay as they were."""
    out = tmp_path / "b"
    csv_path = _tiny_bench(out)
    before = {p.key: p for p in load_paths(out / PATHS_DIR)}
    rows = csv_path.read_text()
    for f in (out / PATHS_DIR).iterdir():
        f.unlink()
    _tiny_bench(out)
    after = {p.key: p for p in load_paths(out / PATHS_DIR)}
    assert after.keys() == before.keys()
    for k, p in after.items():
        assert np.array_equal(p.path, before[k].path) and p.moves == before[k].moves
    assert csv_path.read_text() == rows
    assert (out / "paths.png").stat().st_size > 1000


def test_saved_path_files_match_the_rows(tmp_path):
    out = tmp_path / "b"
    csv_path = _tiny_bench(out)
    with open(csv_path, newline="") as f:
        rows = {(r["map"], r["planner"], r["params"], r["start"]): r for r in csv.DictReader(f)}
    saved = load_paths(out / PATHS_DIR)
    assert saved
    for p in saved:
        row = rows[p.key]
        assert p.moves == int(row["moves"]) and f"{p.coverage:.6f}" == row["coverage"]
        assert p.path.dtype == np.int32 and p.path.shape == (p.moves + 1, 2)
        assert p.cells.dtype == np.uint8 and p.cells.size == int(row["cells"])
        assert tuple(p.path[0]) == p.start
        assert p.family == row["family"]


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
