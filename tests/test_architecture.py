"""The architecture's rules, checked on the source (docs/architecture.md)."""

from __future__ import annotations

import ast
from pathlib import Path

import gridcover
from gridcover.planners.check import MOVERS

SRC = Path(gridcover.__file__).parent
PLANNERS = sorted((SRC / "planners").rglob("*.py"))

# what each module may import inside gridcover (docs/architecture.md's table): a module is
# ruled by the longest entry that names it or a package holding it; an allowed name allows
# that module and everything below it. "*" allows anything (the façade, the CLI).
RULES: dict[str, set[str]] = {
    "__init__": {"*"},
    "__main__": {"cli"},
    "_jit": set(),
    "errors": set(),
    "trace": set(),
    "grid": {"errors"},
    "knowledge": {"grid"},
    "motion": {"errors", "_jit"},
    "sensors": {"errors", "knowledge", "_jit"},
    "sim": {"knowledge", "motion", "sensors", "trace", "_jit"},
    "metrics": {"errors", "grid", "sensors", "_jit"},
    "result": {"errors", "grid", "metrics", "trace", "_jit"},
    "verify": {"errors", "grid", "sensors"},
    "clearance": {"errors", "grid"},
    "engine": {"clearance", "grid", "metrics", "planners._dock", "planners._footsweep", "result",
               "sensors", "sim"},
    "planners": {"knowledge", "motion", "sim", "trace", "_jit", "planners._search",
                 "planners._cidt", "planners._local", "planners._frontier"},
    "planners.__init__": {"planners.check", "planners.registry"},
    "planners._search": {"knowledge", "motion", "_jit", "planners._search"},
    "planners._cidt": {"knowledge", "motion", "_jit", "planners._search"},
    "planners.registry": {"errors", "motion", "sensors"},
    "planners.docs": {"planners.registry"},
    "planners.check": {"engine", "errors", "generate", "grid", "planners.registry", "result",
                       "scenarios", "sim", "trace", "verify"},
    "api": {"clearance", "engine", "errors", "faults", "grid", "planners.registry", "result",
            "sensors", "sim"},
    "faults": {"errors", "grid", "mission", "result", "sensors"},
    "io": {"errors", "grid", "io", "route"},
    "io.rosbag": {"errors", "grid", "io", "journal", "route", "verify"},
    "journal": {"errors"},
    "mission": {"engine", "errors", "grid", "journal", "knowledge", "motion",
                "planners._footsweep", "planners._home", "planners.registry", "result",
                "sensors", "sim", "trace", "_jit"},
    "route": {"errors", "grid"},
    "scenarios": {"errors", "grid"},
    "generate": {"errors", "grid", "_jit"},
    "viz": {"clearance", "errors", "grid", "metrics", "result", "trace", "viz"},
    "summary": {"clearance", "grid", "result", "verify"},
    "bench": {"bench"},
    "bench.maps": {"errors", "generate", "grid", "io"},
    "bench.pictures": set(),
    "bench.report": {"bench.pictures", "grid", "planners.__init__", "planners.registry"},
    "bench.run": {
        "__init__", "bench", "errors", "generate", "grid", "metrics", "planners.__init__",
    },
    "reproduce": {"__init__", "generate", "metrics", "planners.__init__", "planners.registry"},
    "gym": {"bench.maps", "errors", "grid", "io", "knowledge", "metrics", "mission", "motion",
            "planners.registry", "sensors", "sim", "trace"},
    "web": {"__init__", "api", "errors", "generate", "grid", "io", "planners.__init__",
            "planners.registry", "result", "scenarios", "web"},
    "cli": {"*"},
}  # fmt: skip


def _name(path: Path) -> str:
    rel = path.relative_to(SRC).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] + ([] if parts[-1] == "__init__" else [parts[-1]])) or "__init__"


def _modules() -> dict[str, Path]:
    return {_name(f): f for f in sorted(SRC.rglob("*.py"))}


def _targets(path: Path, known: set[str]) -> set[str]:
    """The gridcover modules ``path`` imports, at any level (a function-level import is a
    dependency too); a package's own ``__init__`` is named by the package."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "gridcover":
                for a in node.names:
                    out.add(a.name if a.name in known else "__init__")
            elif node.module.startswith("gridcover."):
                base = node.module[len("gridcover.") :]
                for a in node.names:
                    sub = f"{base}.{a.name}"
                    out.add(sub if sub in known else base)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "gridcover":
                    out.add("__init__")
                elif a.name.startswith("gridcover."):
                    out.add(a.name[len("gridcover.") :])
    return out


def _graph() -> dict[str, set[str]]:
    mods = _modules()
    known = set(mods)
    return {m: _targets(f, known) - {m} for m, f in mods.items()}


def _rule(module: str, is_package: bool) -> set[str]:
    if is_package and f"{module}.__init__" in RULES:
        return RULES[f"{module}.__init__"]
    parts = module.split(".")
    for k in range(len(parts), 0, -1):
        key = ".".join(parts[:k])
        if key in RULES:
            return RULES[key]
    raise AssertionError(f"no rule in RULES (docs/architecture.md) for module {module}")


def _allowed(target: str, allowed: set[str]) -> bool:
    if "*" in allowed:
        return True
    if target == "planners":
        target = "planners.__init__"
    return any(target == a or target.startswith(a + ".") for a in allowed)


def test_imports_point_one_way():
    """Every module imports only what its row of docs/architecture.md allows."""
    mods = _modules()
    for module, targets in _graph().items():
        rule = _rule(module, mods[module].name == "__init__.py")
        bad = {t for t in targets if not _allowed(t, rule | {"_jit"})}
        assert not bad, f"{mods[module].relative_to(SRC)} imports {sorted(bad)}"


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of ``graph`` (``a -> b -> ... -> a``), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for t in sorted(graph.get(m, ())):
            if state.get(t) == 1:
                return [*stack[stack.index(t) :], t]
            if t in graph and not state.get(t):
                found = visit(t)
                if found:
                    return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if not state.get(m):
            found = visit(m)
            if found:
                return found
    return None


def test_no_import_circles():
    """The import graph (module and function-level imports) has no cycle."""
    cycle = _cycle(_graph())
    assert cycle is None, "import circle: " + " -> ".join(cycle or [])


def test_the_checks_catch_a_circle_and_a_wrong_import():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None
    assert not _allowed("result", _rule("sim", False))  # the old sim -> result import
    assert not _allowed("api", _rule("planners.check", False))
    assert _allowed("planners._search.point", _rule("planners.tracc", False))
    assert not _allowed("sensors", _rule("planners.tracc", False))  # only sim senses


def test_the_rules_name_real_modules():
    mods = set(_modules())
    for key, allowed in RULES.items():
        assert key.removesuffix(".__init__") in mods or key == "__init__", key
        for a in allowed - {"*"}:
            a = a.removesuffix(".__init__")
            assert a in mods or a == "__init__", (key, a)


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
                        assert fn in MOVERS or fn in local, (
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


#: what sim.py may hand the truth to: the sensor, and the functions that only pass it on
SENSING_CALLS = {"sense", "_sense", "step", "begin", "_drive_leg"}


def test_the_simulator_only_senses_with_the_truth():
    """In sim.py the truth is never read: it goes to the sensor (from ``step`` and ``begin``),
    on to ``step`` and ``begin`` (from ``walk`` and ``drive``), to ``_drive_leg`` (from
    ``drive``), or into the kernel's arguments (``_drive_leg``), and nowhere else."""
    tree = ast.parse((SRC / "sim.py").read_text())
    passed_on = set()
    for c in ast.walk(tree):
        if isinstance(c, ast.Call) and isinstance(c.func, ast.Name):
            for a in c.args:
                if isinstance(a, ast.Name) and a.id == "truth":
                    assert c.func.id in SENSING_CALLS, c.func.id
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
