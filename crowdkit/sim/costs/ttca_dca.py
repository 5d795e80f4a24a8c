"""TtcaDca: vision-based steering on time and distance to closest approach (Dutra, Marques,
Cavalcante-Neto, Vidal & Pettré, Eurographics 2017, "Gradient-based steering for vision-based
crowd simulation algorithms").

For each neighbour j within ``range`` and inside ±90° of the agent's current velocity, with
p = (x_j − x_i)·(1 − (r_i + r_j)/‖x_j − x_i‖) (gap between the disks) and u = v_j − v:

    ttca = max(0, −p·u/‖u‖²),  dca = ‖p + ttca u‖,
    C_o = Σ_j w_j exp(−½((ttca/σ_ttca)² + (dca/σ_dca)²)) / Σ_j w_j,
    w_j = 1/(‖x_j − x_i‖ − r_i − r_j)²,
    C_m = 1 − (exp(−½(α/σ_angle)²) + exp(−½(Δs/σ_speed)²))/2,  α = ∠(v, v_p), Δs = ‖v‖ − v_pref,
    C(v) = C_o + C_m.

w_j stands in for the pixels neighbour j covers in the original rendering. Gradient: the
central difference of C, except on the ridge α = π (v exactly opposite to v_p), where the
lateral component is the one-sided difference towards a counterclockwise turn. No obstacles
(as UMANS). Defaults (UMANS names): sigmaTtca 1, sigmaDca 0.3, sigmaAngle_goal 2,
sigmaSpeed_goal 2, range 5. ``umans_bugs=True``: u also gets n (n·u) with the unnormalised
normal n = (−(x_j − x_i)_y, (x_j − x_i)_x), and the gradient is UMANS's polar one of Dutra et
al. (``_umans_gradient``). Why: docs/simulator.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from crowdkit.sim._geometry import angle_below, angle_between
from crowdkit.sim._jit import kernel
from crowdkit.sim.costs._base import _FD_OFFSETS, FD_DELTA, CostFunction
from crowdkit.sim.costs._kernels import CHUNK, angle_below_norms, longest_list

VIEW_HALF = math.pi / 2.0
# angle ≤ π/2 ⇔ angle < nextafter(π/2): lets angle_below decide "> VIEW_HALF" exactly
VIEW_HALF_UP = float(np.nextafter(VIEW_HALF, 4.0))
COS_VIEW_HALF_UP = math.cos(VIEW_HALF_UP)
_FD_X = np.ascontiguousarray(_FD_OFFSETS[:, 0])  # the four candidates v_c + offset of the
_FD_Y = np.ascontiguousarray(_FD_OFFSETS[:, 1])  # central difference (CostFunction.gradient)


@njit(cache=True, error_model="numpy")
def _exponents(m, px, py, ux, uy, s_ttca, s_dca, arg):
    """arg[e] = −½((ttca/σ_ttca)² + (dca/σ_dca)²) of pairs e < m (gap p, relative velocity u);
    branch-free (and division by zero unchecked), so the loop runs on vector registers."""
    for e in range(m):
        u2 = ux[e] * ux[e] + uy[e] * uy[e]
        t = -(px[e] * ux[e] + py[e] * uy[e]) / u2
        t = 0.0 if u2 == 0.0 else t
        t = 0.0 if t < 0.0 else t
        dx = px[e] + ux[e] * t
        dy = py[e] + uy[e] * t
        dca = math.sqrt(dx * dx + dy * dy)
        a = t / s_ttca
        b = dca / s_dca
        arg[e] = -0.5 * (a * a + b * b)


@njit(cache=True, inline="always", error_model="numpy")
def _agent_cost(i, ns, work, out, vel, vpref, rad, pspeed, indptr, nbr, rel, range2, s_ttca,
                s_dca, s_angle, s_speed, umans):
    """C(v) of agent i at the ns candidates in rows 0–1 of ``work`` → out[:ns].

    ``work`` (8, ≥ max(ns, m·ns)) holds the candidates and the per-pair terms of the m
    neighbours in view; the pair terms are set first, the exponents computed in one vector loop,
    and the sums then run as in the formula: over neighbours in list order, per candidate."""
    cvx = work[0]
    cvy = work[1]
    px_ = work[2]
    py_ = work[3]
    ux_ = work[4]
    uy_ = work[5]
    arg = work[6]
    wgt = work[7]
    vix = vel[i, 0]
    viy = vel[i, 1]
    nvi = math.sqrt(vix * vix + viy * viy)
    m = 0
    for k in range(indptr[i], indptr[i + 1]):
        cx = rel[k, 0]
        cy = rel[k, 1]
        d2 = cx * cx + cy * cy
        if d2 >= range2:
            continue
        dm = math.sqrt(d2)
        if dm < 1e-12:
            continue
        if not angle_below_norms(cx, cy, dm, vix, viy, nvi, VIEW_HALF_UP, COS_VIEW_HALF_UP):
            continue  # outside ±90°: angle > VIEW_HALF
        j = nbr[k]
        gap = dm - rad[i] - rad[j]
        px = cx / dm * gap
        py = cy / dm * gap
        g = gap if abs(gap) > 1e-6 else 1e-6
        wgt[m] = 1.0 / (g * g)
        for s in range(ns):
            e = m * ns + s
            ux = vel[j, 0] - cvx[s]
            uy = vel[j, 1] - cvy[s]
            if umans:
                nx = -cy
                ny = cx
                nu = nx * ux + ny * uy
                ux += nx * nu
                uy += ny * nu
            px_[e] = px
            py_[e] = py
            ux_[e] = ux
            uy_[e] = uy
        m += 1
    _exponents(m * ns, px_, py_, ux_, uy_, s_ttca, s_dca, arg)
    for s in range(ns):
        out[s] = 0.0
    den = 0.0
    for q in range(m):
        w = wgt[q]
        for s in range(ns):
            out[s] += w * math.exp(arg[q * ns + s])
        den += w
    vpx = vpref[i, 0]
    vpy = vpref[i, 1]
    nvp = math.sqrt(vpx * vpx + vpy * vpy)
    for s in range(ns):
        vx = cvx[s]
        vy = cvy[s]
        speed = math.sqrt(vx * vx + vy * vy)
        alpha = 0.0  # angle_between(v, v_p) with both norms at hand
        if not (speed < 1e-12 or nvp < 1e-12):
            cos = (vx * vpx + vy * vpy) / (speed * nvp)
            if cos > 1.0:
                cos = 1.0
            elif cos < -1.0:
                cos = -1.0
            alpha = math.acos(cos)
        ds = speed - pspeed[i]
        cm = 1.0 - (math.exp(-0.5 * (alpha / s_angle) ** 2)
                    + math.exp(-0.5 * (ds / s_speed) ** 2)) / 2.0
        out[s] = cm + (out[s] / den if den > 0.0 else 0.0)


@kernel(error_model="numpy")
def _cost(sel, cand, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel, segs,
          range2, s_ttca, s_dca, s_angle, s_speed, umans):
    n = sel.shape[0]
    ns = cand.shape[1]
    out = np.empty((n, ns))
    width = max(longest_list(sel, indptr), 1) * ns
    for c in prange((n + CHUNK - 1) // CHUNK):
        work = np.empty((8, width))
        for ii in range(c * CHUNK, min(n, (c + 1) * CHUNK)):
            for s in range(ns):
                work[0, s] = cand[ii, s, 0]
                work[1, s] = cand[ii, s, 1]
            _agent_cost(sel[ii], ns, work, out[ii], vel, vpref, rad, pspeed, indptr, nbr, rel,
                        range2, s_ttca, s_dca, s_angle, s_speed, umans)
    return out


@kernel(error_model="numpy")
def _gradient(sel, pos, vel, vpref, rad, pspeed, vmax, goal, view, indptr, nbr, rel, segs,
              range2, s_ttca, s_dca, s_angle, s_speed, umans):
    """The default gradient at v_c (class docstring): the central difference of :func:`_cost`
    with δ = FD_DELTA (0 where not finite), and on the ridge α = π the lateral one-sided
    difference towards a counterclockwise turn; the same arithmetic as those formulas in NumPy."""
    n = sel.shape[0]
    out = np.empty((n, 2))
    width = max(longest_list(sel, indptr), 1) * 4
    for c in prange((n + CHUNK - 1) // CHUNK):
        work = np.empty((8, width))
        cost = np.empty(4)
        for ii in range(c * CHUNK, min(n, (c + 1) * CHUNK)):
            i = sel[ii]
            vx = vel[i, 0]
            vy = vel[i, 1]
            for s in range(4):
                work[0, s] = vx + _FD_X[s]
                work[1, s] = vy + _FD_Y[s]
            _agent_cost(i, 4, work, cost, vel, vpref, rad, pspeed, indptr, nbr, rel, range2,
                        s_ttca, s_dca, s_angle, s_speed, umans)
            gx = (cost[0] - cost[1]) / (2 * FD_DELTA)
            gy = (cost[2] - cost[3]) / (2 * FD_DELTA)
            gx = gx if math.isfinite(gx) else 0.0
            gy = gy if math.isfinite(gy) else 0.0
            nv = math.sqrt(vx * vx + vy * vy)
            cross = vx * vpref[i, 1] - vy * vpref[i, 0]
            dot = vx * vpref[i, 0] + vy * vpref[i, 1]
            if nv > 0.0 and dot < 0.0 and abs(cross) <= 1e-12 * nv * abs(dot):
                nx = -vy / nv  # α = π: one-sided difference towards a counterclockwise turn
                ny = vx / nv
                work[0, 0] = vx
                work[1, 0] = vy
                work[0, 1] = vx + FD_DELTA * nx
                work[1, 1] = vy + FD_DELTA * ny
                _agent_cost(i, 2, work, cost, vel, vpref, rad, pspeed, indptr, nbr, rel, range2,
                            s_ttca, s_dca, s_angle, s_speed, umans)
                lateral = (cost[1] - cost[0]) / FD_DELTA - (gx * nx + gy * ny)
                gx += lateral * nx
                gy += lateral * ny
            out[ii, 0] = gx
            out[ii, 1] = gy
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
        args = (sel, *ctx.kernel_args(), self.range ** 2, self.sigmaTtca, self.sigmaDca,
                self.sigmaAngle_goal, self.sigmaSpeed_goal)
        if self.umans_bugs:
            return _umans_gradient(*args)
        return _gradient(*args, False)
