"""Optional numba acceleration for the planners' inner loops.

A grid search is a loop over cells with a queue; numpy cannot vectorise it well (a wave
per numpy call costs ~15 us of overhead, a thousand waves on a 1 cm map). numba compiles
the loop. numba is a project dependency (the planning targets need it); where it cannot be
imported the planners fall back to versions that give the same answers: a numpy wavefront
(about 8 times slower), a heapq A* (about 100 times) and the smoothing's own source run by
the interpreter. The tests run both and compare. ``cache=True`` keeps the compile (a few
seconds for all kernels) on disk.
"""

from __future__ import annotations

import importlib
import importlib.util
from collections.abc import Callable
from types import ModuleType
from typing import Any, TypeVar, cast

Kernel = TypeVar("Kernel", bound=Callable[..., Any])


# Whether numba is there, without importing it: the import costs a tenth of a second, which the
# console's first frame should not wait for. The kernel modules (astar, floodfill,
# lineofsight, fit_kernels) import it as they are imported, and their users import them
# when first needed (``warm_up`` does, once the first frame is drawn).
HAVE_NUMBA = importlib.util.find_spec("numba") is not None


def _import_numba() -> ModuleType | None:
    try:  # pragma: no cover - depends on the environment
        return importlib.import_module("numba")
    except ImportError:  # pragma: no cover
        return None


def jit(func: Kernel) -> Kernel:
    """The compiled kernel; without numba the plain function, which callers never run (they
    ask ``use_jit`` first and take their numpy / heapq versions)."""
    numba = _import_numba() if HAVE_NUMBA else None
    if numba is None:
        return func
    return cast(Kernel, numba.njit(cache=True, nogil=True)(func))


def use_jit(requested: bool | None) -> bool:
    """Whether to run a compiled kernel: ``None`` means "if available"."""
    if requested is None:
        return HAVE_NUMBA
    if requested and not HAVE_NUMBA:
        raise RuntimeError("numba is not installed; pass use_jit=None or False")
    return requested
