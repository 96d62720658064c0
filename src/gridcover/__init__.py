"""gridcover — complete-coverage path planning on grids whose obstacles are discovered on the way.

>>> import numpy as np, gridcover
>>> r = gridcover.cover(np.zeros((11, 11), bool), planner="tracc")
>>> r.metrics["moves"], gridcover.verify(np.zeros((11, 11), bool), r).ok
(70, True)

A map file (text, MovingAI, ROS map_server YAML, image) is read with :func:`load_map`, and
:func:`cell_to_world` / :func:`world_to_cell` convert between cells and its world frame
(``docs/coordinates.md``).
"""

from gridcover.api import cover, warmup
from gridcover.errors import (
    GridcoverError,
    InvalidParameterError,
    InvalidStartError,
    MapFormatError,
    MapTooLargeError,
    UnknownPlannerError,
    UnknownScenarioError,
)
from gridcover.grid import (
    FREE,
    OBSTACLE,
    OUTSIDE,
    Grid,
    as_grid,
    cell_id,
    cell_to_world,
    parse_cell,
    world_to_cell,
)
from gridcover.io import load_map, save_map
from gridcover.io.text import read_text, write_text
from gridcover.mission import Mission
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
    "Mission",
    "PlannerSpec",
    "UnknownPlannerError",
    "UnknownScenarioError",
    "Verdict",
    "__version__",
    "as_grid",
    "cell_id",
    "cell_to_world",
    "cover",
    "get_planner",
    "get_scenario",
    "load_map",
    "parse_cell",
    "planner_names",
    "read_result",
    "read_text",
    "save_map",
    "scenario_names",
    "verify",
    "warmup",
    "world_to_cell",
    "write_text",
]
