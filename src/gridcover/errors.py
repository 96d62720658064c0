"""The one exception hierarchy of gridcover.

Bad *input* raises one of these; an algorithmic *outcome* (for example a budget that ran
out) is reported as a :class:`~gridcover.result.CoverageResult` status, never raised.
"""

from __future__ import annotations

__all__ = [
    "GridcoverError",
    "InvalidParameterError",
    "InvalidStartError",
    "MapFormatError",
    "MapTooLargeError",
    "MissingExtraError",
    "PlannerContractError",
    "UnknownPlannerError",
    "UnknownScenarioError",
]


class GridcoverError(Exception):
    """Base class of every error gridcover raises on purpose.

    The message is one line that names the problem (and the file, when there is one); the
    CLI prints it as ``gridcover: error: <message>`` and exits with status 2.
    """


class MapFormatError(GridcoverError, ValueError):
    """A map file or array that cannot be read as a grid."""


class MapTooLargeError(MapFormatError):
    """A map over a size limit the caller set (pixels of an image, cells of the grid)."""


class InvalidStartError(GridcoverError, ValueError):
    """A start cell outside the grid, on an obstacle, or outside the area."""


class UnknownPlannerError(GridcoverError, KeyError):
    """A planner name that is not in the registry."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class UnknownScenarioError(GridcoverError, KeyError):
    """A scenario name that is not built in."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class InvalidParameterError(GridcoverError, ValueError):
    """A planner parameter with an unknown name or a value out of its declared range."""


class MissingExtraError(GridcoverError, ImportError):
    """A feature whose optional dependencies (a pip extra) are not installed.

    >>> str(MissingExtraError("web", "gridcover sim", "starlette"))
    "gridcover sim needs the 'web' extra (starlette is not installed): pip install 'gridcover[web]'"
    """

    def __init__(self, extra: str, feature: str, missing: str | None = None) -> None:
        why = f" ({missing} is not installed)" if missing else ""
        super().__init__(
            f"{feature} needs the '{extra}' extra{why}: pip install 'gridcover[{extra}]'"
        )
        self.extra = extra


class PlannerContractError(GridcoverError):
    """A planner that breaks the planner contract (:func:`gridcover.planners.check_planner`);
    the message lists every failure, one a line, each under its check's code."""
