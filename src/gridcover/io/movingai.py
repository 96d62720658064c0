"""MovingAI benchmark maps (``.map``, ``type octile``).

Header ``type octile``, ``height H``, ``width W``, ``map``, then H rows of W characters.
``.``, ``G`` and ``S`` are passable; ``@``, ``O``, ``T`` and ``W`` are obstacles (as the
MovingAI format page lists them). CRLF line ends and a missing final newline are accepted;
any other type (e.g. ``octile-corner``) is refused.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gridcover.errors import MapFormatError
from gridcover.grid import FREE, OBSTACLE, Grid

__all__ = ["MAX_CELLS", "parse_movingai", "read_movingai", "write_movingai"]

#: Largest map accepted (cells), checked against the header before anything is allocated.
MAX_CELLS = 1 << 30

_LUT = np.full(256, 255, np.uint8)
for _ch in b".GS":
    _LUT[_ch] = FREE
for _ch in b"@OTW":
    _LUT[_ch] = OBSTACLE


def parse_movingai(data: bytes, name: str = "<map>") -> Grid:
    """Parse the bytes of a MovingAI map."""
    lines = data.replace(b"\r\n", b"\n").split(b"\n", 4)
    if len(lines) < 4:
        raise MapFormatError(f"{name}: truncated MovingAI header (need type, height, width, map)")
    head = [ln.strip().split() for ln in lines[:4]]
    try:
        fields = {h[0].decode("ascii").lower(): h[1:] for h in head if h}
    except UnicodeDecodeError:
        raise MapFormatError(f"{name}: not a MovingAI map (binary header)") from None
    kind = b" ".join(fields.get("type", [])).decode("ascii", "replace")
    if "type" not in fields:
        raise MapFormatError(f"{name}: not a MovingAI map: the first line must be 'type octile'")
    if kind != "octile":
        raise MapFormatError(f"{name}: unsupported MovingAI type {kind!r} (only 'octile' is read)")
    if "map" not in fields:
        raise MapFormatError(f"{name}: MovingAI header has no 'map' line")
    try:
        h = int(fields["height"][0])
        w = int(fields["width"][0])
    except (KeyError, IndexError, ValueError):
        raise MapFormatError(
            f"{name}: MovingAI header needs integer 'height' and 'width'"
        ) from None
    if h <= 0 or w <= 0:
        raise MapFormatError(f"{name}: MovingAI size {h}x{w} must be positive")
    if h * w > MAX_CELLS:
        raise MapFormatError(f"{name}: {h}x{w} = {h * w} cells is more than the {MAX_CELLS} cap")
    body = lines[4] if len(lines) > 4 else b""
    if len(body) < h * w:  # cheap check before splitting: each row needs w bytes
        raise MapFormatError(f"{name}: truncated: the header says {h}x{w} but the file is shorter")
    rows = body.split(b"\n")
    while rows and rows[-1] == b"":
        rows.pop()
    if len(rows) < h:
        raise MapFormatError(f"{name}: truncated: {len(rows)} map rows, the header says {h}")
    bad = [i for i, r in enumerate(rows[:h]) if len(r) != w]
    if bad:
        i = bad[0]
        raise MapFormatError(f"{name}: map row {i + 1} has {len(rows[i])} cells, width is {w}")
    if any(r.strip() for r in rows[h:]):
        raise MapFormatError(f"{name}: more map rows than the header's height {h}")
    raw = np.frombuffer(b"".join(rows[:h]), np.uint8).reshape(h, w)
    cells = _LUT[raw]
    if (cells == 255).any():
        r, c = (int(x) for x in np.argwhere(cells == 255)[0])
        b = int(raw[r, c])
        shown = f"character {chr(b)!r}" if 32 <= b < 127 else f"byte 0x{b:02x}"
        raise MapFormatError(
            f"{name}: unknown MovingAI terrain {shown} at row {r + 1}, column {c + 1}"
        )
    return Grid(cells, name=name, meta={"format": "movingai"})


def read_movingai(path: str | Path) -> Grid:
    """Read a MovingAI ``.map`` file."""
    p = Path(path)
    try:
        if p.stat().st_size > 2 * MAX_CELLS:
            raise MapFormatError(f"{p}: too large for a MovingAI map")
        return parse_movingai(p.read_bytes(), str(p))
    except OSError as e:
        raise MapFormatError(f"{p}: cannot read: {e.strerror or e}") from None


def write_movingai(grid: Grid, path: str | Path) -> None:
    """Write ``grid`` as a MovingAI map: ``.`` free, ``@`` obstacle; outside is written ``@``
    too (the format has no "not part of the area" that every reader honours)."""
    chars = np.frombuffer(b".@@", np.uint8)[grid.cells]
    h, w = grid.shape
    head = f"type octile\nheight {h}\nwidth {w}\nmap\n".encode()
    Path(path).write_bytes(head + b"\n".join(row.tobytes() for row in chars) + b"\n")
