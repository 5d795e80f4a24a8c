"""SocialForcesAvoidance: repulsion of the social force model (Helbing & Molnár, Phys. Rev. E 51, 1995).

Agent–agent: with R = x_i − x_j, the neighbour's step y = v_b Δt e_b (v_b = ‖v_j‖, e_b its
preferred direction, Δt = ``dt`` default 1 s) and the ellipse semi-minor axis

    2b = √((‖R‖ + ‖R − y‖)² − (v_b Δt)²),   V(b) = V0 · exp(−b/σ),

the force is F = −∇_R V(b) = (V0/σ) e^{−b/σ} (‖R‖+‖R−y‖)/(4b) · (R/‖R‖ + (R−y)/‖R−y‖),
scaled by 0.5 when the neighbour lies outside ±100° of the agent's velocity and 0 when the two
disks already overlap (contact forces take over). Obstacles: F = (U0/R) e^{−d/R} n̂ with d the
distance to the nearest point of the segment and n̂ the unit vector away from it.
Defaults (UMANS): dt 1, V0 2.1, sigma 0.3, U0 10, R 0.2, range 5, agentMass 1.

UMANS differences, reproduced with ``umans_bugs=True``:
- the XML value of ``U0`` is stored into V0 (both snapshots); by default U0 sets U0;
- UMANS reads ∇_R as "R times the derivative along R": F = R · (V0/σ) e^{−b/σ} db/d‖R‖ and
  F_obs = (x − nearest) · (U0/R) e^{−d/R}, i.e. both forces scale with the distance vector instead
  of its unit vector; by default the paper's gradient and unit normal are used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import prange

from crowdkit.geometry import nearest_on_segment
from crowdkit.sim._jit import kernel
from crowdkit.sim._geometry import angle_below
from crowdkit.sim.costs._base import ForceBasedFunction

_VIEW_HALF = 100.0 * math.pi / 180.0
_OUTSIDE_VIEW = 0.5
_COS_VIEW_HALF = math.cos(_VIEW_HALF)


@kernel
def _forces(sel, pos, vel, vpref, rad, indptr, nbr, rel, segs, range2,
            dtb, v0, sigma, u0, rr, umans):
    out = np.zeros((sel.shape[0], 2))
    # per-neighbour quantities (speed v_b and preferred direction e_b), computed once per agent
    n = vel.shape[0]
    speed = np.empty(n)
    e_b = np.zeros((n, 2))
    for j in range(n):
        speed[j] = math.sqrt(vel[j, 0] ** 2 + vel[j, 1] ** 2)
        pn = math.sqrt(vpref[j, 0] ** 2 + vpref[j, 1] ** 2)
        if pn > 0.0:
            e_b[j, 0] = vpref[j, 0] / pn
            e_b[j, 1] = vpref[j, 1] / pn
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        fx = 0.0
        fy = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            rx = -rel[k, 0]
            ry = -rel[k, 1]
            m1 = math.sqrt(rx * rx + ry * ry)
            if m1 * m1 > range2:
                continue
            j = nbr[k]
            if m1 <= rad[i] + rad[j]:
                continue
            vb = speed[j]
            ex = e_b[j, 0]
            ey = e_b[j, 1]
            yx = vb * dtb * ex
            yy = vb * dtb * ey
            r2x = rx - yx
            r2y = ry - yy
            m2 = math.sqrt(r2x * r2x + r2y * r2y)
            bsq = (m1 + m2) ** 2 - (vb * dtb) ** 2
            if bsq <= 0.0 or m2 <= 1e-12:
                continue
            b = 0.5 * math.sqrt(bsq)
            if b < 0.001:
                continue
            dvdb = v0 / sigma * math.exp(-b / sigma)  # −dV/db
            if umans:
                ym = math.sqrt(yx * yx + yy * yy)
                cosry = (rx * yx + ry * yy) / (m1 * ym) if ym > 0.0 else 0.0
                dm2 = (2.0 * m1 - 2.0 * ym * cosry) / (2.0 * m2)
                db = 2.0 * (m1 + m2) * (1.0 + dm2) / (8.0 * b)
                gx = rx * dvdb * db
                gy = ry * dvdb * db
            else:
                s = dvdb * (m1 + m2) / (4.0 * b)
                gx = s * (rx / m1 + r2x / m2)
                gy = s * (ry / m1 + r2y / m2)
            scale = 1.0 if angle_below(vel[i, 0], vel[i, 1], -rx, -ry, _VIEW_HALF, _COS_VIEW_HALF) else _OUTSIDE_VIEW
            fx += scale * gx
            fy += scale * gy
        px = pos[i, 0]
        py = pos[i, 1]
        for s_ in range(segs.shape[0]):
            cx, cy = nearest_on_segment(px, py, segs[s_, 0], segs[s_, 1], segs[s_, 2], segs[s_, 3])
            dx = px - cx
            dy = py - cy
            d = math.sqrt(dx * dx + dy * dy)
            if d < 0.001 or d * d > range2:
                continue
            mag = u0 / rr * math.exp(-d / rr)
            if umans:
                fx += dx * mag
                fy += dy * mag
            else:
                fx += dx / d * mag
                fy += dy / d * mag
        out[ii, 0] = fx
        out[ii, 1] = fy
    return out


@dataclass(frozen=True)
class SocialForcesAvoidance(ForceBasedFunction):
    dt: float = 1.0
    V0: float = 2.1
    sigma: float = 0.3
    U0: float = 10.0
    R: float = 0.2
    name = "SocialForcesAvoidance"

    @classmethod
    def from_xml(cls, params, *, umans_bugs=False):
        params = dict(params)
        if umans_bugs and "U0" in params:  # UMANS parses U0 into V0 and leaves U0 at its default
            params["V0"] = params.pop("U0")
        return cls(**params, umans_bugs=umans_bugs)

    def force(self, ctx, sel):
        return _forces(sel, ctx.pos, ctx.vel, ctx.vpref, ctx.rad, ctx.indptr, ctx.nbr, ctx.rel,
                       ctx.segs, self.range ** 2, self.dt, self.V0, self.sigma, self.U0, self.R,
                       self.umans_bugs)
