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

UMANS differences, reproduced with ``umans_bugs=True``: UMANS also adds
n (n·u) to u with the *unnormalised* normal n = (−(x_j − x_i)_y, (x_j − x_i)_x), which scales with
the squared distance; by default u is the plain relative velocity. And although its header says
the numerical gradient is used, UMANS's 2020 code overrides it with the polar one of Dutra et al.
(``_umans_gradient``): ∂C/∂θ and ∂C/∂s from the paper's ttca/dca derivatives (weights 1/‖p‖²,
pairs with ‖u‖² ≤ 0.001 skipped), plus ∂C_m/∂θ = α/(2σ_angle²) e^{−½(α/σ_angle)²} with α the
signed angle from v to v_p (+π when opposite) and ∂C_m/∂s likewise; rotated to velocity space as
R(sin g_θ · s, (1 − cos g_θ) s + g_s), R = [(d_y, −d_x), d], d = v/‖v‖ (v_p's when ‖v‖² < 0.01).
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


_EPS = 0.001  # UMANS's threshold for unreliable ttca/dca derivatives


@kernel
def _umans_gradient(sel, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel, segs,
                    range2, s_ttca, s_dca, s_angle, s_speed):
    """UMANS's polar gradient of TtcaDca at the current velocity (module docstring)."""
    out = np.zeros((sel.shape[0], 2))
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        vx = vel[i, 0]
        vy = vel[i, 1]
        g_th = 0.0
        g_s = 0.0
        total = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            cx = rel[k, 0]
            cy = rel[k, 1]
            d2 = cx * cx + cy * cy
            if d2 > range2 or d2 < 1e-24:
                continue
            if not angle_below(cx, cy, vx, vy, VIEW_HALF_UP, COS_VIEW_HALF_UP):
                continue
            j = nbr[k]
            dm = math.sqrt(d2)
            px = cx / dm * (dm - rad[i] - rad[j])
            py = cy / dm * (dm - rad[i] - rad[j])
            ux0 = vel[j, 0] - vx
            uy0 = vel[j, 1] - vy
            nu = -cy * ux0 + cx * uy0
            ux = ux0 - cy * nu
            uy = uy0 + cx * nu
            u2 = ux * ux + uy * uy
            ttca = 0.0 if u2 == 0.0 else -(px * ux + py * uy) / u2
            if ttca < 0.0:
                ttca = 0.0
            wx = px + ux * ttca
            wy = py + uy * ttca
            dca = math.sqrt(wx * wx + wy * wy)
            if u2 <= _EPS:
                continue
            rotx = uy
            roty = -ux
            um = math.sqrt(u2)
            nx = ux / um
            ny = uy / um
            gta = 0.0
            gts = 0.0
            if abs(ttca) > _EPS:
                qx = px + 2.0 * ttca * ux
                qy = py + 2.0 * ttca * uy
                gta = -(qx * rotx + qy * roty) / u2
                gts = (qx * nx + qy * ny) / u2
            gda = 0.0
            gds = 0.0
            if abs(dca) > _EPS:
                gda = (wx * (gta * ux + ttca * rotx) + wy * (gta * uy + ttca * roty)) / dca
                gds = (wx * (gts * ux - ttca * nx) + wy * (gts * uy - ttca * ny)) / dca
            c = math.exp(-0.5 * ((ttca / s_ttca) ** 2 + (dca / s_dca) ** 2))
            tf = ttca / (s_ttca * s_ttca)
            df = dca / (s_dca * s_dca)
            w = 1.0 / (px * px + py * py)
            total += w
            g_th += -c * (gta * tf + gda * df) * w
            g_s += -c * (gts * tf + gds * df) * w
        if total > 0.0:
            g_th /= total
            g_s /= total
        alpha = angle_between(vx, vy, vpref[i, 0], vpref[i, 1])
        if vx * vpref[i, 1] - vy * vpref[i, 0] < 0.0:
            alpha = -alpha
        speed = math.sqrt(vx * vx + vy * vy)
        ds = speed - pspeed[i]
        g_th += alpha / (2.0 * s_angle * s_angle) * math.exp(-0.5 * (alpha / s_angle) ** 2)
        g_s += ds / (2.0 * s_speed * s_speed) * math.exp(-0.5 * (ds / s_speed) ** 2)
        if vx * vx + vy * vy < 0.01:
            speed = math.sqrt(vpref[i, 0] ** 2 + vpref[i, 1] ** 2)
            dx = vpref[i, 0] / speed if speed > 0.0 else 0.0
            dy = vpref[i, 1] / speed if speed > 0.0 else 0.0
        else:
            dx = vx / speed
            dy = vy / speed
        a = math.sin(g_th) * speed
        b = (1.0 - math.cos(g_th)) * speed + g_s
        out[ii, 0] = a * dy + b * dx
        out[ii, 1] = -a * dx + b * dy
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
        if self.umans_bugs:
            return _umans_gradient(sel, *ctx.kernel_args(), self.range ** 2, self.sigmaTtca,
                                   self.sigmaDca, self.sigmaAngle_goal, self.sigmaSpeed_goal)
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
