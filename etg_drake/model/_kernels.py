"""The generated scalar kernels of :mod:`etg_drake.model._generated`, compiled with numba.

``_generated.py`` is plain straight-line Python (about 2,500 float
operations for ``tg_terms_into``), written by ``tools/generate_model.py``.  Interpreted it
costs more than the TG's budget, and neither Drake nor numpy can compile scalar code, which is
why numba is a dependency (the figures: docs/paper-notes.md, "Compiled with numba";
``benchmarks/bench_tg.py`` prints both).

Compilation is lazy and cached on disk (:mod:`etg_drake._jit`): nothing is compiled
on ``import etg_drake``; the first call in a fresh install compiles
(a few seconds), later processes load the cache (well under a second).  The
interpreted functions stay the reference: ``ETG_DRAKE_JIT=0`` in the
environment selects them, and the tests compare the compiled ones with them.

numba keeps Python's float semantics where the callers rely on them: a
division by zero raises :class:`ZeroDivisionError` (its default
``error_model="python"``), which the callers turn into
:class:`~etg_drake.errors.SingularConfigurationError`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from etg_drake._jit import JIT_ENV, compile_function, jit_enabled, kernel
from etg_drake.model import _generated

__all__ = ["ARRAY_KERNELS", "JIT_ENV", "KERNELS", "compiled", "interpreted", "jit_enabled"]

KERNELS = ("null_space_terms", "objective_terms")
"""The kernels of scalar arguments that return a tuple of floats."""
ARRAY_KERNELS = ("tg_terms_into",)
"""The kernels that read arrays and write into an output array (the TG's terms, every step)."""

Kernel = Callable[..., tuple[float, ...]]


def interpreted(name: str) -> Any:
    """The plain-Python generated function ``name``."""
    return getattr(_generated, name)


def compiled(name: str) -> Any:
    """The compiled kernel ``name`` (compiled on its first call), whatever ``ETG_DRAKE_JIT`` says."""
    return compile_function(interpreted(name))


null_space_terms: Kernel = kernel(_generated.null_space_terms)
"""See :func:`etg_drake.model._generated.null_space_terms`."""
objective_terms: Kernel = kernel(_generated.objective_terms)
"""See :func:`etg_drake.model._generated.objective_terms`."""
tg_terms_into: Callable[..., None] = kernel(_generated.tg_terms_into)
"""See :func:`etg_drake.model._generated.tg_terms_into`: the TG's generated terms from x = [q; q̇]
and a constant array, written into an output array."""
