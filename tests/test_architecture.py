"""The architecture's rules, checked on the source (docs/architecture.md)."""

from __future__ import annotations

import ast
from pathlib import Path

import gridcover

SRC = Path(gridcover.__file__).parent
PLANNERS = sorted((SRC / "planners").rglob("*.py"))

# which package modules each layer may import (docs/architecture.md)
ALLOWED = {
    "grid": {"errors"},
    "knowledge": {"grid"},
    "motion": set(),
    "trace": set(),
    "sensors": {"knowledge"},
    "planners": {"errors", "knowledge", "motion", "sim", "trace", "planners"},
    "sim": {"knowledge", "motion", "sensors", "trace"},
    "metrics": {"grid"},
    "result": {"errors", "grid", "metrics", "trace"},
    "verify": {"grid"},
}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.ImportFrom)
            and node.module
            and node.module.startswith("gridcover.")
        ):
            out.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            out |= {a.name.split(".")[1] for a in node.names if a.name.startswith("gridcover.")}
    return out


def test_imports_point_one_way():
    for layer, allowed in ALLOWED.items():
        files = (
            [SRC / f"{layer}.py"]
            if (SRC / f"{layer}.py").exists()
            else sorted((SRC / layer).glob("*.py"))
        )
        assert files, layer
        for f in files:
            extra = _imports(f) - allowed - {layer, "_jit"}
            assert not extra, f"{f.relative_to(SRC)} imports {extra}"


def test_planners_never_read_the_truth():
    """In planner modules the truth array is only ever passed on, never subscripted or read.

    It may be passed to the simulator's ``step`` or ``walk`` (which only sense with it,
    checked below), or to another function of a planner module (which this test checks in
    turn) — never to the sensor itself: a planner moves and senses only through the step.
    """
    local = {
        node.name
        for f in PLANNERS
        for node in ast.walk(ast.parse(f.read_text()))
        if isinstance(node, ast.FunctionDef)
    }
    for f in PLANNERS:
        tree = ast.parse(f.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name):
                assert node.value.id != "truth", f"{f.name}:{node.lineno} reads truth[...]"
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
                assert node.value.id != "truth", f"{f.name}:{node.lineno} uses truth.{node.attr}"
            if isinstance(node, ast.Call):
                fn = (
                    node.func.id
                    if isinstance(node.func, ast.Name)
                    else getattr(node.func, "attr", "")
                )
                for a in node.args:
                    if isinstance(a, ast.Name) and a.id == "truth":
                        assert fn in ("step", "walk") or fn in local, (
                            f"{f.name}:{node.lineno} passes truth to {fn}"
                        )


def test_every_planner_module_has_citation_and_deviations():
    for spec in gridcover.planners.PLANNERS.values():
        mod = __import__(spec.module, fromlist=["run"])
        doc = mod.__doc__ or ""
        assert "Deviations" in doc, spec.module
        assert spec.citation and spec.citation.split()[0] in doc


def test_public_api_is_explicit():
    assert sorted(gridcover.__all__) == sorted(set(gridcover.__all__))
    for name in gridcover.__all__:
        assert hasattr(gridcover, name), name
    assert {"cover", "verify", "Grid", "CoverageResult", "GridcoverError"} <= set(gridcover.__all__)
    assert (SRC / "py.typed").exists()


def test_the_simulator_only_senses_with_the_truth():
    """In sim.py the truth is never read: it goes to the sensor (from ``step`` and ``begin``),
    on to ``step`` and ``begin`` (from ``walk`` and ``drive``), or into the kernel's
    arguments (``drive``), and nowhere else."""
    tree = ast.parse((SRC / "sim.py").read_text())
    passed_on = set()
    for c in ast.walk(tree):
        if isinstance(c, ast.Call) and isinstance(c.func, ast.Name):
            for a in c.args:
                if isinstance(a, ast.Name) and a.id == "truth":
                    assert c.func.id in {"sense_cross", "step", "begin"}, c.func.id
                    passed_on.add(id(a))
                if isinstance(a, ast.Tuple) and c.func.id == "run_kernel":
                    passed_on |= {id(e) for e in a.elts if isinstance(e, ast.Name)}
    for n in ast.walk(tree):
        if isinstance(n, ast.Name) and n.id == "truth" and isinstance(n.ctx, ast.Load):
            assert id(n) in passed_on, f"sim.py:{n.lineno} uses the truth otherwise"


def test_only_the_simulator_calls_the_sensor():
    for f in sorted(SRC.rglob("*.py")):
        if f.name in ("sensors.py", "sim.py"):
            continue
        text = f.read_text()
        assert "sense_cross" not in text, f"{f.relative_to(SRC)} names the sensor"
