"""The planners: the registry (every planner by name, declared as data, imported lazily) and
the planner contract every one of them must pass.

* :mod:`~gridcover.planners.registry` — :class:`PlannerSpec`, :class:`ParamSpec`,
  :func:`register`, :func:`get_planner`, :func:`planner_names`;
* :mod:`~gridcover.planners.check` — :func:`check_planner`;
* one module per planner (``tracc``, ``boustrophedon``, ``bsa``, ``spiral_stc``,
  ``ccdstar``, ``lsp``, ``lssp``), each holding a :class:`~gridcover.sim.Kernel`; the code they
  share in ``_local`` (local-rule planners), ``_cidt`` (LSP's link) and ``_search/``.
"""

from gridcover.planners.check import CheckReport, check_planner
from gridcover.planners.registry import (
    PLANNERS,
    ParamSpec,
    PlannerSpec,
    get_planner,
    planner_names,
    register,
    unregister,
)

__all__ = [
    "PLANNERS",
    "CheckReport",
    "ParamSpec",
    "PlannerSpec",
    "check_planner",
    "get_planner",
    "planner_names",
    "register",
    "unregister",
]
