"""The planner registry: every planner by name, declared as data, imported lazily.

Each planner is one module holding a :class:`~gridcover.sim.Kernel` (``KERNEL``) and a
docstring that gives its citation, its capabilities and its *Deviations and choices*. Its
:class:`PlannerSpec` declares what the CLI, the docs, the simulator's page and the
benchmarks need to know without importing it: online or offline, the coverage goal, the
sensor, completeness, and the parameters with their ranges. :func:`register` adds one —
the built-in planners below, or one from outside the package (``docs/adding-a-planner.md``).
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

from gridcover.errors import InvalidParameterError, UnknownPlannerError

__all__ = [
    "PLANNERS",
    "ParamSpec",
    "PlannerSpec",
    "get_planner",
    "planner_names",
    "register",
    "unregister",
]


@dataclass(frozen=True)
class ParamSpec:
    """One declared planner parameter."""

    name: str
    default: Any
    help: str
    choices: tuple[Any, ...] | None = None
    low: float | None = None
    high: float | None = None
    type: Callable[[Any], Any] = str

    def coerce(self, value: Any) -> Any:
        """``value`` (possibly a string from the CLI) as this parameter's type, checked."""
        try:
            v = self.type(value)
        except (TypeError, ValueError):
            kind = getattr(self.type, "__name__", "value").lstrip("_")
            raise InvalidParameterError(
                f"parameter {self.name}={value!r}: expected {kind}"
            ) from None
        if self.choices is not None and v not in self.choices:
            opts = ", ".join(map(str, self.choices))
            raise InvalidParameterError(f"parameter {self.name}={value!r}: choose one of {opts}")
        if (self.low is not None and v < self.low) or (self.high is not None and v > self.high):
            raise InvalidParameterError(
                f"parameter {self.name}={value!r}: must lie in [{self.low}, {self.high}]"
            )
        return v

    @property
    def kind(self) -> Literal["choice", "int", "float", "bool", "str"]:
        """How a value is entered: ``choice`` (one of :attr:`choices`), ``int``, ``float``,
        ``bool`` or ``str``.

        >>> PLANNERS["tracc"].params[0].kind, PLANNERS["ccdstar"].params[1].kind
        ('choice', 'int')
        """
        if self.choices is not None:
            return "choice"
        if self.type is int:
            return "int"
        if self.type is float:
            return "float"
        if isinstance(self.default, bool) or "bool" in getattr(self.type, "__name__", ""):
            return "bool"
        return "str"

    def to_dict(self) -> dict[str, Any]:
        """The declaration as JSON-ready data: ``name``, ``kind``, ``default``, ``help``,
        ``choices`` (a list, or ``None``), ``low``, ``high``.

        >>> PLANNERS["tracc"].params[1].to_dict()["kind"]
        'bool'
        """
        return {
            "name": self.name,
            "kind": self.kind,
            "default": self.default,
            "help": self.help,
            "choices": list(self.choices) if self.choices is not None else None,
            "low": self.low,
            "high": self.high,
        }


@dataclass(frozen=True)
class PlannerSpec:
    """A planner's declaration: what it is, what it needs, how to call it."""

    name: str
    summary: str
    citation: str
    module: str
    online: bool = True
    goal: Literal["sense", "visit"] = "sense"
    sensor: str = "cross"
    #: the sensor kinds it runs with (:mod:`gridcover.sensors`; each also with ``:los``)
    sensors: tuple[str, ...] = ("cross", "square", "disc")
    #: the motion models it runs with: 4 (cardinal steps), 8 (diagonal steps too)
    motions: tuple[int, ...] = (4,)
    complete: bool = True
    params: tuple[ParamSpec, ...] = field(default_factory=tuple)
    entry: str = "KERNEL"  #: the module's :class:`~gridcover.sim.Kernel` (a module may hold two)

    def load(self) -> Any:
        """Import the planner's module and return its :class:`~gridcover.sim.Kernel`."""
        mod = importlib.import_module(self.module)
        return getattr(mod, self.entry)

    def resolve_params(self, given: dict[str, Any]) -> dict[str, Any]:
        """Defaults overlaid with ``given``, each checked against its declaration."""
        known = {p.name: p for p in self.params}
        for name in given:
            if name not in known:
                valid = ", ".join(known) or "none"
                raise InvalidParameterError(
                    f"planner {self.name} has no parameter {name!r} (its parameters: {valid})"
                )
        return {p.name: p.coerce(given.get(p.name, p.default)) for p in self.params}

    def check_sensor(self, sensor: Any) -> Any:
        """The :class:`~gridcover.sensors.Sensor` for ``sensor`` (a spec or ``None``), or a
        one-line :class:`InvalidParameterError` when this planner does not run with it."""
        from gridcover.sensors import parse_sensor

        sens = parse_sensor(sensor)
        if sens.kind not in self.sensors:
            raise InvalidParameterError(
                f"planner {self.name} does not run with sensor {sens.name} "
                f"(it supports: {', '.join(self.sensors)})"
            )
        return sens

    def check_motion(self, motion: Any) -> int:
        """The motion model ``motion`` (4, 8, their strings, or ``None``: 4), or a one-line
        :class:`InvalidParameterError` when it is not a model or this planner does not run
        with it."""
        from gridcover.motion import parse_motion

        m = parse_motion(motion)
        if m not in self.motions:
            raise InvalidParameterError(
                f"planner {self.name} does not run with motion {m} "
                f"(it supports: {', '.join(map(str, self.motions))})"
            )
        return m

    def to_dict(self) -> dict[str, Any]:
        """What a front end shows of the planner, JSON-ready: ``name``, ``summary``,
        ``citation``, ``online``, ``goal``, ``sensors``, ``motions`` and ``params`` (each
        :meth:`ParamSpec.to_dict`).
        The simulator's ``/api/meta`` lists these.

        >>> [p["name"] for p in PLANNERS["lssp"].to_dict()["params"]]
        ['enclosure', 'turn_cost']
        """
        return {
            "name": self.name,
            "summary": self.summary,
            "citation": self.citation,
            "online": self.online,
            "goal": self.goal,
            "sensors": list(self.sensors),
            "motions": list(self.motions),
            "params": [p.to_dict() for p in self.params],
        }


def _boolean(value: Any) -> bool:
    """A boolean parameter from Python or the CLI (true/false, yes/no, 1/0, on/off)."""
    if isinstance(value, bool):
        return value
    text = str(value).strip().lower()
    if text in ("1", "true", "yes", "on"):
        return True
    if text in ("0", "false", "no", "off"):
        return False
    raise ValueError(f"not a boolean: {value!r}")


#: Every registered planner by name, in registration order. Read it; add with :func:`register`.
PLANNERS: dict[str, PlannerSpec] = {}

_NAME_RE = re.compile(r"^[a-z0-9][a-z0-9-]{0,39}$")


def register(spec: PlannerSpec, *, replace: bool = False) -> PlannerSpec:
    """Add ``spec`` to the registry, checked, and return it.

    The name must be new (unless ``replace``), lower-case letters, digits and ``-``; the goal
    ``sense`` or ``visit``; the parameter names unique and every default valid. The planner's
    module is not imported here (:meth:`PlannerSpec.load` does that on first use); run
    :func:`gridcover.planners.check_planner` on it to check its behaviour.

    >>> spec = register(PlannerSpec("demo", "a demo", "nobody (2026)", "gridcover.planners.bsa"))
    >>> "demo" in planner_names(), unregister("demo") is spec
    (True, True)
    """
    if not isinstance(spec, PlannerSpec):
        raise InvalidParameterError(f"register() takes a PlannerSpec, not {type(spec).__name__}")
    if not _NAME_RE.match(spec.name):
        raise InvalidParameterError(
            f"planner name {spec.name!r}: use lower-case letters, digits and '-' (at most 40)"
        )
    if spec.name in PLANNERS and not replace:
        raise InvalidParameterError(f"planner {spec.name!r} is already registered")
    if spec.goal not in ("sense", "visit"):
        raise InvalidParameterError(f"planner {spec.name}: goal must be 'sense' or 'visit'")
    names = [p.name for p in spec.params]
    if len(set(names)) != len(names):
        raise InvalidParameterError(f"planner {spec.name}: a parameter is declared twice")
    spec.resolve_params({})  # every default must pass its own declaration
    PLANNERS[spec.name] = spec
    return spec


def unregister(name: str) -> PlannerSpec:
    """Take the planner ``name`` out of the registry and return its spec."""
    spec = get_planner(name)
    del PLANNERS[name]
    return spec


register(
    PlannerSpec(
        name="tracc",
        summary="TRACC as the paper: serpentine flow path on every other row, shortest-path "
        "detours, final sweep of unchecked cells",
        citation="Thiayagarajan & Balaji (2012), Traversal Algorithm for Complete Coverage, "
        "J. Computer Science 8(12):2032-2041, doi:10.3844/jcssp.2012.2032.2041",
        module="gridcover.planners.tracc",
        motions=(4, 8),
        params=(
            ParamSpec(
                "sweep",
                "nearest",
                "order of the final sweep of unchecked cells: nearest first, or the paper's "
                "list (id) order",
                choices=("nearest", "list"),
            ),
            ParamSpec(
                "skip_sensed",
                False,
                "better than the paper: skip flow cells whose whole footprint is already "
                "sensed (the paper walks to every flow cell)",
                type=_boolean,
            ),
            ParamSpec(
                "replan",
                "auto",
                "how a detour is replanned (the same path every way): a D* Lite repair of its "
                "first search (`repair`), a fresh A* (`search`), or a repair when that search "
                "labelled 2048 cells or more (`auto`)",
                choices=("auto", "repair", "search"),
            ),
        ),
    )
)

register(
    PlannerSpec(
        name="tracc-plus",
        summary="TRACC made short: lanes every third row, only useful steps, short detours "
        "and lane changes, frontier links to the nearest unsensed cell",
        citation="gridcover's design (docs/planners.md), after Thiayagarajan & Balaji (2012), "
        "Traversal Algorithm for Complete Coverage, J. Computer Science 8(12):2032-2041",
        module="gridcover.planners.tracc_plus",
        motions=(4, 8),
        params=(
            ParamSpec(
                "spacing",
                0,
                "rows between lanes; 0: the sensor footprint's height (3 for the cross, "
                "which senses three rows; 2R + 1 for square:R and disc:R)",
                low=0,
                high=41,
                type=int,
            ),
            ParamSpec(
                "look",
                1,
                "cells along a lane looked at for its next useful cell (past obstacles) and "
                "to choose its way",
                low=1,
                high=64,
                type=int,
            ),
            ParamSpec(
                "slack",
                2,
                "extra moves a detour or a lane change may take",
                low=0,
                high=16,
                type=int,
            ),
            ParamSpec(
                "enclosure",
                0,
                "steps of extra travel a frontier link accepts per open side of its goal "
                "(0: the nearest unsensed cell)",
                low=0,
                high=16,
                type=int,
            ),
            ParamSpec(
                "spiral",
                True,
                "off the lanes, step to the first of left, ahead, right that senses something "
                "before a frontier link",
                type=_boolean,
            ),
            ParamSpec(
                "hold",
                5,
                "decisions in corridors (two cells wide or less) in a row before the lanes "
                "stop, and in open space before they start again",
                low=1,
                high=1000,
                type=int,
            ),
            ParamSpec(
                "orientation",
                "auto",
                "lanes along rows, columns, or the longer side",
                choices=("auto", "rows", "columns"),
            ),
        ),
    )
)


register(
    PlannerSpec(
        name="boustrophedon",
        summary="online boustrophedon over every row; at a critical point, the shortest path "
        "to the nearest open cell",
        citation="Acar & Choset (2002), Sensor-based coverage of unknown environments, IJRR "
        "21:345-366; García & González de Santos (2004), Mobile-robot navigation with "
        "complete coverage of unstructured environments, RAS 46:195-204",
        module="gridcover.planners.boustrophedon",
        goal="visit",
    )
)

register(
    PlannerSpec(
        name="bsa",
        summary="Backtracking Spiral Algorithm: spirals keeping covered cells or obstacles on "
        "the left; at a spiral's end, the shortest path to the nearest backtracking point",
        citation="González et al. (2003), BSA: a coverage algorithm, IROS 2003:1679-1684; "
        "González et al. (2005), BSA: a complete coverage algorithm, ICRA 2005:2040-2044",
        module="gridcover.planners.bsa",
        goal="visit",
    )
)

register(
    PlannerSpec(
        name="spiral-stc",
        summary="basic Spiral-STC: a spanning tree of free 2x2 mega-cells, circumnavigated "
        "on the subcells; partially occupied mega-cells are never entered (incomplete by design)",
        citation="Gabriely & Rimon (2001), Spanning-tree based coverage of continuous areas by "
        "a mobile robot, Ann. Math. Artif. Intell. 31:77-98",
        module="gridcover.planners.spiral_stc",
        goal="visit",
        sensor="cross (probes mega-cells)",
        complete=False,
    )
)

register(
    PlannerSpec(
        name="spiral-stc-full",
        summary="Spiral-STC trees on free mega-cells, then nearest-first travel to the free "
        "cells they leave, growing a new tree from every free mega-cell reached",
        citation="Gabriely & Rimon (2003), Competitive on-line coverage of grid environments "
        "by a mobile robot, Computational Geometry 24:197-224",
        module="gridcover.planners.spiral_stc",
        entry="KERNEL_FULL",
        goal="visit",
        sensor="cross (probes mega-cells)",
    )
)

register(
    PlannerSpec(
        name="ccdstar",
        summary="Complete Coverage D*: climb a path transform (distance to the start plus "
        "weighted obstacle discomfort), repaired incrementally as obstacles are sensed",
        citation="Dakulović, Horvatić & Petrović (2011), Complete coverage D* algorithm for "
        "path planning of a floor-cleaning mobile robot, IFAC World Congress 18:5950-5955",
        module="gridcover.planners.ccdstar",
        goal="visit",
        params=(
            ParamSpec(
                "alpha",
                0.2,
                "weight of the obstacle discomfort per step (0: plain distance transform; "
                "used to 0.01)",
                low=0.0,
                high=10.0,
                type=float,
            ),
            ParamSpec(
                "radius",
                2,
                "cells within which a known obstacle or the edge adds discomfort",
                low=1,
                high=8,
                type=int,
            ),
        ),
    )
)

register(
    PlannerSpec(
        name="lsp",
        summary="Linked Spiral Paths: left-reference spirals linked by a constrained inverse "
        "distance transform that prefers enclosed uncovered cells (no isolated leftovers)",
        citation="Choi, Lee, Baek & Oh (2009), Online complete coverage path planning for "
        "mobile robots based on linked spiral paths using constrained inverse distance "
        "transform, IROS 2009:5788-5793",
        module="gridcover.planners.lsp",
        goal="visit",
        params=(
            ParamSpec(
                "enclosure",
                2,
                "steps of extra travel the link accepts per open side of a target "
                "(0: nearest uncovered cell, as BSA)",
                low=0,
                high=16,
                type=int,
            ),
        ),
    )
)

register(
    PlannerSpec(
        name="lssp",
        summary="Linked Smooth Spiral Paths: LSP whose links also count turns (fewest-turn "
        "shortest trips, turn cost in the linking transform)",
        citation="Lee, Baek, Oh & Choi (2010), Complete coverage algorithm based on linked "
        "smooth spiral paths for mobile robots, ICARCV 2010:609-614; Lee, Baek, Oh & Choi "
        "(2011), Smooth coverage path planning and control of mobile robots based on "
        "high-resolution grid map representation, RAS 59(10):801-812",
        module="gridcover.planners.lssp",
        goal="visit",
        params=(
            ParamSpec(
                "enclosure",
                2,
                "steps of extra travel the link accepts per open side of a target",
                low=0,
                high=16,
                type=int,
            ),
            ParamSpec(
                "turn_cost",
                1,
                "steps of extra travel the link accepts per turn saved",
                low=0,
                high=16,
                type=int,
            ),
        ),
    )
)


def planner_names() -> list[str]:
    """The registered planner names, in registry order."""
    return list(PLANNERS)


def get_planner(name: str) -> PlannerSpec:
    """The :class:`PlannerSpec` called ``name``; an error lists the valid names."""
    try:
        return PLANNERS[name]
    except KeyError:
        raise UnknownPlannerError(
            f"unknown planner {name!r} (known: {', '.join(PLANNERS)})"
        ) from None
