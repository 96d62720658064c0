"""The planner contract, shipped: :func:`check_planner` runs a registered planner the way the
test suite does and says precisely what it breaks.

Every planner in the registry — built in, or registered from outside the package
(``docs/adding-a-planner.md``) — must pass it; ``tests/test_planner_contract.py`` runs it
over the whole registry and the reference maps, so a new planner is tested the moment it is
registered (as Gymnasium ships its ``env_checker`` and runs it over its registry).

The checks (each failure names one by its code):

* ``spec`` — the declaration: a goal of ``sense`` or ``visit``, a citation and a summary,
  valid parameter defaults, an ``entry`` that is a :class:`~gridcover.sim.Kernel`, online;
* ``truth`` — the kernel's module never reads the ground truth: ``truth`` is only handed on
  to the simulator's ``step``/``walk`` (:data:`MOVERS`) or to the module's own functions
  (checked on the source, for every module the kernel's functions come from);
* ``runs`` — it runs without raising;
* ``verifier`` — the independent verifier passes: every move to a 4-neighbour, in bounds,
  never into an obstacle or a cell not yet sensed, the claims (obstacles found, cells not
  sensed, metrics) true; with full coverage if the planner is declared complete;
* ``status`` — the status matches the coverage (``complete`` exactly when every sensable
  cell was sensed), and a complete planner is ``complete``;
* ``visit`` — a complete *visit* planner stands on every reachable free cell;
* ``start`` — the path begins at the start, recorded as the start;
* ``deterministic`` — a second run gives the same path and step kinds;
* ``budget`` — a move budget stops the run exactly there, on a prefix of the full run;
* ``pause`` — driven one granted move at a time, the planner makes the same run and asks for
  each move exactly once (it can pause and resume: what a mission on a robot needs).
"""

from __future__ import annotations

import ast
import inspect
import sys
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import gridcover.generate as G
from gridcover.engine import simulate
from gridcover.errors import GridcoverError, PlannerContractError
from gridcover.grid import Cell, Grid
from gridcover.planners.registry import PlannerSpec, get_planner
from gridcover.result import CoverageResult
from gridcover.scenarios import SCENARIOS
from gridcover.sim import Agent, Kernel, wanted
from gridcover.trace import STEP_START
from gridcover.verify import verify

__all__ = ["CHECKS", "CheckReport", "Failure", "check_planner", "reference_maps"]

CHECKS = (
    "spec",
    "truth",
    "runs",
    "verifier",
    "status",
    "visit",
    "start",
    "deterministic",
    "budget",
    "pause",
)

#: The functions a planner may hand the truth to: the simulator's step and walk, and their
#: frontier-indexing forms in :mod:`gridcover.planners._frontier` (which hand it on only to
#: those two; ``tests/test_architecture.py`` checks that module).
MOVERS = ("step", "walk", "step_indexed", "walk_indexed")

#: A reference map: ``(name, grid, start)``.
MapCase = tuple[str, Grid, Cell]


def reference_maps() -> list[MapCase]:
    """The built-in reference maps: the paper's scenarios and seeded fields of every kind,
    small enough to run every check on in a second."""
    maps: list[MapCase] = [(s.name, s.grid(), (0, 0)) for s in SCENARIOS.values()]
    maps += [
        ("random", G.random_field(23, 31, 5), (0, 0)),
        ("random-dense", G.random_field(30, 30, 6, density=0.35), (0, 0)),
        ("rooms", G.rooms(48, 60, 2), (0, 0)),
        ("maze", G.maze(21, 31, 3), (1, 1)),
        ("tunnels", G.tunnels(33, 40, 1), (0, 0)),
        ("pockets", G.pockets(36, 36, 2), (17, 18)),
        ("open-odd", G.open_field(13, 17), (6, 9)),
        ("column", Grid(np.zeros((17, 1), np.uint8)), (0, 0)),
        ("row", Grid(np.zeros((1, 17), np.uint8)), (0, 0)),
        ("single", Grid(np.zeros((1, 1), np.uint8)), (0, 0)),
    ]
    return [(n, g, s if g.cells[s] == 0 else g.default_start()) for n, g, s in maps]


@dataclass(frozen=True)
class Failure:
    """One broken rule: the check's code, the map (or ``-`` for the declaration), and why."""

    check: str
    map: str
    message: str

    def __str__(self) -> str:
        return f"[{self.check}] {self.map}: {self.message}"


@dataclass
class CheckReport:
    """What :func:`check_planner` ran: the planner, the maps, the checks, the runs."""

    planner: str
    maps: list[str] = field(default_factory=list)
    checks: list[str] = field(default_factory=list)
    runs: int = 0
    failures: list[Failure] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.failures

    def __str__(self) -> str:
        head = (
            f"{self.planner}: {len(self.checks)} checks on {len(self.maps)} maps, {self.runs} runs"
        )
        if self.ok:
            return head + ": all passed"
        return (
            head + f": {len(self.failures)} failed\n" + "\n".join(f"  {f}" for f in self.failures)
        )


def check_planner(
    name: str,
    maps: Iterable[MapCase] | None = None,
    *,
    raise_on_failure: bool = True,
) -> CheckReport:
    """Check the registered planner ``name`` against the planner contract (the module's
    docstring lists the checks) on ``maps`` (default: :func:`reference_maps`).

    Returns a :class:`CheckReport`; unless ``raise_on_failure`` is false, raises
    :class:`~gridcover.errors.PlannerContractError` listing every failure instead.

    >>> print(check_planner("bsa", reference_maps()[:2]))
    bsa: 10 checks on 2 maps, 16 runs: all passed
    """
    spec = get_planner(name)
    report = CheckReport(spec.name, checks=list(CHECKS))
    kernel = _check_spec(spec, report)
    if kernel is not None:
        _check_truth(spec, kernel, report)
        subject = _Subject(spec, kernel, spec.resolve_params({}), report)
        for case in reference_maps() if maps is None else maps:
            report.maps.append(case[0])
            _check_map(subject, case)
    if report.failures and raise_on_failure:
        raise PlannerContractError(str(report))
    return report


def _fail(report: CheckReport, check: str, where: str, message: str) -> None:
    report.failures.append(Failure(check, where, message))


def _check_spec(spec: PlannerSpec, report: CheckReport) -> Kernel | None:
    if spec.goal not in ("sense", "visit"):
        _fail(report, "spec", "-", f"goal {spec.goal!r} is neither 'sense' nor 'visit'")
    if not spec.citation.strip() or not spec.summary.strip():
        _fail(report, "spec", "-", "a planner declares a citation and a summary")
    if not spec.online:
        _fail(report, "spec", "-", "an offline planner (one that reads the map) is not supported")
    try:
        spec.resolve_params({})
    except GridcoverError as e:
        _fail(report, "spec", "-", f"a parameter default fails its declaration: {e}")
    try:
        kernel = spec.load()
    except Exception as e:  # the planner's own module: any error is its failure
        _fail(report, "spec", "-", f"cannot load {spec.module}.{spec.entry}: {e!r}")
        return None
    if not isinstance(kernel, Kernel):
        _fail(report, "spec", "-", f"{spec.module}.{spec.entry} is not a gridcover.sim.Kernel")
        return None
    return kernel


def _kernel_modules(spec: PlannerSpec, kernel: Kernel) -> list[str]:
    """The modules the planner's code comes from: its own, and those of its kernel's
    functions (a compiled function's module is that of its Python function)."""
    names = [spec.module]
    for fn in (kernel.init, kernel.resume):
        py = getattr(fn, "py_func", fn)
        mod = getattr(py, "__module__", None)
        if mod and mod not in names:
            names.append(mod)
    return names


def truth_uses(source: str) -> list[str]:
    """Where a module's source reads the ground truth: ``truth`` subscripted, an attribute
    of it taken, or handed to a function other than the simulator's ``step``/``walk`` and the
    module's own functions. Empty when it only passes the truth on."""
    tree = ast.parse(source)
    local = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name):
            if node.value.id == "truth":
                out.append(f"line {node.lineno}: reads truth[...]")
        elif isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
            if node.value.id == "truth":
                out.append(f"line {node.lineno}: uses truth.{node.attr}")
        elif isinstance(node, ast.Call):
            fn = node.func.id if isinstance(node.func, ast.Name) else getattr(node.func, "attr", "")
            for a in node.args:
                named = isinstance(a, ast.Name) and a.id == "truth"
                if named and fn not in MOVERS and fn not in local:
                    out.append(f"line {node.lineno}: passes truth to {fn}")
    return out


def _check_truth(spec: PlannerSpec, kernel: Kernel, report: CheckReport) -> None:
    for modname in _kernel_modules(spec, kernel):
        mod = sys.modules.get(modname)
        try:
            source = inspect.getsource(mod) if mod is not None else None
        except (OSError, TypeError):
            source = None
        if source is None:
            _fail(report, "truth", "-", f"no source for {modname}: cannot check it")
            continue
        for where in truth_uses(source):
            _fail(report, "truth", "-", f"{Path(str(getattr(mod, '__file__', ''))).name} {where}")


@dataclass
class _Subject:
    """The planner under check: its declaration, kernel and default parameters."""

    spec: PlannerSpec
    kernel: Kernel
    values: dict[str, Any]
    report: CheckReport

    def run(self, case: MapCase, budget: int | None = None, on_pause: Any = None) -> CoverageResult:
        self.report.runs += 1
        _, grid, start = case
        return simulate(
            self.kernel, self.spec.name, grid, start, self.values, budget, on_pause=on_pause
        )

    def fail(self, check: str, case: MapCase, message: str) -> None:
        _fail(self.report, check, case[0], message)


def _check_map(subject: _Subject, case: MapCase) -> None:
    _, grid, start = case
    spec = subject.spec
    try:
        r = subject.run(case)
    except Exception as e:  # the planner's failure, reported, not raised
        subject.fail("runs", case, f"raised {e!r}")
        return
    v = verify(grid, r, require_complete=spec.complete)
    if not v.ok:
        subject.fail("verifier", case, "; ".join(v.reasons[:3]))
    coverage = r.metrics["coverage"]
    expect = "complete" if coverage >= 1.0 else "incomplete"
    if r.status != expect:
        subject.fail("status", case, f"status {r.status!r} with coverage {coverage:.2%}")
    elif spec.complete and r.status != "complete":
        subject.fail("status", case, f"declared complete, but {r.status}")
    if spec.goal == "visit" and spec.complete and r.metrics["visit_coverage"] < 1.0:
        share = r.metrics["visit_coverage"]
        subject.fail("visit", case, f"a complete visit planner stood on {share:.2%} of the cells")
    if tuple(int(x) for x in r.path[0]) != tuple(start) or int(r.step_kinds[0]) != STEP_START:
        subject.fail("start", case, f"the path begins at {tuple(r.path[0])}, not {start}")
    again = subject.run(case)
    if not (np.array_equal(r.path, again.path) and np.array_equal(r.step_kinds, again.step_kinds)):
        subject.fail("deterministic", case, "a second run took another path")
    _check_budget(subject, case, r)
    _check_pause(subject, case, r)


def _check_budget(subject: _Subject, case: MapCase, full: CoverageResult) -> None:
    moves = int(full.metrics["moves"])
    for budget in sorted(b for b in {0, 1, moves // 2, moves - 1} if 0 <= b < moves):
        r = subject.run(case, budget=budget)
        if r.status != "budget_exhausted" or r.metrics["moves"] != budget:
            done = r.metrics["moves"]
            subject.fail("budget", case, f"budget {budget}: {r.status} after {done} moves")
        elif not np.array_equal(r.path, full.path[: budget + 1]):
            subject.fail("budget", case, f"budget {budget}: not a prefix of the full run")
    r = subject.run(case, budget=moves)
    if r.status != full.status:
        subject.fail("budget", case, f"budget = its moves ({moves}): {r.status}")


def _check_pause(subject: _Subject, case: MapCase, full: CoverageResult) -> None:
    asked: list[int] = []
    moves = len(full.path) - 1

    def on_pause(ag: Agent) -> bool:
        asked.append(wanted(ag))
        return len(asked) <= moves + 16  # a runaway kernel is stopped, not waited on

    try:
        r = subject.run(case, on_pause=on_pause)
    except ValueError:  # stopped by the guard above: it kept asking
        subject.fail("pause", case, f"asked for {len(asked)} moves; the run makes {moves}")
        return
    w = case[1].width
    cells = (full.path[1:, 0] * w + full.path[1:, 1]).tolist()
    if not np.array_equal(r.path, full.path):
        subject.fail("pause", case, "paused before every move, it took another path")
    elif asked != cells:
        subject.fail("pause", case, f"asked {len(asked)} times for {moves} moves")
