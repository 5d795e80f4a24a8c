"""RVO: reciprocal velocity obstacles (van den Berg, Lin & Manocha, ICRA 2008), sampling form.

A candidate v is judged by the time to first collision of the reciprocal velocity 2v − v_c
against neighbours and obstacles within ``range`` (neighbours already touching are ignored):

    C(v) = w / TTC(2v − v_c) + ‖v_p − v‖,   C(v) = +∞ if ‖v‖ > v_max,

(1/TTC = 0 without a future collision). Default (UMANS): w 1, range 5.

As a policy's only cost, :meth:`RVO.least_cost_candidate` finds the sampling minimum without the
TTC of candidates that cannot win: with w ≥ 0, C(v) ≥ ‖v_p − v‖ (also in floating point), so a
candidate whose bound exceeds the least cost found so far is skipped; v* is the same candidate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from crowdkit.sim._geometry import ttc_fast, ttc_prepare
from crowdkit.sim._jit import kernel
from crowdkit.sim.costs._base import CostFunction


@njit(cache=True, inline="always")
def _candidate_cost(i, vx, vy, pos, vel, vpref, rad, vmax, segs, range2, w, prep, n_prep,
                    touching, vnb):
    """C(v) of agent i at candidate (vx, vy) from its :func:`ttc_prepare` table."""
    if vx * vx + vy * vy > vmax[i] * vmax[i]:
        return np.inf
    t = ttc_fast(i, 2.0 * vx - vel[i, 0], 2.0 * vy - vel[i, 1], pos[i, 0], pos[i, 1], rad, prep,
                 n_prep, touching, segs, range2, True, vnb)
    return w / t + math.sqrt((vpref[i, 0] - vx) ** 2 + (vpref[i, 1] - vy) ** 2)


@kernel
def _cost(sel, cand, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel, segs,
          range2, w):
    out = np.empty((sel.shape[0], cand.shape[1]))
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        prep = np.empty((indptr[i + 1] - indptr[i], 6))
        n_prep, touching, vnb = ttc_prepare(i, rad, vel, indptr, nbr, rel, range2, True, prep)
        for s in range(cand.shape[1]):
            out[ii, s] = _candidate_cost(i, cand[ii, s, 0], cand[ii, s, 1], pos, vel, vpref, rad,
                                         vmax, segs, range2, w, prep, n_prep, touching, vnb)
    return out


@kernel
def _least_cost(sel, cand, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel,
                segs, range2, w, coeff):
    """(v*, done): v* = the candidate of least coeff·C (first on ties, 0 when not finite), as
    the policy's ``_best_candidate`` of coeff·:func:`_cost`, for coeff > 0, w ≥ 0 and finite
    states. The candidate of least bound coeff·‖v_p − v‖ is costed first, then, in order, only
    those whose bound does not exceed the least cost so far; ``done`` is False if a bound is not
    finite (a NaN candidate: then every cost is needed)."""
    ns = sel.shape[0]
    m = cand.shape[1]
    out = np.zeros((ns, 2))
    done = np.ones(ns, dtype=np.bool_)
    for ii in prange(ns):
        i = sel[ii]
        prep = np.empty((indptr[i + 1] - indptr[i], 6))
        n_prep, touching, vnb = ttc_prepare(i, rad, vel, indptr, nbr, rel, range2, True, prep)
        bound = np.empty(m)
        first = -1
        for s in range(m):
            vx = cand[ii, s, 0]
            vy = cand[ii, s, 1]
            if vx * vx + vy * vy > vmax[i] * vmax[i]:
                bound[s] = np.inf
                continue
            b = coeff * math.sqrt((vpref[i, 0] - vx) ** 2 + (vpref[i, 1] - vy) ** 2)
            if not math.isfinite(b):
                done[ii] = False
                break
            bound[s] = b
            if first < 0 or b < bound[first]:
                first = s
        if first < 0 or not done[ii]:  # every candidate beyond v_max: C = +inf, v* = 0
            continue
        best = first
        low = 0.0
        low += coeff * _candidate_cost(i, cand[ii, first, 0], cand[ii, first, 1], pos, vel, vpref,
                                       rad, vmax, segs, range2, w, prep, n_prep, touching, vnb)
        for s in range(m):
            if s == first or bound[s] > low:
                continue
            total = 0.0
            total += coeff * _candidate_cost(i, cand[ii, s, 0], cand[ii, s, 1], pos, vel, vpref,
                                             rad, vmax, segs, range2, w, prep, n_prep, touching,
                                             vnb)
            if total < low or (total == low and s < best):
                best = s
                low = total
        if np.isfinite(low):
            out[ii, 0] = cand[ii, best, 0]
            out[ii, 1] = cand[ii, best, 1]
    return out, done


@dataclass(frozen=True)
class RVO(CostFunction):
    w: float = 1.0
    name = "RVO"

    def cost(self, ctx, sel, cand):
        return _cost(sel, np.ascontiguousarray(cand, dtype=np.float64), *ctx.kernel_args(),
                     self.range ** 2, self.w)

    def least_cost_candidate(self, ctx, sel, cand, coeff):
        finite = all(np.isfinite(a).all() for a in (ctx.pos, ctx.vel, ctx.rel, ctx.segs))
        if not (0.0 < coeff < np.inf and 0.0 <= self.w < np.inf and finite):
            return None
        best, done = _least_cost(sel, np.ascontiguousarray(cand, dtype=np.float64),
                                 *ctx.kernel_args(), self.range ** 2, self.w, coeff)
        return best if done.all() else None
