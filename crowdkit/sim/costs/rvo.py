"""RVO: reciprocal velocity obstacles (van den Berg, Lin & Manocha, ICRA 2008), sampling form.

A candidate v is judged by the time to first collision of the reciprocal velocity 2v − v_c
against neighbours and obstacles within ``range`` (neighbours already touching are ignored):

    C(v) = w / TTC(2v − v_c) + ‖v_p − v‖,   C(v) = +∞ if ‖v‖ > v_max,

(1/TTC = 0 without a future collision). Default (UMANS): w 1, range 5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import prange

from crowdkit.sim._jit import kernel
from crowdkit.sim._geometry import ttc_fast, ttc_prepare
from crowdkit.sim.costs._base import CostFunction


@kernel
def _cost(sel, cand, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel, segs,
          range2, w):
    out = np.empty((sel.shape[0], cand.shape[1]))
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        prep = np.empty((indptr[i + 1] - indptr[i], 6))
        n_prep, touching, vnb = ttc_prepare(i, rad, vel, indptr, nbr, rel, range2, True, prep)
        for s in range(cand.shape[1]):
            vx = cand[ii, s, 0]
            vy = cand[ii, s, 1]
            if vx * vx + vy * vy > vmax[i] * vmax[i]:
                out[ii, s] = np.inf
                continue
            t = ttc_fast(i, 2.0 * vx - vel[i, 0], 2.0 * vy - vel[i, 1], pos[i, 0], pos[i, 1],
                         rad, prep, n_prep, touching, segs, range2, True, vnb)
            out[ii, s] = w / t + math.sqrt((vpref[i, 0] - vx) ** 2 + (vpref[i, 1] - vy) ** 2)
    return out


@dataclass(frozen=True)
class RVO(CostFunction):
    w: float = 1.0
    name = "RVO"

    def cost(self, ctx, sel, cand):
        return _cost(sel, np.ascontiguousarray(cand, dtype=np.float64), *ctx.kernel_args(),
                     self.range ** 2, self.w)
