"""How the agent moves on the grid: the motion models and the one direction table.

**Motion models** (:func:`parse_motion`): ``4``, the paper's, a move goes to one of the four
cardinal neighbours; ``8``, a move may also go to a diagonal neighbour, but only when both
cells beside the diagonal are known free (no corner cutting, as MovingAI's octile maps
define it). A diagonal move counts as one move and √2 of length. Without
corner cutting every diagonal step has a 4-connected way round it, so both models reach
the same cells; motion 8 only makes the way shorter.

Two conventions name the cardinal neighbours, and both are defined here once:

* **Headings**, for planners that keep one (the spirals, LSSP's turns): clockwise from east,
  :data:`EAST` = 0 (the grid's +column), :data:`SOUTH` = 1 (+row), :data:`WEST` = 2,
  :data:`NORTH` = 3. Turning right is ``+1`` modulo 4, left ``+3``. :data:`DR` and :data:`DC`
  give a heading's row and column step.
* **The tie-break order** of every search and local choice: among equal options, the
  neighbour with the smallest paper id first — up, left, right, down
  (:data:`TIE_ORDER`, as headings: north, west, east, south). :func:`neighbour4` walks it.

Cells are flat indices ``row * w + col`` (``docs/coordinates.md``).
"""

from __future__ import annotations

from gridcover._jit import jit_noalloc

__all__ = [
    "DC",
    "DR",
    "EAST",
    "MOTIONS",
    "NORTH",
    "SOUTH",
    "TIE_DC",
    "TIE_DR",
    "TIE_ORDER",
    "WEST",
    "diagonal_sides",
    "heading_of",
    "is_step",
    "neighbour",
    "neighbour4",
    "neighbour_rc",
    "offset",
    "parse_motion",
]

#: The motion models: 4 (cardinal steps) and 8 (also diagonal steps, no corner cutting).
MOTIONS = (4, 8)


def parse_motion(value: object) -> int:
    """The motion model ``value`` (``4``, ``8``, or their strings; ``None``: 4), or a
    one-line :class:`~gridcover.errors.InvalidParameterError` naming the valid values.

    >>> parse_motion("8"), parse_motion(None)
    (8, 4)
    """
    from gridcover.errors import InvalidParameterError

    if value is None:
        return 4
    try:
        m = int(str(value).strip()) if not isinstance(value, bool) else -1
    except ValueError:
        m = -1
    if m not in MOTIONS:
        raise InvalidParameterError(
            f"unknown motion {value!r}: use 4 (cardinal steps) or 8 (also diagonal steps)"
        )
    return m


EAST = 0
SOUTH = 1
WEST = 2
NORTH = 3
#: Row and column step of each heading (east, south, west, north).
DR = (0, 1, 0, -1)
DC = (1, 0, -1, 0)
#: The tie-break order up, left, right, down, as headings.
TIE_ORDER = (NORTH, WEST, EAST, SOUTH)
#: Row and column step of each neighbour in the tie-break order.
TIE_DR = (-1, 0, 0, 1)
TIE_DC = (0, -1, 1, 0)


@jit_noalloc
def neighbour4(h: int, w: int, i: int, k: int) -> int:
    """The ``k``-th 4-neighbour of flat cell ``i`` in the tie-break order (0 up, 1 left,
    2 right, 3 down), or -1 if it is off the grid."""
    if k == 0:
        return i - w if i >= w else -1
    if k == 1:
        return i - 1 if i % w != 0 else -1
    if k == 2:
        return i + 1 if i % w != w - 1 else -1
    return i + w if i + w < h * w else -1


@jit_noalloc
def neighbour_rc(h: int, w: int, i: int, r: int, c: int, k: int) -> int:
    """:func:`neighbour4` of cell ``i`` at row ``r``, column ``c`` (known to the caller, which
    saves the division): the ``k``-th 4-neighbour in the tie-break order, or -1."""
    if k == 0:
        return i - w if r > 0 else -1
    if k == 1:
        return i - 1 if c > 0 else -1
    if k == 2:
        return i + 1 if c < w - 1 else -1
    return i + w if r < h - 1 else -1


@jit_noalloc
def neighbour(h: int, w: int, i: int, heading: int) -> int:
    """The cell one step from ``i`` along ``heading``, or -1 off the grid."""
    r = i // w
    c = i - r * w
    if heading == EAST:
        return i + 1 if c < w - 1 else -1
    if heading == SOUTH:
        return i + w if r < h - 1 else -1
    if heading == WEST:
        return i - 1 if c > 0 else -1
    return i - w if r > 0 else -1


@jit_noalloc
def offset(w: int, heading: int) -> int:
    """The flat offset of one move along ``heading``."""
    if heading == EAST:
        return 1
    if heading == SOUTH:
        return w
    if heading == WEST:
        return -1
    return -w


@jit_noalloc
def heading_of(w: int, frm: int, to: int) -> int:
    """The heading of the move from ``frm`` to its 4-neighbour ``to``."""
    d = to - frm
    if d == 1:
        return EAST
    if d == w:
        return SOUTH
    if d == -1:
        return WEST
    return NORTH


@jit_noalloc
def is_step(w: int, frm: int, to: int) -> bool:
    """Whether ``to`` is a 4-neighbour of ``frm`` (both on a grid ``w`` cells wide)."""
    d = to - frm
    return bool(d == w or d == -w or (d == 1 and to % w != 0) or (d == -1 and frm % w != 0))


@jit_noalloc
def diagonal_sides(w: int, frm: int, to: int) -> tuple[int, int]:
    """The two cells beside the step from ``frm`` to ``to`` when it is a diagonal step (its
    row and its column each change by one), else ``(-1, -1)``. ``(frm's row, to's column)``
    first, then ``(to's row, frm's column)``."""
    rf = frm // w
    rt = to // w
    dr = rt - rf
    dc = (to - rt * w) - (frm - rf * w)
    if (dr == 1 or dr == -1) and (dc == 1 or dc == -1):
        return frm + dc, frm + dr * w
    return -1, -1
