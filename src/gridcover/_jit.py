"""The one place compile options are set for gridcover's compiled kernels.

``jit`` is numba's ``njit`` with:

* ``cache=True`` — compiled code is cached on disk beside the sources, so only the first
  process after an install pays for compilation;
* ``error_model="numpy"`` — integer division by zero does not raise (the kernels never
  divide by zero); this drops the exception paths, which makes compiling faster;
* ``nogil=True`` — a kernel releases the GIL, so a Python thread can show its progress.

``jit_noalloc`` is ``jit`` without numba's reference counting (``_nrt=False``), for the hot
functions that allocate no array and keep none: they only read and write the arrays they are
given (the simulator's step, the sensor, the searches, the kernels' inner loops). numba's
reference counting costs a call into its runtime each time such a function binds an array:
with it the step primitive took 72 ns a step, without it 10 ns (``benchmarks/ab.py``,
2026-12-15). A function so compiled that tries to allocate fails to compile, so the choice
cannot silently go wrong.

**Stale caches.** numba checks a cached function against its *own* source file only: a
kernel compiled into the cache keeps the old code of every function it calls from another
module (``sim.step``, the searches) after that module changes — a wrong answer, not a slow
one. So on import this module fingerprints every source file of the package (path, size,
modification time) and, when the fingerprint differs from the one stored beside the cache,
deletes the package's cached kernels first. A new install changes every file anyway; this
guards a source tree being edited (or patched in place). With ``NUMBA_CACHE_DIR`` set the
cache lives elsewhere and is left alone.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

from numba import njit

__all__ = ["PACKAGE", "invalidate_stale_cache", "jit", "jit_noalloc", "source_fingerprint"]

F = TypeVar("F", bound=Callable[..., Any])
PACKAGE = Path(__file__).resolve().parent
_STAMP = "gridcover-sources.stamp"


def source_fingerprint(pkg: Path = PACKAGE) -> str:
    """A digest of every ``.py`` file under ``pkg``: its path, size and modification time."""
    h = hashlib.sha256()
    for f in sorted(pkg.rglob("*.py")):
        st = f.stat()
        h.update(f"{f.relative_to(pkg)}:{st.st_size}:{st.st_mtime_ns}\n".encode())
    return h.hexdigest()


def invalidate_stale_cache(pkg: Path = PACKAGE) -> bool:
    """Delete ``pkg``'s cached kernels if its sources changed since they were cached.

    Returns whether anything was deleted. Does nothing where the folder is not writable.
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return False
    try:
        digest = source_fingerprint(pkg)
        stamp = pkg / "__pycache__" / _STAMP
        if stamp.exists() and stamp.read_text() == digest:
            return False
        deleted = False
        for d in pkg.rglob("__pycache__"):
            for f in [*d.glob("*.nbi"), *d.glob("*.nbc")]:
                f.unlink(missing_ok=True)
                deleted = True
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(digest)
        return deleted
    except OSError:  # a read-only install: numba uses its own cache folder then
        return False


invalidate_stale_cache()


def jit(fn: F) -> F:
    """Compile ``fn`` with gridcover's options (see the module docstring)."""
    return cast(F, njit(cache=True, error_model="numpy", nogil=True)(fn))


def jit_noalloc(fn: F) -> F:
    """Compile ``fn``, which allocates and keeps no array, without reference counting."""
    options: dict[str, Any] = {"cache": True, "error_model": "numpy", "nogil": True}
    options["_nrt"] = False  # an option numba's type stubs do not list
    return cast(F, njit(**options)(fn))
