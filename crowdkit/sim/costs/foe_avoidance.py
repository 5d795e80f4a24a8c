"""FOEAvoidance: optic-flow steering on the focus of expansion (López, Chaumette, Marchand &
Pettré, Eurographics 2019, "Character navigation in dynamic environments based on optical flow").

In the agent's frame aligned with the candidate v (forward axis y = v/‖v‖, lateral x to its
right), each neighbour within ``range`` with relative position P and relative velocity
U = R^T (v_j − v) is seen at image abscissa x_g = P_x/P_y and its flow expands from the focus
x_f = U_x/U_y. Neighbours nearer than 0.1 m ahead or not approaching (U_y > −0.01) are skipped.

    C(v) = Σ_j I(ttc_j) exp(−|x_g − x_f| / σ_j),   ttc_j = −P_y/U_y,
    σ_j = ((r_i + r_j)/P_y) / ln 10,   I(t) = clamp(10 − 2t, 0.1, 10) for 0 ≤ t ≤ 10, else 0;
    C(0) = 0.

Gradient: central difference of this cost. UMANS difference, reproduced with ``umans_bugs=True``:
UMANS's hand-derived polar gradient (``_umans_gradient``): with x_f = U_x/U_y, x_g = P_x/P_y in the
frame (lateral, forward) of v and e_j = I(ttc_j) e^{−|x_g−x_f|/σ_j} sgn(x_g − x_f)/σ_j,
g_θ = clamp(Σ_j e_j (x_f² − x_g² − ‖v‖/(−U_y)), ±0.1), g_s = Σ_j e_j (−x_f/(−U_y)), and
∇ = −R(‖v‖(sin g_θ, 1 − cos g_θ) + (0, g_s)), R = [(d_y, −d_x), d], d = v/‖v‖ (0 when v = 0).
No obstacles. No parameters besides coeff and range (default 5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from crowdkit.sim._jit import kernel
from crowdkit.sim.costs._base import CostFunction

_MIN_DISTANCE = 0.1
_MIN_VELOCITY = 0.01
_LN10 = math.log(10.0)


@njit(cache=True)
def importance(ttc):
    if ttc < 0.0 or ttc > 10.0:
        return 0.0
    return min(max(10.0 - 2.0 * ttc, 0.1), 10.0)


@njit(cache=True)
def _seen(i, k, nbr, rel, vel, rad, vx, vy, fx, fy, range2):
    """Neighbour row k as agent i moving with v = (vx, vy), forward unit (fx, fy), sees it:
    (in view, x_f = U_lat/U_fwd, x_g = P_lat/P_fwd, ttc = −P_fwd/U_fwd, σ =
    ((r_i + r_j)/P_fwd)/ln 10)."""
    qx = rel[k, 0]
    qy = rel[k, 1]
    if qx * qx + qy * qy > range2:
        return False, 0.0, 0.0, 0.0, 1.0
    j = nbr[k]
    wx = vel[j, 0] - vx
    wy = vel[j, 1] - vy
    p_fwd = qx * fx + qy * fy
    u_fwd = wx * fx + wy * fy
    if p_fwd < _MIN_DISTANCE or u_fwd > -_MIN_VELOCITY:
        return False, 0.0, 0.0, 0.0, 1.0
    # lateral axis (right-hand) = (f_y, −f_x)
    xf = (wx * fy - wy * fx) / u_fwd
    xg = (qx * fy - qy * fx) / p_fwd
    return True, xf, xg, -p_fwd / u_fwd, ((rad[i] + rad[j]) / p_fwd) / _LN10


@kernel
def _cost(sel, cand, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel, segs,
          range2):
    out = np.zeros((sel.shape[0], cand.shape[1]))
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        for s in range(cand.shape[1]):
            vx = cand[ii, s, 0]
            vy = cand[ii, s, 1]
            sp = math.sqrt(vx * vx + vy * vy)
            if sp < 1e-12:
                continue
            fx = vx / sp  # forward
            fy = vy / sp
            c = 0.0
            for k in range(indptr[i], indptr[i + 1]):
                ok, xf, xg, ttc, sigma = _seen(i, k, nbr, rel, vel, rad, vx, vy, fx, fy, range2)
                if ok:
                    c += importance(ttc) * math.exp(-abs(xg - xf) / sigma)
            out[ii, s] = c
    return out


@kernel
def _umans_gradient(sel, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel, segs,
                    range2):
    """UMANS's polar gradient of FOEAvoidance at the current velocity (module docstring)."""
    out = np.zeros((sel.shape[0], 2))
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        vx = vel[i, 0]
        vy = vel[i, 1]
        sp = math.sqrt(vx * vx + vy * vy)
        if sp == 0.0:
            continue
        fx = vx / sp
        fy = vy / sp
        lx = fy
        ly = -fx
        g_th = 0.0
        g_s = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            ok, xf, xg, ttc, sigma = _seen(i, k, nbr, rel, vel, rad, vx, vy, fx, fy, range2)
            if not ok:
                continue
            dx = xg - xf
            sgn = 1.0 if dx > 0.0 else (-1.0 if dx < 0.0 else 0.0)
            e = importance(ttc) * math.exp(-abs(dx) / sigma) * sgn / sigma
            inv = ttc / (rel[k, 0] * fx + rel[k, 1] * fy)  # 1/(−U_fwd) = ttc/P_fwd
            g_th += e * (xf * xf - xg * xg - sp * inv)
            g_s += e * (-xf * inv)
        g_th = min(max(g_th, -0.1), 0.1)
        a = sp * math.sin(g_th)
        b = sp * (1.0 - math.cos(g_th)) + g_s
        out[ii, 0] = -(a * lx + b * fx)
        out[ii, 1] = -(a * ly + b * fy)
    return out


@dataclass(frozen=True)
class FOEAvoidance(CostFunction):
    name = "FOEAvoidance"

    def cost(self, ctx, sel, cand):
        return _cost(sel, np.ascontiguousarray(cand, dtype=np.float64), *ctx.kernel_args(),
                     self.range ** 2)

    def gradient(self, ctx, sel):
        if self.umans_bugs:
            return _umans_gradient(sel, *ctx.kernel_args(), self.range ** 2)
        return super().gradient(ctx, sel)

