"""Numba helpers of the cost kernels' inner loops.

Each gives bit for bit the value of the plain form it replaces (tests/sim/test_kernels.py):
:func:`angle_below_norms` is ``crowdkit.sim._geometry.angle_below`` for vectors whose norms the
kernel already has; :func:`longest_list` sizes the work space that kernels allocate once per
``CHUNK`` agents (not once per agent, and still one per parallel iteration).
"""

from __future__ import annotations

import math

from numba import njit

CHUNK = 32  # agents per work-space allocation in the kernels


@njit(cache=True, inline="always")
def angle_below_norms(ax, ay, na, bx, by, nb, limit, cos_limit):
    """``angle_below(a, b, limit, cos_limit)`` given na = ‖a‖, nb = ‖b‖ (as sqrt(x·x + y·y)).

    The cosine c = a·b/(na nb) is compared with cos_limit ± 1e−9 as there; when a·b lies clearly
    beyond those thresholds times na nb (a margin of 1e−9, far above rounding) the division is
    skipped, as it cannot change the answer."""
    if limit <= 0.0:
        return False
    if limit > math.pi:
        return True
    if na < 1e-12 or nb < 1e-12:
        return 0.0 < limit
    dot = ax * bx + ay * by
    den = na * nb
    if dot > (cos_limit + 2e-9) * den:
        return True
    if dot < (cos_limit - 2e-9) * den:
        return False
    c = dot / den
    if c > cos_limit + 1e-9:
        return True
    if c < cos_limit - 1e-9:
        return False
    if c > 1.0:
        c = 1.0
    elif c < -1.0:
        c = -1.0
    return math.acos(c) < limit


@njit(cache=True)
def longest_list(sel, indptr):
    """The most neighbours any agent of ``sel`` has."""
    m = 0
    for ii in range(sel.shape[0]):
        i = sel[ii]
        m = max(m, indptr[i + 1] - indptr[i])
    return m
