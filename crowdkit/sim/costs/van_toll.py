"""VanToll: distance-to-collision steering (van Toll et al., 2019 UMANS example function).

With DC(v) = min(d_max, TTC(v)·‖v‖) the distance the agent can walk at v before a collision:

    C(v) = (d_max − DC(v)) + ∠(v, v_p) + |‖v‖ − ‖v_p‖| / ‖v_p‖ + ∠(v, v_c),

all weights 1 (angles in rad; the angle to a zero vector counts as 0). Default (UMANS):
max_distance 8 m, range 5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import prange

from crowdkit.sim._geometry import angle_between, ttc_first
from crowdkit.sim._jit import kernel
from crowdkit.sim.costs._base import CostFunction


@kernel
def _cost(sel, cand, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel, segs,
          range2, d_max):
    out = np.empty((sel.shape[0], cand.shape[1]))
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        ps = math.sqrt(vpref[i, 0] ** 2 + vpref[i, 1] ** 2)
        for s in range(cand.shape[1]):
            vx = cand[ii, s, 0]
            vy = cand[ii, s, 1]
            sp = math.sqrt(vx * vx + vy * vy)
            t = ttc_first(i, vx, vy, pos[i, 0], pos[i, 1], rad, vel, indptr, nbr, rel, segs,
                          range2, False)
            dc = d_max if t == np.inf else min(d_max, t * sp)
            c = (d_max - dc) + angle_between(vx, vy, vpref[i, 0], vpref[i, 1])
            c += abs(sp - ps) / ps if ps > 0.0 else 0.0
            c += angle_between(vx, vy, vel[i, 0], vel[i, 1])
            out[ii, s] = c
    return out


@dataclass(frozen=True)
class VanToll(CostFunction):
    max_distance: float = 8.0
    name = "VanToll"

    def cost(self, ctx, sel, cand):
        return _cost(sel, np.ascontiguousarray(cand, dtype=np.float64), *ctx.kernel_args(),
                     self.range ** 2, self.max_distance)
