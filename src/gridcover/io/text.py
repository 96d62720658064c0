"""The text map format (``docs/formats.md``).

One grid row per line: ``.`` free, ``#`` obstacle, ``S`` the start (free, at most one),
``?`` outside the area. Lines starting with ``;`` are comments. A final newline is optional,
CRLF line ends are accepted, blank lines at the end are ignored; every other line must have
the same length.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gridcover.errors import MapFormatError
from gridcover.grid import FREE, OBSTACLE, OUTSIDE, Cell, Grid

__all__ = ["MAX_TEXT_BYTES", "parse_text", "read_text", "write_text"]

#: Largest text map read (bytes): 1 GiB, i.e. about 10⁹ cells.
MAX_TEXT_BYTES = 1 << 30

_LUT = np.full(256, 255, np.uint8)
_LUT[ord(".")] = FREE
_LUT[ord("S")] = FREE
_LUT[ord("#")] = OBSTACLE
_LUT[ord("?")] = OUTSIDE


def parse_text(data: bytes, name: str = "<text>") -> Grid:
    """Parse the bytes of a text map into a :class:`Grid`; :class:`MapFormatError` if bad."""
    if not data.strip():
        raise MapFormatError(f"{name}: the map is empty")
    if b"\x00" in data:
        raise MapFormatError(f"{name}: binary data, not a text map")
    lines = data.replace(b"\r\n", b"\n").split(b"\n")
    rows = [ln for ln in lines if not ln.startswith(b";")]
    while rows and not rows[-1].strip():
        rows.pop()
    if not rows:
        raise MapFormatError(f"{name}: the map has no rows")
    width = len(rows[0])
    for i, row in enumerate(rows):
        if len(row) != width:
            raise MapFormatError(
                f"{name}: not rectangular: row {i + 1} has {len(row)} cells, row 1 has {width}"
            )
    if width == 0:
        raise MapFormatError(f"{name}: the first row is empty")
    raw = np.frombuffer(b"".join(rows), dtype=np.uint8).reshape(len(rows), width)
    cells = _LUT[raw]
    bad = cells == 255
    if bad.any():
        r, c = (int(x) for x in np.argwhere(bad)[0])
        b = int(raw[r, c])
        shown = f"character {chr(b)!r}" if 32 <= b < 127 else f"byte 0x{b:02x}"
        raise MapFormatError(
            f"{name}: unknown {shown} at row {r + 1}, column {c + 1} "
            "(use . free, # obstacle, S start, ? outside)"
        )
    starts = np.argwhere(raw == ord("S"))
    if len(starts) > 1:
        raise MapFormatError(f"{name}: {len(starts)} start cells 'S'; at most one is allowed")
    start: Cell | None = (int(starts[0, 0]), int(starts[0, 1])) if len(starts) else None
    return Grid(cells, start=start, name=name)


def read_text(path: str | Path) -> Grid:
    """Read a text map file."""
    p = Path(path)
    try:
        size = p.stat().st_size
        if size > MAX_TEXT_BYTES:
            raise MapFormatError(f"{p}: {size} bytes is larger than the {MAX_TEXT_BYTES} byte cap")
        data = p.read_bytes()
    except OSError as e:
        raise MapFormatError(f"{p}: cannot read: {e.strerror or e}") from None
    return parse_text(data, name=str(p))


def write_text(grid: Grid, path: str | Path, start: Cell | None = None) -> None:
    """Write ``grid`` as a text map, marking ``start`` (default: the grid's own) with ``S``."""
    chars = np.frombuffer(b".#?", dtype=np.uint8)[grid.cells]
    st = start if start is not None else grid.start
    if st is not None:
        chars = chars.copy()
        chars[st] = ord("S")
    lines = [row.tobytes() for row in chars]
    Path(path).write_bytes(b"\n".join(lines) + b"\n")
