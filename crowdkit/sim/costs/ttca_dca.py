"""TtcaDca: vision-based steering on time and distance to closest approach (Dutra, Marques,
Cavalcante-Neto, Vidal & Pettré, Eurographics 2017, "Gradient-based steering for vision-based
crowd simulation algorithms").

For each neighbour j within ``range`` and inside ±90° of the agent's current velocity, with
p = (x_j − x_i)·(1 − (r_i + r_j)/‖x_j − x_i‖) (gap between the disks) and u = v_j − v:

    ttca = max(0, −p·u/‖u‖²),  dca = ‖p + ttca u‖,
    C_o = Σ_j w_j exp(−½((ttca/σ_ttca)² + (dca/σ_dca)²)) / Σ_j w_j,  w_j = 1/(‖x_j − x_i‖ − r_i − r_j)²,
    C_m = 1 − (exp(−½(α/σ_angle)²) + exp(−½(Δs/σ_speed)²))/2,  α = ∠(v, v_p), Δs = ‖v‖ − v_pref,
    C(v) = C_o + C_m.

The weight w_j stands in for the number of pixels neighbour j covers in the original rendering.
Gradient: the default central difference of this cost (UMANS's analytic (angle, speed) gradient is
documented there as not the paper's, so it is not used), except on the ridge of the angle term:
when v is exactly opposite to v_p (α = π, e.g. after the symmetric head-on of
1to1-180Degrees, where both agents back away from each other), the central difference across
the ridge is 0 sideways and the agent would walk away from its goal for ever; there the lateral
component is the one-sided difference towards turning counterclockwise (UMANS's signed-angle
convention, whose analytic gradient is not 0 there either), so the agent turns back. No
obstacles (as UMANS).
Defaults (UMANS names): sigmaTtca 1, sigmaDca 0.3, sigmaAngle_goal 2, sigmaSpeed_goal 2, range 5.

UMANS difference, reproduced with ``umans_bugs=True``: UMANS also adds
n (n·u) to u with the *unnormalised* normal n = (−(x_j − x_i)_y, (x_j − x_i)_x), which scales with
the squared distance; by default u is the plain relative velocity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import prange

from crowdkit.sim._jit import kernel
from crowdkit.sim._geometry import angle_below, angle_between
from crowdkit.sim.costs._base import FD_DELTA, CostFunction

VIEW_HALF = math.pi / 2.0
# angle ≤ π/2 ⇔ angle < nextafter(π/2): lets angle_below decide "> VIEW_HALF" exactly
VIEW_HALF_UP = float(np.nextafter(VIEW_HALF, 4.0))
COS_VIEW_HALF_UP = math.cos(VIEW_HALF_UP)


@kernel
def _cost(sel, cand, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel, segs,
          range2, s_ttca, s_dca, s_angle, s_speed, umans):
    ns = cand.shape[1]
    out = np.empty((sel.shape[0], ns))
    num_all = np.zeros((sel.shape[0], ns))
    den_all = np.zeros((sel.shape[0], ns))
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        # neighbours outer, candidates inner: the view test is done once per neighbour; each
        # candidate still sums its neighbours in the same order
        num = num_all[ii]
        den = den_all[ii]
        for k in range(indptr[i], indptr[i + 1]):
            cx = rel[k, 0]
            cy = rel[k, 1]
            d2 = cx * cx + cy * cy
            if d2 >= range2:
                continue
            if not angle_below(cx, cy, vel[i, 0], vel[i, 1], VIEW_HALF_UP, COS_VIEW_HALF_UP):
                continue  # outside ±90°: angle > VIEW_HALF
            j = nbr[k]
            dm = math.sqrt(d2)
            gap = dm - rad[i] - rad[j]
            if dm < 1e-12:
                continue
            px = cx / dm * gap
            py = cy / dm * gap
            g = gap if abs(gap) > 1e-6 else 1e-6
            w = 1.0 / (g * g)
            for s in range(ns):
                ux = vel[j, 0] - cand[ii, s, 0]
                uy = vel[j, 1] - cand[ii, s, 1]
                if umans:
                    nx = -cy
                    ny = cx
                    nu = nx * ux + ny * uy
                    ux += nx * nu
                    uy += ny * nu
                u2 = ux * ux + uy * uy
                ttca = 0.0 if u2 == 0.0 else -(px * ux + py * uy) / u2
                if ttca < 0.0:
                    ttca = 0.0
                dca = math.sqrt((px + ux * ttca) ** 2 + (py + uy * ttca) ** 2)
                num[s] += w * math.exp(-0.5 * ((ttca / s_ttca) ** 2 + (dca / s_dca) ** 2))
                den[s] += w
        for s in range(ns):
            vx = cand[ii, s, 0]
            vy = cand[ii, s, 1]
            alpha = angle_between(vx, vy, vpref[i, 0], vpref[i, 1])
            ds = math.sqrt(vx * vx + vy * vy) - pspeed[i]
            cm = 1.0 - (math.exp(-0.5 * (alpha / s_angle) ** 2) + math.exp(-0.5 * (ds / s_speed) ** 2)) / 2.0
            out[ii, s] = cm + (num[s] / den[s] if den[s] > 0.0 else 0.0)
    return out


@dataclass(frozen=True)
class TtcaDca(CostFunction):
    sigmaTtca: float = 1.0
    sigmaDca: float = 0.3
    sigmaAngle_goal: float = 2.0
    sigmaSpeed_goal: float = 2.0
    name = "TtcaDca"

    def cost(self, ctx, sel, cand):
        return _cost(sel, np.ascontiguousarray(cand, dtype=np.float64), *ctx.kernel_args(),
                     self.range ** 2, self.sigmaTtca, self.sigmaDca, self.sigmaAngle_goal,
                     self.sigmaSpeed_goal, self.umans_bugs)

    def gradient(self, ctx, sel):
        g = super().gradient(ctx, sel)
        v = ctx.vel[sel]
        vp = ctx.vpref[sel]
        nv = np.linalg.norm(v, axis=1)
        cross = v[:, 0] * vp[:, 1] - v[:, 1] * vp[:, 0]
        dot = np.einsum("nk,nk->n", v, vp)
        ridge = np.flatnonzero((nv > 0) & (dot < 0) & (np.abs(cross) <= 1e-12 * nv * np.abs(dot)))
        if ridge.size:  # α = π: one-sided difference towards a counterclockwise turn
            n = np.stack([-v[ridge, 1], v[ridge, 0]], axis=1) / nv[ridge, None]
            c = self.cost(ctx, sel[ridge], np.stack([v[ridge], v[ridge] + FD_DELTA * n], axis=1))
            gn = (c[:, 1] - c[:, 0]) / FD_DELTA
            g[ridge] += (gn - np.einsum("nk,nk->n", g[ridge], n))[:, None] * n
        return g
