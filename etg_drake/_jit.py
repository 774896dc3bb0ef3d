"""Lazy numba compilation of the package's scalar kernels (one switch, one cache policy).

The kernels are plain Python functions (generated straight-line code, or
small loops over numpy arrays) that run unchanged in the interpreter; numba
compiles them on first use, ``cache=True`` keeps the machine code on disk
next to the module so that later processes only load it.  Nothing is
compiled on import.  ``ETG_DRAKE_JIT=0`` in the environment runs every
kernel interpreted (the reference the tests compare with).  Why numba is a
dependency: docs/paper-notes.md, "Compiled with numba".
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Generic, ParamSpec, TypeVar

JIT_ENV = "ETG_DRAKE_JIT"
"""Environment variable: ``0`` runs the interpreted kernels instead of the compiled ones."""

P = ParamSpec("P")
R = TypeVar("R")


def jit_enabled() -> bool:
    """True unless ``ETG_DRAKE_JIT=0`` (the default is to compile)."""
    return os.environ.get(JIT_ENV, "1").strip() != "0"


def compile_function(fn: Callable[P, R]) -> Callable[P, R]:
    """``fn`` compiled by numba (nopython, cached on disk), whatever ``ETG_DRAKE_JIT`` says.

    A kernel does not call other kernels: numba's on-disk cache is invalidated by
    changes to the kernel's own source file only, so each kernel is self-contained.
    """
    import numba

    compiled: Callable[P, R] = numba.njit(cache=True, nogil=True)(fn)
    return compiled


class LazyKernel(Generic[P, R]):
    """Calls ``fn`` compiled on first use (or interpreted under ``ETG_DRAKE_JIT=0``).

    Per-step callers call ``kernel.impl(...)``: after the first use ``impl`` is a plain attribute,
    which saves the ``__call__`` frame and its argument repacking (≈ 0.4 µs a call).
    """

    impl: Callable[P, R]
    """The function calls go to (compiled or loaded on the first access, then kept)."""

    def __init__(self, fn: Callable[P, R]) -> None:
        self.interpreted = fn
        self.__doc__ = fn.__doc__
        self.__name__ = getattr(fn, "__name__", "kernel")

    def __getattr__(self, name: str) -> Callable[P, R]:
        # only reached while ``impl`` is not yet an instance attribute
        if name != "impl":
            raise AttributeError(name)
        impl = compile_function(self.interpreted) if jit_enabled() else self.interpreted
        self.impl = impl
        return impl

    def __call__(self, *args: P.args, **kwargs: P.kwargs) -> R:
        return self.impl(*args, **kwargs)


def kernel(fn: Callable[P, R]) -> LazyKernel[P, R]:
    """Decorator: a :class:`LazyKernel` of ``fn`` (signature and types kept for callers)."""
    return LazyKernel(fn)
