"""Figures of results (matplotlib). Consumers of results only: nothing here runs a planner."""

from gridcover.viz.figure import plot_result

__all__ = ["plot_result"]
