"""Karamouzas: velocity-based collision avoidance (Karamouzas & Overmars, IVA 2010 / TVCG 2012).

The time to collision at the preferred velocity, tc = TTC(v_p), sets the admissible velocities:
a maximum deviation angle from v_p and a speed interval; velocities outside get +∞. Inside,

    C(v) = α (1 − cos∠(v, v_p)/2) + β |‖v‖ − ‖v_c‖| / v_max + γ ‖v − v_p‖ / (2 v_max)
           + δ · max(0, t_max − TTC(v)) / t_max.

Admissible set (thresholds tc_min 2.5 s, tc_mid 6 s, tc_max = t_max; angles d_min 0.05,
d_mid π/6, d_max π/2 rad; speed margin 0.05 m/s):
- no collision (tc = ∞ or tc ≥ tc_max): angle ≤ d_min, speed within v_pref ± 0.05;
- tc < tc_min: angle ≤ d_mid + ((tc_min − tc)/tc_min)² (d_max − d_mid), speed in
  [0, v_max + 0.05];
- tc_min ≤ tc < tc_mid: angle ≤ d_mid;
- tc_mid ≤ tc < tc_max: angle decreasing linearly from d_mid to d_min;
  the last two use speeds within v_pref ± (|v_max − v_pref| + 0.05).
TTCs ignore neighbours already touching. The zero candidate has cos∠ = 0, as UMANS's
``cosAngle`` (docs/simulator.md). Defaults (UMANS): alpha 5, beta 0.5, gamma 1, delta 1, t_max 8,
range 5. ``umans_bugs=True``: tc_max fixed at 8 s, and the angle d_min + d_mid −
(tc_max − tc)/(tc_max − tc_mid), which is not an interpolation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from crowdkit.sim._geometry import angle_below, ttc_fast, ttc_prepare
from crowdkit.sim._jit import kernel
from crowdkit.sim.costs._base import CostFunction

TC_MIN = 2.5
TC_MID = 6.0
D_MIN = 0.05
D_MID = math.pi / 6.0
D_MAX = math.pi / 2.0
_SPEED_EPS = 0.05


@njit(cache=True)
def max_deviation_angle(tc, tc_max, umans):
    """Largest admissible angle ∠(v, v_p) in rad given tc = TTC(v_p)."""
    if tc <= 0.0 or tc >= tc_max:
        return D_MIN
    if tc < TC_MIN:
        return D_MID + ((TC_MIN - tc) / TC_MIN) ** 2 * (D_MAX - D_MID)
    if tc < TC_MID:
        return D_MID
    if umans:
        return D_MIN + D_MID - (tc_max - tc) / (tc_max - TC_MID)
    return D_MIN + (D_MID - D_MIN) * (tc_max - tc) / (tc_max - TC_MID)


@njit(cache=True)
def speed_interval(tc, tc_max, pref, vmax):
    """Admissible speed interval [lo, hi] (m/s) given tc = TTC(v_p)."""
    if tc <= 0.0 or tc >= tc_max:
        return pref - _SPEED_EPS, pref + _SPEED_EPS
    if tc < TC_MIN:
        return 0.0, vmax + _SPEED_EPS
    dv = abs(vmax - pref)
    return pref - dv - _SPEED_EPS, pref + dv + _SPEED_EPS


@njit(cache=True)
def _cos_or_zero(ax, ay, bx, by):
    """cos∠(a, b), and 0 when either vector is zero (UMANS's ``cosAngle``): a standing candidate
    pays α, the cost of a 90° deviation, instead of looking perfectly aligned."""
    na = math.sqrt(ax * ax + ay * ay)
    nb = math.sqrt(bx * bx + by * by)
    if na * nb == 0.0:
        return 0.0
    return (ax * bx + ay * by) / (na * nb)


@kernel
def _cost(sel, cand, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel, segs,
          range2, alpha, beta, gamma, delta, t_max, tc_max, umans):
    out = np.empty((sel.shape[0], cand.shape[1]))
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        prep = np.empty((indptr[i + 1] - indptr[i], 6))
        n_prep, touching, vnb = ttc_prepare(i, rad, vel, indptr, nbr, rel, range2, True, prep)
        px = pos[i, 0]
        py = pos[i, 1]
        tc = ttc_fast(i, vpref[i, 0], vpref[i, 1], px, py, rad, prep, n_prep, touching, segs,
                      range2, True, vnb)
        amax = max_deviation_angle(tc, tc_max, umans)
        lo, hi = speed_interval(tc, tc_max, pspeed[i], vmax[i])
        amax_up = np.nextafter(amax, 4.0)  # angle > amax ⇔ not angle < nextafter(amax)
        cos_up = math.cos(amax_up)
        sc = math.sqrt(vel[i, 0] ** 2 + vel[i, 1] ** 2)
        for s in range(cand.shape[1]):
            vx = cand[ii, s, 0]
            vy = cand[ii, s, 1]
            sp = math.sqrt(vx * vx + vy * vy)
            if sp < lo or sp > hi or not angle_below(vx, vy, vpref[i, 0], vpref[i, 1], amax_up,
                                                     cos_up):
                out[ii, s] = np.inf
                continue
            t = ttc_fast(i, vx, vy, px, py, rad, prep, n_prep, touching, segs, range2, True, vnb)
            c = alpha * (1.0 - _cos_or_zero(vx, vy, vpref[i, 0], vpref[i, 1]) / 2.0)
            c += beta * abs(sp - sc) / vmax[i]
            c += (gamma * math.sqrt((vx - vpref[i, 0]) ** 2 + (vy - vpref[i, 1]) ** 2)
                  / (2.0 * vmax[i]))
            c += delta * max(0.0, t_max - t) / t_max
            out[ii, s] = c
    return out


@dataclass(frozen=True)
class Karamouzas(CostFunction):
    alpha: float = 5.0
    beta: float = 0.5
    gamma: float = 1.0
    delta: float = 1.0
    t_max: float = 8.0
    name = "Karamouzas"

    def cost(self, ctx, sel, cand):
        tc_max = 8.0 if self.umans_bugs else self.t_max
        return _cost(sel, np.ascontiguousarray(cand, dtype=np.float64), *ctx.kernel_args(),
                     self.range ** 2, self.alpha, self.beta, self.gamma, self.delta, self.t_max,
                     tc_max, self.umans_bugs)
