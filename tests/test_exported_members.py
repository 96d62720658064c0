"""The public names are frozen: a name joins (or leaves) ``__all__`` only with this test.

Like httpx's ``test_exported_members.py``. Adding a public name is a decision: add it to
the list here in the same change, and to the CHANGELOG.
"""

from __future__ import annotations

import types

import gridcover
import gridcover.io

GRIDCOVER = [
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

GRIDCOVER_IO = [
    "load_files",
    "load_map",
    "parse_text",
    "read_image",
    "read_movingai",
    "read_ros",
    "read_text",
    "save_map",
    "write_movingai",
    "write_ros",
    "write_text",
]


def test_gridcover_all_is_exactly_the_public_names():
    assert gridcover.__all__ == GRIDCOVER
    for name in gridcover.__all__:
        assert hasattr(gridcover, name), name


def test_everything_public_in_gridcover_is_in_all():
    """A name imported into ``gridcover/__init__.py`` is public only through ``__all__``
    (submodules aside)."""
    public = {
        k
        for k, v in vars(gridcover).items()
        if not k.startswith("_") and not isinstance(v, types.ModuleType)
    }
    assert public == set(GRIDCOVER) - {"__version__"}


def test_gridcover_io_all_is_exactly_the_public_names():
    assert gridcover.io.__all__ == GRIDCOVER_IO
    for name in gridcover.io.__all__:
        assert callable(getattr(gridcover.io, name)), name
