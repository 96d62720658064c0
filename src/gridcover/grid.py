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
    "Components",
    "Grid",
    "as_grid",
    "cell_id",
    "cell_to_world",
    "coarsen",
    "parse_cell",
    "world_to_cell",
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


@dataclass(frozen=True)
class Components:
    """The 4-connected components of a grid's free cells (:meth:`Grid.components`).

    Attributes
    ----------
    count
        How many components there are (0 on a grid with no free cell).
    sizes
        The cells of each component, in label order: by each component's first cell in
        row-major order.
    largest
        The size of the largest component (0 with no free cell).
    top_left
        The largest component's cell nearest the top-left corner: smallest ``row + col``,
        then smallest row. When several components are the largest, the first in label
        order. ``None`` with no free cell.
    """

    count: int
    sizes: tuple[int, ...]
    largest: int
    top_left: Cell | None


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
        largest 4-connected free component (:meth:`components`). Raises
        :class:`InvalidStartError` on a grid with no free cell.
        """
        if self.start is not None:
            return self.check_start(self.start)
        if self.cells[0, 0] == FREE:
            return 0, 0
        top_left = self.components().top_left
        if top_left is None:
            raise InvalidStartError(f"{self.name}: the grid has no free cell to start from")
        return top_left

    def components(self) -> Components:
        """The 4-connected components of the free cells, and where the largest one starts.

        >>> g = Grid(np.array([[1, 0, 1], [0, 1, 0], [0, 1, 0]], np.uint8))
        >>> g.components()
        Components(count=3, sizes=(1, 2, 2), largest=2, top_left=(1, 0))
        """
        lab, sizes, big = self._labelled()
        if big == 0:
            return Components(count=0, sizes=(), largest=0, top_left=None)
        rows, cols = np.nonzero(lab == big)
        k = int(np.lexsort((rows, rows + cols))[0])
        return Components(
            count=len(sizes),
            sizes=tuple(sizes.tolist()),
            largest=int(sizes[big - 1]),
            top_left=(int(rows[k]), int(cols[k])),
        )

    def largest_component(self) -> NDArray[np.bool_]:
        """The cells of the largest 4-connected free component, as :meth:`components` picks
        it (the first in label order on a tie); all false on a grid with no free cell.

        >>> Grid(np.array([[0, 1, 0], [1, 1, 0]], np.uint8)).largest_component().astype(int)
        array([[0, 0, 1],
               [0, 0, 1]])
        """
        lab, _, big = self._labelled()
        return lab == big if big else np.zeros(self.shape, bool)

    def _labelled(self) -> tuple[NDArray[np.int32], NDArray[np.int64], int]:
        """The free cells' component labels, each component's size, the largest's label (0:
        none)."""
        from scipy import ndimage

        lab, n = ndimage.label(self.cells == FREE)
        if n == 0:
            return lab, np.zeros(0, np.int64), 0
        sizes = np.bincount(lab.ravel())[1:]
        return lab, sizes, int(np.argmax(sizes)) + 1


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


def coarsen(grid: Grid, k: int) -> Grid:
    """``grid`` in blocks of ``k`` x ``k`` cells, the robot's cell size.

    The last row and column of blocks are padded with outside. A block is free only if every
    cell of it is free (a demining robot must never be told a half-occupied cell is clear),
    an obstacle if any cell is one, and outside otherwise. The resolution is multiplied by
    ``k``; the origin moves down by the padding rows, so that every coarse cell keeps the
    world position of the cells it covers.
    """
    if k == 1:
        return grid
    h, w = grid.shape
    hh, ww = -(-h // k), -(-w // k)
    pad = np.full((hh * k, ww * k), OUTSIDE, np.uint8)
    pad[:h, :w] = grid.cells
    blocks = pad.reshape(hh, k, ww, k)
    out = np.full((hh, ww), OUTSIDE, np.uint8)
    out[(blocks == OBSTACLE).any(axis=(1, 3))] = OBSTACLE
    out[(blocks == FREE).all(axis=(1, 3))] = FREE
    origin = grid.origin
    res = grid.resolution
    if origin is not None and res is not None:
        import math

        drop = (hh * k - h) * res  # the padding rows lie below the map's lower edge
        ox, oy, yaw = origin
        origin = (ox + drop * math.sin(yaw), oy - drop * math.cos(yaw), yaw)
    start = None
    if grid.start is not None:
        start = (grid.start[0] // k, grid.start[1] // k)
        if out[start] != FREE:
            start = None
    return Grid(
        out,
        start=start,
        name=grid.name,
        resolution=None if res is None else res * k,
        origin=origin,
        meta={**grid.meta, "cell_pixels": k},
    )


def _frame(grid: Grid) -> tuple[float, float, float, float]:
    res = grid.resolution if grid.resolution is not None else 1.0
    ox, oy, yaw = grid.origin if grid.origin is not None else (0.0, 0.0, 0.0)
    return res, ox, oy, yaw


def cell_to_world(cells: ArrayLike, grid: Grid) -> NDArray[np.float64]:
    """World ``(x, y)`` of the centres of ``(row, col)`` cells, ROS map_server's frame.

    ``x = origin_x + (col + 0.5) * res`` and ``y = origin_y + (H - row - 0.5) * res``, rotated
    by the origin's yaw about the origin. Without a resolution and origin (text and MovingAI
    maps) the cell size is 1 and the origin (0, 0, 0).

    >>> g = Grid(np.zeros((2, 3), np.uint8), resolution=0.5, origin=(10.0, 20.0, 0.0))
    >>> cell_to_world([(0, 0), (1, 2)], g).tolist()
    [[10.25, 20.75], [11.25, 20.25]]
    """
    import math

    res, ox, oy, yaw = _frame(grid)
    rc = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
    lx = (rc[:, 1] + 0.5) * res
    ly = (grid.height - rc[:, 0] - 0.5) * res
    c, s = math.cos(yaw), math.sin(yaw)
    return np.stack([ox + c * lx - s * ly, oy + s * lx + c * ly], axis=1)


def world_to_cell(xy: ArrayLike, grid: Grid) -> NDArray[np.int64]:
    """The ``(row, col)`` cells containing world points ``(x, y)``: the inverse of
    :func:`cell_to_world` (points on a cell's edge go to the cell above/right).

    >>> g = Grid(np.zeros((2, 3), np.uint8), resolution=0.5, origin=(10.0, 20.0, 0.0))
    >>> world_to_cell([(10.25, 20.75), (11.25, 20.25)], g).tolist()
    [[0, 0], [1, 2]]
    """
    import math

    res, ox, oy, yaw = _frame(grid)
    p = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    dx, dy = p[:, 0] - ox, p[:, 1] - oy
    c, s = math.cos(yaw), math.sin(yaw)
    lx = c * dx + s * dy
    ly = -s * dx + c * dy
    col = np.floor(lx / res)
    row = grid.height - 1 - np.floor(ly / res)
    return np.stack([row, col], axis=1).astype(np.int64)
