"""gridcover — complete-coverage path planning on grids whose obstacles are discovered on the way.

>>> import numpy as np, gridcover
>>> r = gridcover.cover(np.zeros((11, 11), bool), planner="tracc")
>>> r.metrics["moves"], gridcover.verify(np.zeros((11, 11), bool), r).ok
(70, True)
"""

from gridcover.api import cover
from gridcover.errors import (
    GridcoverError,
    InvalidParameterError,
    InvalidStartError,
    MapFormatError,
    MapTooLargeError,
    UnknownPlannerError,
    UnknownScenarioError,
)
from gridcover.grid import FREE, OBSTACLE, OUTSIDE, Grid, as_grid, cell_id, parse_cell
from gridcover.io.text import read_text, write_text
from gridcover.planners import PlannerSpec, get_planner, planner_names
from gridcover.result import CoverageResult, read_result
from gridcover.scenarios import get_scenario, scenario_names
from gridcover.verify import Verdict, verify

__version__ = "0.1.0"

__all__ = [
    "FREE",
    "OBSTACLE",
    "OUTSIDE",
    "CoverageResult",
    "Grid",
    "GridcoverError",
    "InvalidParameterError",
    "InvalidStartError",
    "MapFormatError",
    "MapTooLargeError",
    "PlannerSpec",
    "UnknownPlannerError",
    "UnknownScenarioError",
    "Verdict",
    "__version__",
    "as_grid",
    "cell_id",
    "cover",
    "get_planner",
    "get_scenario",
    "parse_cell",
    "planner_names",
    "read_result",
    "read_text",
    "scenario_names",
    "verify",
    "write_text",
]
