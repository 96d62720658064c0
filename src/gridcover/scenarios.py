"""The built-in scenarios: the paper's 11x11 region (Figs. 2-5) and a few more.

The paper's text fixes Fig. 2 (no obstacle) and Fig. 3 (one obstacle at C5) completely.
Figs. 4 and 5 are drawings whose obstacle layouts the text does not list; the layouts here
are **reconstructions** that reproduce every fact the text states — see each scenario's
``notes`` and ``docs/scenarios.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gridcover.errors import UnknownScenarioError
from gridcover.grid import OBSTACLE, Grid

__all__ = ["SCENARIOS", "Scenario", "get_scenario", "scenario_names"]


@dataclass(frozen=True)
class Scenario:
    """A named built-in field."""

    name: str
    title: str
    height: int
    width: int
    obstacles: tuple[int, ...]  # paper ids n of Cn
    start: int = 1
    notes: str = ""

    def grid(self) -> Grid:
        """The scenario's ground truth, with its start."""
        cells = np.zeros((self.height, self.width), np.uint8)
        for n in self.obstacles:
            cells[divmod(n - 1, self.width)] = OBSTACLE
        start = divmod(self.start - 1, self.width)
        return Grid(cells, start=(int(start[0]), int(start[1])), name=self.name)


SCENARIOS: dict[str, Scenario] = {
    s.name: s
    for s in (
        Scenario(
            "paper-fig2",
            "Fig. 2: the flow path on the empty 11x11 region",
            11,
            11,
            (),
            notes="As the paper: no obstacle. TRACC follows the flow path C1..C111, 70 moves.",
        ),
        Scenario(
            "paper-fig3",
            "Fig. 3: avoiding the first obstacle, in C5",
            11,
            11,
            (5,),
            notes="As the paper: one obstacle at C5; the detour is C4 C15 C16 C17 C6.",
        ),
        Scenario(
            "paper-fig4",
            "Fig. 4: actual and diverted paths; C41 enclosed and reported blocked",
            11,
            11,
            (5, 30, 40, 42, 52, 58, 86, 95),
            notes="Reconstruction. The text fixes: the first obstacle is C5; C41 is unchecked "
            "at the end and all its neighbours C30, C40, C42, C52 are unsafe. C58, C86 and "
            "C95 are added so that detours occur on later lanes too.",
        ),
        Scenario(
            "paper-fig5",
            "Fig. 5: a challenging field; C60, C62 swept at the end, C121 discarded",
            11,
            11,
            (49, 51, 59, 63, 71, 73, 110, 120),
            notes="Reconstruction (from PAPER-NOTES). After C111 the unchecked cells are C60, "
            "C62 and C121; C60 and C62 are reachable only through C61, sensed from C50 but "
            "never entered during the lane pass; C121 is enclosed by C110 and C120. It needs "
            "ties in shortest paths to prefer the upward route.",
        ),
    )
}


def scenario_names() -> list[str]:
    """The built-in scenario names."""
    return list(SCENARIOS)


def get_scenario(name: str) -> Scenario:
    """The scenario called ``name``; an error lists the valid names."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise UnknownScenarioError(
            f"unknown scenario {name!r} (known: {', '.join(SCENARIOS)})"
        ) from None
