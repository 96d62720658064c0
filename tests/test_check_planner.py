"""check_planner: a planner written as docs/adding-a-planner.md says passes it, and a planner
breaking any one rule fails it, under that rule's code."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

import gridcover
from gridcover.errors import InvalidParameterError, PlannerContractError
from gridcover.planners import PlannerSpec, check_planner, register, unregister
from gridcover.planners.check import reference_maps, truth_uses

ROOT = Path(__file__).resolve().parent.parent
MAPS = [m for m in reference_maps() if m[0] in ("paper-fig4", "rooms", "pockets", "column")]


@pytest.fixture
def registered():
    names = []

    def add(name, module, entry="KERNEL", **kw):
        register(PlannerSpec(name, f"{name} (a test)", "a test (2026)", module, entry=entry, **kw))
        names.append(name)
        return name

    yield add
    for n in names:
        unregister(n)


def test_the_documented_example_passes_the_contract(registered, tmp_path, monkeypatch):
    text = (ROOT / "docs" / "adding-a-planner.md").read_text()
    block = re.search(
        r"<!-- example:begin -->\n```python\n(.*?)```\n<!-- example:end -->", text, re.S
    )
    assert block, "docs/adding-a-planner.md has lost its example"
    (tmp_path / "frontier_planner.py").write_text(block.group(1))
    monkeypatch.syspath_prepend(str(tmp_path))
    sys.modules.pop("frontier_planner", None)
    name = registered("frontier", "frontier_planner")
    r = gridcover.cover(gridcover.get_scenario("paper-fig4").grid(), planner=name)
    assert r.status == "complete" and gridcover.verify(r.grid, r).ok
    report = check_planner(name, MAPS)
    assert report.ok and report.maps == [m[0] for m in MAPS] and report.runs > 4 * len(MAPS)


@pytest.mark.parametrize(
    ("entry", "code"),
    [
        ("TELEPORT", "verifier"),
        ("GIVES_UP", "status"),
        ("MOODY", "deterministic"),
        ("FORGETFUL", "pause"),
        ("peeking_planner:KERNEL", "truth"),
        ("NOT_A_KERNEL", "spec"),
    ],
)
def test_a_planner_breaking_a_rule_fails_under_its_code(registered, entry, code):
    module, entry = entry.split(":") if ":" in entry else ("bad_planners", entry)
    name = registered(entry.lower().replace("_", "-") + f"-{len(module)}", module, entry)
    with pytest.raises(PlannerContractError) as e:
        check_planner(name, MAPS)
    assert f"[{code}]" in str(e.value)
    report = check_planner(name, MAPS, raise_on_failure=False)
    assert not report.ok and code in {f.check for f in report.failures}


def test_the_good_twin_of_the_bad_planners_passes(registered):
    assert check_planner(registered("good", "bad_planners", "GOOD"), MAPS).ok


def test_an_incomplete_planner_declared_so_passes_with_a_true_status(registered):
    name = registered("gives-up-honestly", "bad_planners", "GIVES_UP", complete=False)
    assert check_planner(name, MAPS).ok


def test_register_refuses_bad_declarations(registered):
    registered("taken", "bad_planners", "GOOD")
    for spec, why in [
        (PlannerSpec("taken", "s", "c", "m"), "already registered"),
        (PlannerSpec("Bad Name", "s", "c", "m"), "lower-case"),
        (PlannerSpec("g2", "s", "c", "m", goal="cover"), "goal"),  # type: ignore[arg-type]
    ]:
        with pytest.raises(InvalidParameterError, match=why):
            register(spec)
    with pytest.raises(InvalidParameterError):
        register("not a spec")  # type: ignore[arg-type]


def test_the_truth_check_reads_the_source():
    assert truth_uses("def f(truth, a):\n    return step(a, truth, 1, 1)\n") == []
    assert truth_uses("def f(truth):\n    return truth[0]\n") == ["line 2: reads truth[...]"]
    assert truth_uses("def f(truth):\n    return truth.sum()\n") == ["line 2: uses truth.sum"]
    assert truth_uses("def f(truth):\n    g(truth)\n") == ["line 2: passes truth to g"]
