"""Paris: anticipative avoidance by passing before or after (Paris, Pettré & Donikian,
Eurographics 2007, "Pedestrian reactive navigation for crowd simulation: a predictive approach").

UMANS labels this function "our interpretation, work in progress"; we follow that interpretation.
For a candidate v = s·e and each neighbour j within ``range``: X = the crossing point of the rays
x_i + e·t and x_j + v_j·t; t1, t2 = when j starts/stops covering X (combined radius R = r_i + r_j,
t1 = TTC of j to X capped at t_max, t2 = t1 + R/‖v_j‖, t2 = 0 past t_max); s1 = ‖X − x_i‖/t1 and
s2 = ‖X − x_i‖/t2 are the speeds that reach X exactly then (pass after: ≤ s1... before: ≥ s2).
Neighbours without a crossing are safe (t1 = t_max, s1 = 0, s2 = ∞) unless the straight line
collides within t_max (t1 = 0, s1 = ∞, s2 = 0); crossings the agent (at v_c) would not reach
within t_max are safe. With v_pref = ‖v_p‖:

    C_speed = min(max(0, 1 − s1/v_pref), max(0, (s2 − v_pref)/v_pref)),
    C_pred = 1 − t1/(t_max + w_b),
    C_dir = w_a · mean_j(C_speed C_pred) + (1 − w_a)(1 − cos∠(e, v_p))/2,
    C_dev = Σ_j max(0, (s1 − s)/v_pref, (s − s2)/v_pref),
    C(v) = 1000 C_dir + C_dev + 0.001 ‖v − v_p‖.

No obstacles. Defaults (UMANS): w_a 0.5, w_b 0, t_max 8 s, range 5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from crowdkit.geometry import ttc_disks
from crowdkit.sim._geometry import cos_between
from crowdkit.sim._jit import kernel
from crowdkit.sim.costs._base import CostFunction

_BIG = 3.4e38  # UMANS's MaxFloat, kept finite so products stay defined


@njit(cache=True)
def _t12(ox, oy, vx, vy, xx, xy, radius, t_max):
    t1 = ttc_disks(ox - xx, oy - xy, vx, vy, radius)
    if t1 > t_max:
        t1 = t_max
    sp = math.sqrt(vx * vx + vy * vy)
    t2 = t1 + (radius / sp if sp > 0.0 else _BIG)
    if t2 > t_max:
        t2 = 0.0
    return t1, t2


@njit(cache=True)
def _avoidance(i, j, ex, ey, pos, vel, rad, t_max):
    """(t1, t2, s1, s2) of neighbour j for direction e."""
    xi = pos[i, 0]
    yi = pos[i, 1]
    xj = pos[j, 0]  # caller passes pos already shifted to the minimal image of j
    yj = pos[j, 1]
    r = rad[i] + rad[j]
    wx = vel[j, 0]
    wy = vel[j, 1]
    den = ex * wy - ey * wx
    if abs(den) < 1e-9:
        t = ttc_disks(xi - xj, yi - yj, ex - wx, ey - wy, r)
        if t > t_max:
            return t_max, 0.0, 0.0, _BIG
        return 0.0, t_max, _BIG, 0.0
    a = ((xj - xi) * wy - (yj - yi) * wx) / den
    cx = xi + a * ex
    cy = yi + a * ey
    ta1, ta2 = _t12(xi, yi, vel[i, 0], vel[i, 1], cx, cy, r, t_max)
    if ta1 == t_max:
        return t_max, 0.0, 0.0, _BIG
    t1, t2 = _t12(xj, yj, wx, wy, cx, cy, r, t_max)
    dist = math.sqrt((cx - xi) ** 2 + (cy - yi) ** 2)
    s1 = dist / t1 if t1 > 0.0 else _BIG
    s2 = dist / t2 if t2 > 0.0 else _BIG
    return t1, t2, s1, s2


@kernel
def _cost(sel, cand, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel, segs,
          range2, w_a, w_b, t_max):
    out = np.empty((sel.shape[0], cand.shape[1]))
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        ps = math.sqrt(vpref[i, 0] ** 2 + vpref[i, 1] ** 2)
        if ps <= 0.0:
            ps = 1e-6
        # two-row position table: row 0 the agent, row 1 the neighbour's minimal image
        loc = np.empty((2, 2))
        lv = np.empty((2, 2))
        lr = np.empty(2)
        loc[0, 0] = pos[i, 0]
        loc[0, 1] = pos[i, 1]
        lv[0, 0] = vel[i, 0]
        lv[0, 1] = vel[i, 1]
        lr[0] = rad[i]
        for s in range(cand.shape[1]):
            vx = cand[ii, s, 0]
            vy = cand[ii, s, 1]
            sp = math.sqrt(vx * vx + vy * vy)
            ex = vx / sp if sp > 1e-12 else 0.0
            ey = vy / sp if sp > 1e-12 else 0.0
            acc = 0.0
            dev = 0.0
            cnt = 0
            for k in range(indptr[i], indptr[i + 1]):
                if rel[k, 0] ** 2 + rel[k, 1] ** 2 > range2:
                    continue
                j = nbr[k]
                loc[1, 0] = pos[i, 0] + rel[k, 0]
                loc[1, 1] = pos[i, 1] + rel[k, 1]
                lv[1, 0] = vel[j, 0]
                lv[1, 1] = vel[j, 1]
                lr[1] = rad[j]
                t1, t2, s1, s2 = _avoidance(0, 1, ex, ey, loc, lv, lr, t_max)
                cs = min(max(0.0, 1.0 - s1 / ps), max(0.0, (s2 - ps) / ps))
                acc += cs * (1.0 - t1 / (t_max + w_b))
                dev += max(0.0, max((s1 - sp) / ps, (sp - s2) / ps))
                cnt += 1
            if cnt > 0:
                acc /= cnt
            cdir = (w_a * acc
                    + (1.0 - w_a) * (1.0 - cos_between(ex, ey, vpref[i, 0], vpref[i, 1])) / 2.0)
            out[ii, s] = (1000.0 * cdir + dev
                          + 0.001 * math.sqrt((vx - vpref[i, 0]) ** 2 + (vy - vpref[i, 1]) ** 2))
    return out


@dataclass(frozen=True)
class Paris(CostFunction):
    w_a: float = 0.5
    w_b: float = 0.0
    t_max: float = 8.0
    name = "Paris"

    def cost(self, ctx, sel, cand):
        return _cost(sel, np.ascontiguousarray(cand, dtype=np.float64), *ctx.kernel_args(),
                     self.range ** 2, self.w_a, self.w_b, self.t_max)
