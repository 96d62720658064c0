"""`gridcover reproduce`'s ordinal-cells section (issue 13): the paper's predicted saving."""

from __future__ import annotations

import dataclasses
import re
import statistics
from pathlib import Path
from typing import Any

import pytest

import gridcover
import gridcover.generate as G
import gridcover.reproduce as R
from cli_runner import cli
from gridcover import cli as cli_module
from gridcover.planners import PLANNERS

DOC = Path(__file__).parent.parent / "docs" / "paper-reproduction.md"
SECTION = "## The ordinal cells as neighbours (the paper's future work)"


@pytest.fixture
def small(monkeypatch):
    """The section on the paper's fields and one small rooms field: the same code and layout."""
    monkeypatch.setattr(R, "ORDINAL_FAMILIES", ["rooms"])
    monkeypatch.setattr(R, "ORDINAL_SIZE", 24)


def _table(lines: list[str], planner: str) -> tuple[list[str], dict[str, list[str]]]:
    """The header and the rows (by field) of ``planner``'s table in the section."""
    i = lines.index(next(ln for ln in lines if ln.startswith(f"### `{planner}`")))
    head = [c.strip() for c in lines[i + 2].strip("|").split("|")]
    rows = {}
    for ln in lines[i + 4 :]:
        if not ln.startswith("|"):
            break
        cells = [c.strip() for c in ln.strip("|").split("|")]
        rows[cells[0].strip("`")] = cells
    return head, rows


def _fresh(grid: gridcover.Grid, planner: str, sensor: str, motion: int) -> tuple[int, bool]:
    kw: dict[str, Any] = {"motion": motion} if motion != 4 else {}
    r = gridcover.cover(grid, planner=planner, sensor=sensor, **kw)
    return r.metrics["moves"], gridcover.verify(grid, r, require_complete=True).ok


def test_the_table_is_fresh_verified_runs(small):
    lines = R._ordinal_rows(R.ordinal_runs())
    assert lines[0] == SECTION
    motions = [4, 8] if 8 in PLANNERS["tracc"].motions else [4]
    grids = {
        "paper-fig4": gridcover.get_scenario("paper-fig4").grid(),
        "gen:rooms:size=24x24:seed=0": G.rooms(24, 24, 0),
    }
    for planner in ("tracc", "tracc-plus"):
        head, rows = _table(lines, planner)
        configs = [(s, m) for m in motions for s in ("cross", "square")]
        assert head[: 1 + len(configs)] == ["field", *(f"{s}/{m} moves" for s, m in configs)]
        assert head[-1] == "verified"
        assert set(rows) >= set(grids)
        for field, grid in grids.items():
            row = rows[field]
            fresh = [_fresh(grid, planner, s, m) for s, m in configs]
            base = fresh[0][0]
            for k, ((moves, ok), cell) in enumerate(zip(fresh, row[1:], strict=False)):
                if not ok:
                    assert cell == f"{moves} ✗", (planner, field, configs[k])
                elif k == 0:
                    assert cell == str(moves)
                else:
                    pct = f"{100 * (moves - base) / base:+.1f} %".replace("-", "−")
                    assert cell == f"{moves} ({pct})", (planner, field, configs[k])
            assert row[-1] == f"{sum(ok for _, ok in fresh)}/{len(fresh)}"


def test_the_summary_is_the_median_of_fresh_runs(small):
    """The summary's square/4 fall for tracc-plus is the median over every field's fresh runs."""
    lines = R._ordinal_rows(R.ordinal_runs())
    row = next(ln for ln in lines if ln.startswith("| square/4 (sensing the ordinal cells) |"))
    head = next(ln for ln in lines if ln.startswith("| against cross/4 |"))
    col = [c.strip() for c in head.strip("|").split("|")].index("`tracc-plus` moves")
    cell = [c.strip() for c in row.strip("|").split("|")][col]
    falls = []
    for _, grid in R.ordinal_fields():
        (cross, ok1), (square, ok2) = (_fresh(grid, "tracc-plus", s, 4) for s in R.ORDINAL_SENSORS)
        assert ok1 and ok2
        falls.append(100 * (cross - square) / cross)
    assert len(falls) == 5  # the four paper figures and the small rooms field
    assert cell.startswith(f"{statistics.median(falls):.1f} ({min(falls):.1f} to {max(falls):.1f})")


def test_a_run_that_does_not_verify_shows_in_the_table(small, monkeypatch):
    real = gridcover.verify

    def verify(grid: Any, result: Any, **kw: Any) -> Any:
        v = real(grid, result, **kw)
        if result.sensor == "square":
            return dataclasses.replace(v, ok=False, reasons=["planted failure"])
        return v

    monkeypatch.setattr(gridcover, "verify", verify)
    runs = R.ordinal_runs()
    assert all(not r.verified for r in runs if r.sensor == "square")
    lines = R._ordinal_rows(runs)
    _, rows = _table(lines, "tracc")
    fig4 = rows["paper-fig4"]
    assert (
        fig4[2]
        == f"{_fresh(gridcover.get_scenario('paper-fig4').grid(), 'tracc', 'square', 4)[0]} ✗"
    )
    cross = [r for r in runs if (r.field, r.planner) == ("paper-fig4", "tracc")]
    assert fig4[-1] == f"{sum(r.verified for r in cross)}/{len(cross)}"
    assert any(ln.startswith("- ✗ `tracc` square/4 on `paper-fig4`: planted failure")
               for ln in lines)  # fmt: skip
    done = next(ln for ln in lines if " runs verified complete." in ln)
    assert done.startswith(f"{sum(r.verified for r in runs)} of {len(runs)} runs verified")


def test_the_report_has_the_fig4_square_run():
    """The checked-in report (regenerated by its command) has the fig4 square run's moves."""
    lines = DOC.read_text().splitlines()
    assert SECTION in lines
    lines = lines[lines.index(SECTION) :]
    grid = gridcover.get_scenario("paper-fig4").grid()
    for planner in ("tracc", "tracc-plus"):
        moves, ok = _fresh(grid, planner, "square", 4)
        assert ok
        _, rows = _table(lines, planner)
        assert rows["paper-fig4"][2].split()[0] == str(moves)


def test_gridcover_run_fig4_square_moves_are_the_tables(capsys):
    run = cli_module.cli.commands["run"]
    if "sensor" not in {p.name for p in run.params}:
        pytest.skip("gridcover run has no --sensor option yet (src/gridcover/cli.py)")
    code, out, _ = cli(capsys, "run", "--scenario", "paper-fig4", "--sensor", "square")
    assert code == 0
    assert re.search(r"^verifier: verified;", out, re.M)
    moves = int(re.search(r"^status: complete; moves (\d+),", out, re.M)[1])  # type: ignore[index]
    lines = DOC.read_text().splitlines()
    _, rows = _table(lines[lines.index(SECTION) :], "tracc")
    assert rows["paper-fig4"][2].split()[0] == str(moves)
