"""Moussaid: the cognitive heuristics model (Moussaïd, Helbing & Theraulaz, PNAS 108, 2011).

For a candidate v with direction e = v/‖v‖, the distance to the first collision when walking
along e at the preferred speed, DC(e) = min(d_max, TTC(e·v_pref)·v_pref), gives

    K = d_max² + DC² − 2 d_max DC cos∠(e, v_p) + 1     (the squared distance left to the goal side),
    S = min(v_pref, DC/τ)                                (the speed that stops in time τ),
    C(v) = K (1 + ((S − ‖v‖)/S)²),

τ = the policy's ``RelaxationTime`` (τ = 0 gives S = v_pref, as UMANS's division by zero does).
TTCs count neighbours already touching (DC = 0 then, so the agent halts). A zero candidate uses
e = v_p/‖v_p‖; S is floored at 1e−6 m/s to keep the ratio finite. Default (UMANS): d_max 8 m,
range 5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import prange

from crowdkit.sim._geometry import cos_between, ttc_fast, ttc_prepare
from crowdkit.sim._jit import kernel
from crowdkit.sim.costs._base import CostFunction


@kernel
def _cost(sel, cand, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel, segs,
          range2, d_max, tau):
    out = np.empty((sel.shape[0], cand.shape[1]))
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        prep = np.empty((indptr[i + 1] - indptr[i], 6))
        n_prep, touching, vnb = ttc_prepare(i, rad, vel, indptr, nbr, rel, range2, False, prep)
        ps = pspeed[i]
        # candidates of one sampling direction share e and so DC: reuse it when e is bit-equal
        seen_x = np.empty(cand.shape[1])
        seen_y = np.empty(cand.shape[1])
        seen_k = np.empty(cand.shape[1])
        seen_dc = np.empty(cand.shape[1])
        n_seen = 0
        for s in range(cand.shape[1]):
            vx = cand[ii, s, 0]
            vy = cand[ii, s, 1]
            sp = math.sqrt(vx * vx + vy * vy)
            if sp > 1e-12:
                ex = vx / sp
                ey = vy / sp
            else:
                pn = math.sqrt(vpref[i, 0] ** 2 + vpref[i, 1] ** 2)
                ex = vpref[i, 0] / pn if pn > 0.0 else 1.0
                ey = vpref[i, 1] / pn if pn > 0.0 else 0.0
            hit = -1
            for q in range(n_seen):
                if seen_x[q] == ex and seen_y[q] == ey:
                    hit = q
                    break
            if hit >= 0:
                dc = seen_dc[hit]
                k = seen_k[hit]
            else:
                t = ttc_fast(i, ex * ps, ey * ps, pos[i, 0], pos[i, 1], rad, prep, n_prep,
                             touching, segs, range2, False, vnb)
                dc = d_max if t == np.inf else min(d_max, t * ps)
                k = (d_max * d_max + dc * dc
                     - 2.0 * d_max * dc * cos_between(ex, ey, vpref[i, 0], vpref[i, 1]) + 1.0)
                seen_x[n_seen] = ex
                seen_y[n_seen] = ey
                seen_dc[n_seen] = dc
                seen_k[n_seen] = k
                n_seen += 1
            sopt = ps if tau <= 0.0 else min(ps, dc / tau)
            sopt = max(sopt, 1e-6)
            out[ii, s] = k * (1.0 + ((sopt - sp) / sopt) ** 2)
    return out


@dataclass(frozen=True)
class Moussaid(CostFunction):
    d_max: float = 8.0
    name = "Moussaid"

    def cost(self, ctx, sel, cand):
        return _cost(sel, np.ascontiguousarray(cand, dtype=np.float64), *ctx.kernel_args(),
                     self.range ** 2, self.d_max, ctx.tau)
