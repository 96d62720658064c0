"""The planner tables of README.md and docs/planners.md are the registry's, not hand-kept."""

from __future__ import annotations

import shutil
from pathlib import Path

from gridcover.planners import PlannerSpec, register, unregister
from gridcover.planners import docs as planner_docs

ROOT = Path(__file__).resolve().parent.parent
FIX = "run `python -m gridcover.planners.docs` from the repository's root"


def test_docs_planners_table_is_the_registry():
    text = (ROOT / "docs" / "planners.md").read_text()
    block = f"{planner_docs.BEGIN}\n{planner_docs.table()}\n{planner_docs.END}"
    assert block in text, f"docs/planners.md's table has drifted from the registry: {FIX}"


def test_the_readme_lists_every_planner():
    lines = (ROOT / "README.md").read_text().splitlines()
    assert planner_docs.readme_line() in lines, f"README.md's planner list has drifted: {FIX}"


def test_a_new_planner_makes_the_docs_drift_and_update_mends_them(tmp_path):
    (tmp_path / "docs").mkdir()
    shutil.copy(ROOT / "README.md", tmp_path / "README.md")
    shutil.copy(ROOT / "docs" / "planners.md", tmp_path / "docs" / "planners.md")
    register(PlannerSpec("zz-doc-test", "a test", "nobody (2026)", "bad_planners", entry="GOOD"))
    try:
        assert "`zz-doc-test`" not in (tmp_path / "docs" / "planners.md").read_text()
        changed = planner_docs.update(tmp_path)
        assert sorted(p.name for p in changed) == ["README.md", "planners.md"]
        assert (
            "| `zz-doc-test` | yes | sense | cross | yes | — |"
            in (tmp_path / "docs" / "planners.md").read_text()
        )
        assert planner_docs.readme_line() in (tmp_path / "README.md").read_text()
        assert "`zz-doc-test`)" in planner_docs.readme_line()
    finally:
        unregister("zz-doc-test")
    assert sorted(p.name for p in planner_docs.update(tmp_path)) == ["README.md", "planners.md"]
    assert planner_docs.update(tmp_path) == []  # nothing left to change
