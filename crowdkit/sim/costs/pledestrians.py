"""PLEdestrians: the principle of least effort (Guy, Chhugani, Curtis, Dubey, Lin
& Manocha, SCA 2010).

The biomechanical effort of walking at v for t_max seconds and then straight to the goal g:

    C(v) = t_max (w_a + w_b ‖v‖²) + 2 √(w_a w_b) ‖g − x − t_max v‖,

and C(v) = +∞ when TTC(v) < t_min (neighbours already touching ignored). Defaults (UMANS):
w_a 2.23, w_b 1.26, t_min 0.5 s, t_max 3 s, range 5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import prange

from crowdkit.sim._geometry import collides_before, ttc_prepare
from crowdkit.sim._jit import kernel
from crowdkit.sim.costs._base import CostFunction


@kernel
def _cost(sel, cand, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel, segs,
          range2, w_a, w_b, t_min, t_max):
    out = np.empty((sel.shape[0], cand.shape[1]))
    k = 2.0 * math.sqrt(w_a * w_b)
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        prep = np.empty((indptr[i + 1] - indptr[i], 6))
        n_prep, touching, vnb = ttc_prepare(i, rad, vel, indptr, nbr, rel, range2, True, prep)
        gx = goal[i, 0] - pos[i, 0]
        gy = goal[i, 1] - pos[i, 1]
        for s in range(cand.shape[1]):
            vx = cand[ii, s, 0]
            vy = cand[ii, s, 1]
            # only "TTC < t_min" matters: stop at the first neighbour that is hit that early
            if collides_before(i, vx, vy, pos[i, 0], pos[i, 1], rad, prep, n_prep, touching, segs,
                               range2, True, t_min, vnb):
                out[ii, s] = np.inf
            else:
                out[ii, s] = (t_max * (w_a + w_b * (vx * vx + vy * vy))
                              + k * math.sqrt((gx - t_max * vx) ** 2 + (gy - t_max * vy) ** 2))
    return out


@dataclass(frozen=True)
class PLEdestrians(CostFunction):
    w_a: float = 2.23
    w_b: float = 1.26
    t_min: float = 0.5
    t_max: float = 3.0
    name = "PLEdestrians"

    def cost(self, ctx, sel, cand):
        return _cost(sel, np.ascontiguousarray(cand, dtype=np.float64), *ctx.kernel_args(),
                     self.range ** 2, self.w_a, self.w_b, self.t_min, self.t_max)
