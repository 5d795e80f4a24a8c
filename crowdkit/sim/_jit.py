"""Kernels compiled twice: serial for one thread, ``prange``-parallel for several.

numba's parallel launch costs tens of µs even with one thread (and far more when the cores are
busy), which is a large share of a 500-agent step, so ``threads=1`` runs plain serial code.
:func:`set_parallel` picks the variant for every kernel; the results are identical.

numba's OpenMP layer (GNU libgomp) lets idle threads spin between parallel regions by default;
on a 2-core machine whose cores are shared with other processes, the spinning thread steals the
core from the working one and ``threads=2`` ran 3–25× slower than ``threads=1`` (measured).
So, unless the user set it, ``OMP_WAIT_POLICY`` defaults to ``PASSIVE`` when this module is
imported (libgomp reads it when it starts, i.e. at numba's first parallel launch); then
``threads=2`` runs as fast as one thread on the busy machine, and faster only when a core is free.
"""

from __future__ import annotations

import os
import types

from numba import njit

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

_STATE = {"parallel": False}


def set_parallel(on: bool) -> None:
    """Use the parallel variants (True) or the serial ones (False) from now on."""
    _STATE["parallel"] = bool(on)


def is_parallel() -> bool:
    """Whether the parallel variants are in use (:func:`set_parallel`)."""
    return _STATE["parallel"]


class _Dual:
    __slots__ = ("serial", "parallel", "__wrapped__", "__doc__")

    def __init__(self, fn, options):
        twin = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + "_serial",
                                  fn.__defaults__, fn.__closure__)
        twin.__qualname__ = fn.__qualname__ + "_serial"  # its own numba cache entry
        self.serial = njit(cache=True, **options)(twin)
        self.parallel = njit(cache=True, parallel=True, **options)(fn)
        self.__wrapped__ = fn
        self.__doc__ = fn.__doc__

    def __call__(self, *args):
        return (self.parallel if _STATE["parallel"] else self.serial)(*args)


def kernel(fn=None, **options):
    """Decorator: a function using ``prange`` → serial and parallel compiled variants; ``options``
    go to both (e.g. ``error_model="numpy"``: divisions are not checked for zero, for kernels
    whose divisions are all guarded; that check costs ~10 % in the densest ones)."""
    if fn is None:
        return lambda f: _Dual(f, options)
    return _Dual(fn, options)
