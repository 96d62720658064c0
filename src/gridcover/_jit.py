"""The one place compile options are set for gridcover's compiled kernels.

``jit`` is numba's ``njit`` with:

* ``cache=True`` — compiled code is cached on disk beside the sources, so only the first
  process after an install pays for compilation;
* ``error_model="numpy"`` — integer division by zero does not raise (the kernels never
  divide by zero); this drops the exception paths, which makes compiling faster;
* ``nogil=True`` — a kernel releases the GIL, so a Python thread can show its progress.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

from numba import njit

__all__ = ["jit"]

F = TypeVar("F", bound=Callable[..., Any])


def jit(fn: F) -> F:
    """Compile ``fn`` with gridcover's options (see the module docstring)."""
    return cast(F, njit(cache=True, error_model="numpy", nogil=True)(fn))
