"""Map readers and writers, one module per format, and :func:`load_map` over all of them.

The format is taken from the file name's extension and checked against the content:

| extension | format |
| --- | --- |
| ``.txt`` (or none) | gridcover's text map (``docs/formats.md``) |
| ``.map`` | MovingAI benchmark map |
| ``.yaml``, ``.yml`` | ROS map_server YAML and its image |
| ``.png``, ``.pgm``, ``.jpg``, … | an image, thresholded (``threshold``) |
"""

from __future__ import annotations

from pathlib import Path

from gridcover.errors import MapFormatError
from gridcover.grid import Grid, coarsen
from gridcover.io.image import IMAGE_SUFFIXES, read_image
from gridcover.io.movingai import read_movingai, write_movingai
from gridcover.io.ros import read_ros, write_ros
from gridcover.io.text import parse_text, read_text, write_text

__all__ = [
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

_MAGIC = {
    b"\x89PNG": "a PNG image",
    b"P5": "a PGM image",
    b"P2": "a PGM image",
    b"type": "a MovingAI map",
    b"\xff\xd8": "a JPEG image",
    b"BM": "a BMP image",
}


def _sniff(p: Path) -> str | None:
    try:
        with open(p, "rb") as f:
            head = f.read(8)
    except OSError:
        return None
    return next((what for magic, what in _MAGIC.items() if head.startswith(magic)), None)


def load_map(
    path: str | Path,
    *,
    threshold: float = 0.5,
    negate: bool = False,
    cell_pixels: int | None = None,
    cell_size: float | None = None,
) -> Grid:
    """Read a map file into a :class:`Grid`, optionally coarsened to the robot's cell size.

    Parameters
    ----------
    path
        The map; its extension names the format (see the module docstring).
    threshold, negate
        For plain images: a pixel is an obstacle when its occupancy (1 − brightness, or the
        brightness with ``negate``) is at least ``threshold``.
    cell_pixels, cell_size
        Coarsen into blocks of ``cell_pixels`` x ``cell_pixels`` map cells, or of
        ``cell_size`` metres (rounded up to whole map cells; needs a map resolution). A
        block is free only if all of it is free, an obstacle if any of it is, else outside.
    """
    p = Path(path)
    if not p.exists():
        raise MapFormatError(f"{p}: no such file")
    if p.is_dir():
        raise MapFormatError(f"{p}: is a folder, not a map file")
    suffix = p.suffix.lower()
    sniffed = _sniff(p)
    if suffix == ".map":
        grid = read_movingai(p)
    elif suffix in (".yaml", ".yml"):
        grid = read_ros(p)
    elif suffix in IMAGE_SUFFIXES:
        grid = read_image(p, threshold=threshold, negate=negate)
    else:
        if sniffed and sniffed != "a MovingAI map":
            raise MapFormatError(f"{p}: looks like {sniffed}; name it with its extension")
        grid = read_text(p)
    if cell_pixels is not None and cell_size is not None:
        raise MapFormatError("give --cell-pixels or --cell-size, not both")
    if cell_size is not None:
        if grid.resolution is None:
            raise MapFormatError(f"{p}: --cell-size needs a map with a resolution (a ROS YAML)")
        if not cell_size > 0:
            raise MapFormatError(f"--cell-size {cell_size} must be positive")
        cell_pixels = max(1, round(cell_size / grid.resolution + 1e-9))
        if abs(cell_pixels * grid.resolution - cell_size) > 1e-6 * cell_size:
            cell_pixels = int(-(-cell_size // grid.resolution))
    if cell_pixels is not None:
        if cell_pixels < 1:
            raise MapFormatError(f"--cell-pixels {cell_pixels} must be at least 1")
        grid = coarsen(grid, cell_pixels)
    return grid


def save_map(grid: Grid, path: str | Path) -> None:
    """Write ``grid`` in the format its extension names (``.txt``, ``.map``, ``.yaml``)."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".map":
        write_movingai(grid, p)
    elif suffix in (".yaml", ".yml"):
        write_ros(grid, p)
    elif suffix in (".txt", ""):
        write_text(grid, p)
    else:
        raise MapFormatError(f"{p}: cannot write {suffix!r} maps (use .txt, .map or .yaml)")
