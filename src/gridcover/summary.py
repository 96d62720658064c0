"""Text reports of a run and of a map: the lines ``gridcover run`` and ``gridcover info`` print.

Each function returns the report as a list of lines (no trailing newlines), so the CLI only
echoes them and other front ends can show the same text.

>>> import gridcover
>>> from gridcover.summary import choose_start, run_report
>>> g = gridcover.get_scenario("paper-fig2").grid()
>>> start, how = choose_start(g)
>>> r = gridcover.cover(g, start=start)
>>> run_report(r, gridcover.verify(g, r), source="scenario paper-fig2", how=how)[2]
"start: C1 = (0,0) [the map's start]"
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any, Literal

from gridcover.grid import Cell, Grid

if TYPE_CHECKING:
    from gridcover.result import CoverageResult
    from gridcover.verify import Verdict

__all__ = [
    "ID_LIST_MAX_CELLS",
    "IdStyle",
    "choose_start",
    "format_cells",
    "map_report",
    "run_report",
]

#: Grids of at most this many cells have their whole traversal listed.
ID_LIST_MAX_CELLS = 400

IdStyle = Literal["paper", "rc"]


def format_cells(cells: Iterable[Any], width: int, style: IdStyle = "paper") -> str:
    """``(row, col)`` cells as space-separated paper ids ``Cn`` or as ``(row,col)``.

    >>> format_cells([(0, 0), (3, 7)], 11), format_cells([(0, 0), (3, 7)], 11, "rc")
    ('C1 C41', '(0,0) (3,7)')
    """
    if style == "paper":
        return " ".join(f"C{int(r) * width + int(c) + 1}" for r, c in cells)
    return " ".join(f"({int(r)},{int(c)})" for r, c in cells)


def choose_start(grid: Grid, given: Cell | None = None) -> tuple[Cell, str]:
    """The start of a run on ``grid`` and how it was chosen, as the run report says it.

    ``given`` is checked (:meth:`Grid.check_start`) and reported as ``given``; without it
    the start is :meth:`Grid.default_start`: the map's start, C1, or the cell nearest the
    top-left corner in the largest free component.

    >>> import numpy as np
    >>> choose_start(Grid(np.array([[1, 0], [0, 0]], np.uint8)))
    ((0, 1), 'nearest the top-left corner in the largest free component')
    """
    if given is not None:
        return grid.check_start(given), "given"
    s = grid.default_start()
    if grid.start is not None:
        how = "the map's start"
    elif s == (0, 0):
        how = "C1"
    else:
        how = "nearest the top-left corner in the largest free component"
    return s, how


def run_report(
    result: CoverageResult,
    verdict: Verdict,
    *,
    source: str,
    how: str,
    ids: IdStyle = "paper",
    quiet: bool = False,
) -> list[str]:
    """The report of a run: what ``gridcover run`` prints before it writes any file.

    Lines: the map (``source``, its size and cell counts), its world frame if it has one,
    the planner and its parameters, the start (``how``: from :func:`choose_start`), the
    traversal (listed when the grid has at most :data:`ID_LIST_MAX_CELLS` cells, else
    counted), the obstacles found, the cells not scanned (blocked ones marked), then the
    status and metrics and the verifier's ``verdict``. ``quiet`` keeps the last two only.
    Cells are paper ids or ``(row,col)`` by ``ids``; long lists are cut after 200 cells (20
    on grids of more than 100 x :data:`ID_LIST_MAX_CELLS` cells) with `` ...``.
    """
    grid = result.grid
    h, w = grid.shape
    m = result.metrics
    lines: list[str] = []
    if not quiet:
        lines.append(
            f"map: {source} ({h}x{w}, {grid.free_count} free, {grid.obstacle_count} obstacles"
            + (f", {grid.outside_count} outside" if grid.outside_count else "")
            + ")"
        )
        if grid.resolution is not None:
            k = grid.meta.get("cell_pixels")
            lines.append(
                f"frame: {grid.resolution:g} m a cell, origin {tuple(grid.origin or ())}"
                + (f" (coarsened {k}x{k})" if k else "")
            )
        lines.append(f"planner: {result.planner}" + (f" {result.params}" if result.params else ""))
        s = result.start
        lines.append(
            f"start: {format_cells([s], w, ids)} = ({s[0]},{s[1]}){_world(grid, s)} [{how}]"
        )
        if result.clearance > 0:
            metres = (
                f"{result.clearance * grid.resolution:g} m = "
                if grid.resolution is not None
                else ""
            )
            lines.append(
                f"clearance: robot radius {metres}{result.clearance:g} cells; the path keeps its "
                "centre that far from every obstacle"
            )
        e = result.end_point
        if e is not None:
            reached = "reached" if result.stats.get("end_reached") else "NOT reached"
            at = f"{format_cells([e], w, ids)} = ({e[0]},{e[1]}){_world(grid, e)}"
            lines.append(f"end point: {at}, {reached}")
        if h * w <= ID_LIST_MAX_CELLS:
            lines.append(
                f"traversal ({len(result.path)} cells): {format_cells(result.path, w, ids)}"
            )
        else:
            lines.append(f"traversal: {len(result.path)} cells (list them with --json)")
        listed = 200 if h * w <= 100 * ID_LIST_MAX_CELLS else 20  # cells named per list
        found = result.obstacles_found
        lines.append(
            f"obstacles found ({len(found)}): "
            + (format_cells(found[:listed], w, ids) or "none")
            + (" ..." if len(found) > listed else "")
        )
        uns = result.unsensed
        if len(uns):
            blocked = {(int(r), int(c)) for r, c in result.blocked}
            named = [
                format_cells([u], w, ids)
                + (" (blocked)" if (int(u[0]), int(u[1])) in blocked else "")
                for u in uns[:listed]
            ]
            why = f"{len(blocked)} blocked"
            if result.clearance > 0:
                from gridcover.clearance import band

                near = int(band(grid.cells, result.clearance)[uns[:, 0], uns[:, 1]].sum())
                why += f", {near} in the clearance band out of the sensor's reach"
            lines.append(
                f"not scanned ({len(uns)}, {why}): "
                + " ".join(named)
                + (" ..." if len(uns) > listed else "")
            )
        else:
            lines.append("not scanned: none")
        if m.get("interior_obstacles"):
            lines.append(
                f"interior obstacle cells: {m['interior_obstacles']} (no reachable cell touches "
                "them, so nobody could sense them; not listed above)"
            )
    st = result.stats
    if "faults" in st:  # a simulated faulty sensor (gridcover.faults)
        lines.append(
            f"faults ({st['faults']}): {st['faults_asked']} readings asked, "
            f"{st['faults_missed']} missed (asked again), {st['faults_flipped']} flipped — "
            f"{st['faults_false_obstacles']} free cells read as obstacles (kept: the obstacle "
            f"wins), {st['faults_flipped_free']} obstacles read as free ({st['faults_reread']} "
            f"re-read, {st['faults_failed_moves']} failed moves, "
            f"{st['faults_uncorrected']} never corrected)"
        )
    moves = f"moves {m['moves']}, turns {m['turns']}"
    if getattr(result, "motion", 4) == 8:  # diagonal steps: their length, turns in 45° units
        moves = f"moves {m['moves']} (length {m['length']:.1f}), turns {m['turns']} × 45°"
    lines.append(
        f"status: {result.status}; {moves}, visited {m['visited']}, "
        f"revisits {m['revisits']}, sensed {m['sensed']}, "
        f"sensing coverage {m['coverage']:.2%}, visit coverage {m['visit_coverage']:.2%}, "
        f"flow redundancy {m['flow_redundancy']:.2%}, {m['seconds'] * 1000:.1f} ms"
    )
    lines.append(f"verifier: {verdict}")
    return lines


def _world(grid: Grid, cell: Cell) -> str:
    """`` = world (x, y)`` for a map with a world frame, else ''."""
    if grid.resolution is None:
        return ""
    from gridcover.grid import cell_to_world

    x, y = cell_to_world([cell], grid)[0]
    return f" = world ({x:.3f}, {y:.3f})"


def map_report(grid: Grid, source: str) -> list[str]:
    """The description of a map that ``gridcover info`` prints: ``source``, the size, the
    world frame and coarsening if any, the cell counts, and the 4-connected free components
    (:meth:`Grid.components`) with the largest one's size and top-left cell.

    >>> import numpy as np
    >>> for line in map_report(Grid(np.array([[1, 0, 1], [0, 1, 0]], np.uint8)), "m.txt"):
    ...     print(line)
    map: m.txt
    size: 2 rows x 3 columns = 6 cells
    cells: 3 free, 3 obstacle, 0 outside
    reachable components (4-connected free): 3
    largest: 1 cells; its cell nearest the top-left is (0,1)
    """
    h, w = grid.shape
    lines = [f"map: {source}", f"size: {h} rows x {w} columns = {grid.size} cells"]
    if grid.resolution is not None:
        lines.append(f"resolution: {grid.resolution:g} m a cell; origin (x, y, yaw) {grid.origin}")
    if grid.meta.get("cell_pixels"):
        lines.append(
            f"coarsened: {grid.meta['cell_pixels']}x{grid.meta['cell_pixels']} map cells a cell"
        )
    lines.append(
        f"cells: {grid.free_count} free, {grid.obstacle_count} obstacle, "
        f"{grid.outside_count} outside"
    )
    comps = grid.components()
    lines.append(f"reachable components (4-connected free): {comps.count}")
    if comps.top_left is not None:
        r, c = comps.top_left
        lines.append(f"largest: {comps.largest} cells; its cell nearest the top-left is ({r},{c})")
    return lines
