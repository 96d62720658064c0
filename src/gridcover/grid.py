"""The ground truth: an immutable occupancy array of free, obstacle and outside cells.

Conventions (see ``docs/coordinates.md``): a cell is ``(row, col)``, 0-based, row 0 at the
top. The paper's id of a cell is ``Cn`` with ``n = row * W + col + 1``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gridcover.errors import InvalidStartError, MapFormatError

__all__ = [
    "FREE",
    "OBSTACLE",
    "OUTSIDE",
    "Cell",
    "Grid",
    "as_grid",
    "cell_id",
    "parse_cell",
]

#: Cell kinds of the ground truth (``Grid.cells`` values).
FREE: int = 0
OBSTACLE: int = 1
OUTSIDE: int = 2

Cell = tuple[int, int]

_ID_RE = re.compile(r"^[Cc](\d+)$")


def cell_id(cell: Cell | NDArray[Any], width: int) -> str:
    """The paper's id ``Cn`` of ``cell`` on a grid ``width`` cells wide.

    >>> cell_id((0, 0), 11), cell_id((3, 7), 11)
    ('C1', 'C41')
    """
    r, c = int(cell[0]), int(cell[1])
    return f"C{r * width + c + 1}"


def parse_cell(text: str, shape: tuple[int, int]) -> Cell:
    """Parse ``"R,C"`` or a paper id ``"Cn"`` into a ``(row, col)`` cell of ``shape``.

    Raises :class:`InvalidStartError` when the text is malformed or the cell is off the grid.

    >>> parse_cell("C41", (11, 11)), parse_cell("3,7", (11, 11))
    ((3, 7), (3, 7))
    """
    h, w = shape
    s = text.strip()
    m = _ID_RE.match(s)
    if m:
        n = int(m.group(1))
        if not 1 <= n <= h * w:
            raise InvalidStartError(f"cell {s} is not on the {h}x{w} grid (ids run C1..C{h * w})")
        return divmod(n - 1, w)
    parts = s.split(",")
    if len(parts) != 2:
        raise InvalidStartError(f"cell {text!r} is neither 'ROW,COL' nor a paper id like 'C1'")
    try:
        r, c = int(parts[0]), int(parts[1])
    except ValueError:
        raise InvalidStartError(f"cell {text!r}: ROW and COL must be integers") from None
    if not (0 <= r < h and 0 <= c < w):
        raise InvalidStartError(f"cell ({r}, {c}) is outside the {h}x{w} grid")
    return r, c


@dataclass(frozen=True, eq=False)
class Grid:
    """A rectangular ground-truth grid.

    Parameters
    ----------
    cells
        2-D ``uint8`` array of :data:`FREE`, :data:`OBSTACLE` and :data:`OUTSIDE`. It is
        copied and made read-only.
    start
        The start the map file named, if any.
    name
        Where the grid came from (a file name or a scenario), for messages.
    resolution, origin
        Metres per cell and the ROS ``origin`` ``(x, y, yaw)`` of the lower-left cell, when the
        map has a world frame.

    Examples
    --------
    >>> g = Grid(np.zeros((2, 3), np.uint8))
    >>> g.shape, g.free_count
    ((2, 3), 6)
    """

    cells: NDArray[np.uint8]
    start: Cell | None = None
    name: str = "<array>"
    resolution: float | None = None
    origin: tuple[float, float, float] | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        a = np.asarray(self.cells)
        if a.ndim != 2 or a.shape[0] == 0 or a.shape[1] == 0:
            raise MapFormatError(
                f"{self.name}: a grid must be a non-empty 2-D array, got shape {a.shape}"
            )
        if a.dtype != np.uint8:
            a = a.astype(np.uint8)
        if a.size and int(a.max()) > OUTSIDE:
            raise MapFormatError(
                f"{self.name}: cell values must be 0 (free), 1 (obstacle) or 2 (outside)"
            )
        a = np.array(a, dtype=np.uint8, order="C", copy=True)
        a.setflags(write=False)
        object.__setattr__(self, "cells", a)
        if self.start is not None:
            object.__setattr__(self, "start", (int(self.start[0]), int(self.start[1])))

    @property
    def shape(self) -> tuple[int, int]:
        h, w = self.cells.shape
        return int(h), int(w)

    @property
    def height(self) -> int:
        return self.shape[0]

    @property
    def width(self) -> int:
        return self.shape[1]

    @property
    def size(self) -> int:
        return int(self.cells.size)

    @property
    def free_count(self) -> int:
        return int(np.count_nonzero(self.cells == FREE))

    @property
    def obstacle_count(self) -> int:
        return int(np.count_nonzero(self.cells == OBSTACLE))

    @property
    def outside_count(self) -> int:
        return int(np.count_nonzero(self.cells == OUTSIDE))

    def cell_id(self, cell: Cell | NDArray[Any]) -> str:
        """The paper's id ``Cn`` of ``cell`` on this grid."""
        return cell_id(cell, self.width)

    def check_start(self, start: Cell) -> Cell:
        """Return ``start`` as ints; raise :class:`InvalidStartError` if it cannot start a run."""
        r, c = int(start[0]), int(start[1])
        h, w = self.shape
        if not (0 <= r < h and 0 <= c < w):
            raise InvalidStartError(f"start ({r}, {c}) is outside the {h}x{w} grid")
        kind = int(self.cells[r, c])
        if kind == OBSTACLE:
            raise InvalidStartError(f"start ({r}, {c}) = {self.cell_id((r, c))} is an obstacle")
        if kind == OUTSIDE:
            raise InvalidStartError(
                f"start ({r}, {c}) = {self.cell_id((r, c))} is outside the area"
            )
        return r, c

    def default_start(self) -> Cell:
        """The start used when none is given.

        The map's own start if it names one; else C1 = ``(0, 0)`` if free; else the free cell
        nearest the top-left corner (smallest ``row + col``, then smallest row) within the
        largest 4-connected free component. Raises :class:`InvalidStartError` on a grid with
        no free cell.
        """
        if self.start is not None:
            return self.check_start(self.start)
        if self.cells[0, 0] == FREE:
            return 0, 0
        from scipy import ndimage

        free = self.cells == FREE
        if not free.any():
            raise InvalidStartError(f"{self.name}: the grid has no free cell to start from")
        lab, _ = ndimage.label(free)
        sizes = np.bincount(lab.ravel())
        sizes[0] = 0
        big = int(np.argmax(sizes))
        rows, cols = np.nonzero(lab == big)
        order = np.lexsort((rows, rows + cols))
        k = int(order[0])
        return int(rows[k]), int(cols[k])


def as_grid(grid: Grid | ArrayLike, name: str = "<array>") -> Grid:
    """Coerce ``grid`` to a :class:`Grid`.

    A numpy 2-D array is read as occupancy: ``0``/``False`` free, anything else an obstacle.
    """
    if isinstance(grid, Grid):
        return grid
    a = np.asarray(grid)
    if a.ndim != 2:
        raise MapFormatError(f"{name}: a grid must be 2-D, got an array of shape {a.shape}")
    if a.dtype == object or not (np.issubdtype(a.dtype, np.number) or a.dtype == np.bool_):
        raise MapFormatError(f"{name}: a grid array must be numeric or boolean, got {a.dtype}")
    cells = (a != 0).astype(np.uint8)
    return Grid(cells, name=name)
