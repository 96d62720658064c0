"""Images as maps, read as ROS map_server reads them.

:func:`shade_and_alpha` turns any image Pillow reads (PGM P2/P5 8- and 16-bit, PNG grey,
grey+alpha, RGB, RGBA, palette, …) into a brightness in [0, 1] and an alpha mask, the way
nav2's ``map_server`` (``nav2_map_server/src/map_io.cpp``) does: the brightness is the plain
mean of the red, green and blue channels (not a luminance), with the alpha channel averaged
in when the map mode is *trinary*; a palette image goes through its palette.

:func:`read_image` reads a plain image (no YAML): a pixel is an obstacle when its occupancy
``1 - brightness`` (or the brightness, with ``negate``) is at least ``threshold``, free
otherwise, and outside where it is fully transparent.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gridcover.errors import MapFormatError
from gridcover.grid import FREE, OBSTACLE, OUTSIDE, Grid

__all__ = ["IMAGE_SUFFIXES", "MAX_PIXELS", "open_image", "read_image", "shade_and_alpha"]

IMAGE_SUFFIXES = (
    ".png",
    ".pgm",
    ".ppm",
    ".pbm",
    ".pnm",
    ".bmp",
    ".jpg",
    ".jpeg",
    ".gif",
    ".tif",
    ".tiff",
    ".webp",
)
#: Largest image accepted (pixels), checked from the header before the pixels are decoded.
MAX_PIXELS = 1 << 29


def open_image(path: Path) -> Any:
    """Open an image with Pillow and decode it, or raise :class:`MapFormatError`."""
    from PIL import Image, UnidentifiedImageError

    im = None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            im = Image.open(path)
            w, h = im.size
            if w * h > MAX_PIXELS:
                raise MapFormatError(f"{path}: {w}x{h} pixels is more than the {MAX_PIXELS} cap")
            im.load()
    except MapFormatError:
        _close(im)
        raise
    except FileNotFoundError:
        raise MapFormatError(f"{path}: image not found") from None
    except (
        UnidentifiedImageError,
        Image.DecompressionBombError,
        Image.DecompressionBombWarning,
    ) as e:
        _close(im)
        raise MapFormatError(f"{path}: not a readable image: {e}") from None
    except (OSError, ValueError, SyntaxError, EOFError) as e:
        _close(im)
        raise MapFormatError(f"{path}: broken image: {e}") from None
    return im


def _close(im: Any) -> None:
    if im is not None:
        im.close()


def shade_and_alpha(
    im: Any, alpha_in_mean: bool
) -> tuple[NDArray[np.float64], NDArray[np.bool_] | None]:
    """``(brightness in [0, 1], opaque mask or None)`` of a decoded Pillow image."""
    mode = im.mode
    if mode == "P":
        im = im.convert("RGBA" if "transparency" in im.info else "RGB")
        mode = im.mode
    elif mode in ("1", "CMYK", "YCbCr", "LAB", "HSV"):
        im = im.convert("RGB" if mode != "1" else "L")
        mode = im.mode
    elif mode == "PA":
        im = im.convert("RGBA")
        mode = "RGBA"
    a = np.asarray(im)
    if mode in ("I", "I;16", "I;16B", "I;16L", "I;16N"):
        return a.astype(np.float64) / 65535.0, None
    if mode == "F":
        return np.clip(a.astype(np.float64), 0.0, 1.0), None
    a = a.astype(np.float64) / 255.0
    if mode == "L":
        return a, None
    if mode == "LA":
        grey, alpha = a[..., 0], a[..., 1]
        shade = (3 * grey + alpha) / 4 if alpha_in_mean else grey
        return shade, alpha >= 1.0
    if mode == "RGB":
        return a.mean(axis=2), None
    if mode == "RGBA":
        shade = a.mean(axis=2) if alpha_in_mean else a[..., :3].mean(axis=2)
        return shade, a[..., 3] >= 1.0
    raise MapFormatError(f"{getattr(im, 'filename', 'image')}: unsupported image mode {mode}")


def read_image(path: str | Path, threshold: float = 0.5, negate: bool = False) -> Grid:
    """Read a plain image as a map (see the module docstring)."""
    p = Path(path)
    if not 0.0 < threshold <= 1.0:
        raise MapFormatError(f"{p}: threshold {threshold} must lie in (0, 1]")
    im = open_image(p)
    shade, opaque = shade_and_alpha(im, alpha_in_mean=False)
    occ = shade if negate else 1.0 - shade
    cells = np.where(occ >= threshold, OBSTACLE, FREE).astype(np.uint8)
    if opaque is not None:
        cells[~opaque & (np.asarray(im.convert("RGBA"))[..., 3] == 0)] = OUTSIDE
    return Grid(
        cells, name=str(p), meta={"format": "image", "threshold": threshold, "image": str(p)}
    )
