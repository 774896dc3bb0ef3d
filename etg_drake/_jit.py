"""numba compilation of the package's scalar kernels: one decorator, one switch, one cache policy.

The kernels are plain Python functions (generated straight-line code, or
small loops over numpy arrays) that run unchanged in the interpreter.
:func:`kernel` hands back numba's dispatcher, which compiles a kernel on its
first call (nothing is compiled on import) and keeps the machine code on disk
next to the module (``cache=True``), so later processes only load it.  A
kernel may call another kernel (numba compiles the call into the caller).
numba's disk cache follows changes of the caller's own source file only, so a
kernel that calls kernels of *other* modules is declared with
:func:`kernel_calling`, whose cache stamp also covers those modules' files.
``ETG_DRAKE_JIT=0`` in the environment makes :func:`kernel` return the plain
function itself: every kernel then runs interpreted and numba is never
imported (the reference the tests compare with).  Why numba is a dependency:
docs/paper-notes.md, "Compiled with numba".
"""

from __future__ import annotations

import os
from collections.abc import Callable
from types import ModuleType
from typing import Any, ParamSpec, TypeVar

JIT_ENV = "ETG_DRAKE_JIT"
"""Environment variable: ``0`` runs the interpreted kernels instead of the compiled ones."""

P = ParamSpec("P")
R = TypeVar("R")


def jit_enabled() -> bool:
    """True unless ``ETG_DRAKE_JIT=0`` (the default is to compile)."""
    return os.environ.get(JIT_ENV, "1").strip() != "0"


def compile_function(fn: Callable[P, R]) -> Callable[P, R]:
    """``fn`` as a numba dispatcher (nopython, cached on disk; compiled on its first call),
    whatever ``ETG_DRAKE_JIT`` says."""
    import numba

    compiled: Callable[P, R] = numba.njit(cache=True, nogil=True)(fn)
    return compiled


def kernel(fn: Callable[P, R]) -> Callable[P, R]:
    """Decorator: ``fn`` compiled on first use, or ``fn`` itself under ``ETG_DRAKE_JIT=0``."""
    return compile_function(fn) if jit_enabled() else fn


def interpreted(fn: Callable[P, R]) -> Callable[P, R]:
    """The plain Python function behind a kernel (the kernel itself under ``ETG_DRAKE_JIT=0``)."""
    py: Any = getattr(fn, "py_func", fn)
    return py


def kernel_calling(*modules: ModuleType) -> Callable[[Callable[P, R]], Callable[P, R]]:
    """Decorator: :func:`kernel` for a function that calls kernels of ``modules`` (other files).

    The compiled caller holds the callees' machine code, but numba checks only the caller's own
    file (its modification time and size) before loading it from disk, so an edited callee would
    run stale.  Here the cache's stamp is the caller's and each module file's (mtime, size):
    a change to any of them recompiles the caller.  (The stamp is numba's ``IndexDataCacheFile``'s
    ``_source_stamp``; tests/test_generated_code.py checks that it is in place.)
    """

    def wrap(fn: Callable[P, R]) -> Callable[P, R]:
        compiled = kernel(fn)
        cache_file = getattr(getattr(compiled, "_cache", None), "_cache_file", None)
        if cache_file is not None:
            own = cache_file._source_stamp
            cache_file._source_stamp = (own, *(source_stamp(m) for m in modules))
        return compiled

    return wrap


def source_stamp(module: ModuleType) -> tuple[float, int]:
    """(mtime, size) of a module's source file: what numba's cache compares for a kernel's own file."""
    st = os.stat(str(module.__file__))
    return st.st_mtime, st.st_size
