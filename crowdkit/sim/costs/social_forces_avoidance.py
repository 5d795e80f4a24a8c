"""SocialForcesAvoidance: repulsion of the social force model (Helbing & Molnár,
Phys. Rev. E 51, 1995).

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
from numba import njit, prange

from crowdkit.geometry import nearest_on_segment
from crowdkit.sim._jit import kernel
from crowdkit.sim.costs._base import ForceBasedFunction
from crowdkit.sim.costs._kernels import CHUNK, angle_below_norms, longest_list

_VIEW_HALF = 100.0 * math.pi / 180.0
_OUTSIDE_VIEW = 0.5
_COS_VIEW_HALF = math.cos(_VIEW_HALF)


@njit(cache=True, error_model="numpy")
def _pair_terms(m, work, range2, dtb, sigma, umans):
    """The terms of m neighbours from their columns of ``work`` (rows 0–5: R = x_i − x_j, v_b,
    e_b, r_i + r_j), branch-free (division by zero unchecked) so that the loop runs on vector
    registers: row 6 whether the pair acts (within range, not overlapping, b ≥ 0.001), 7 the
    exponent −b/σ, 12 ‖R‖, and either (default) 8 ‖R‖ + ‖R − y‖, 9 4b, 10–11 R/‖R‖ +
    (R − y)/‖R − y‖, or (UMANS) 8 db/d‖R‖."""
    if umans:
        _umans_terms(m, work, range2, dtb, sigma)
        return
    for e in range(m):
        rx = work[0, e]
        ry = work[1, e]
        vb = work[2, e]
        m1 = math.sqrt(rx * rx + ry * ry)
        r2x = rx - vb * dtb * work[3, e]
        r2y = ry - vb * dtb * work[4, e]
        m2 = math.sqrt(r2x * r2x + r2y * r2y)
        bsq = (m1 + m2) * (m1 + m2) - (vb * dtb) * (vb * dtb)
        b = 0.5 * math.sqrt(bsq)
        off = (m1 * m1 > range2) | (m1 <= work[5, e]) | (bsq <= 0.0) | (m2 <= 1e-12) | (b < 0.001)
        work[6, e] = 0.0 if off else 1.0
        work[7, e] = -b / sigma
        work[12, e] = m1
        work[8, e] = m1 + m2
        work[9, e] = 4.0 * b
        work[10, e] = rx / m1 + r2x / m2
        work[11, e] = ry / m1 + r2y / m2


@njit(cache=True, error_model="numpy")
def _umans_terms(m, work, range2, dtb, sigma):
    """:func:`_pair_terms` with UMANS's force (module docstring)."""
    for e in range(m):
        rx = work[0, e]
        ry = work[1, e]
        vb = work[2, e]
        m1 = math.sqrt(rx * rx + ry * ry)
        yx = vb * dtb * work[3, e]
        yy = vb * dtb * work[4, e]
        r2x = rx - yx
        r2y = ry - yy
        m2 = math.sqrt(r2x * r2x + r2y * r2y)
        bsq = (m1 + m2) * (m1 + m2) - (vb * dtb) * (vb * dtb)
        b = 0.5 * math.sqrt(bsq)
        off = (m1 * m1 > range2) | (m1 <= work[5, e]) | (bsq <= 0.0) | (m2 <= 1e-12) | (b < 0.001)
        work[6, e] = 0.0 if off else 1.0
        work[7, e] = -b / sigma
        work[12, e] = m1
        ym = math.sqrt(yx * yx + yy * yy)
        cosry = (rx * yx + ry * yy) / (m1 * ym)
        cosry = cosry if ym > 0.0 else 0.0
        dm2 = (2.0 * m1 - 2.0 * ym * cosry) / (2.0 * m2)
        work[8, e] = 2.0 * (m1 + m2) * (1.0 + dm2) / (8.0 * b)


@njit(cache=True)
def _view_scales(m, work, vx, vy, nv):
    """Row 13 of ``work``: 1 where the neighbour at x_i + (−row 0, −row 1) lies within ±100° of
    v_i, 0.5 where it lies outside, 0 where the cosine is too close to cos 100° for this
    division-free test (then ``angle_below_norms`` decides); as ``angle_below_norms`` with the
    norms ‖v_i‖ = nv and row 12, in a vector loop."""
    hi = _COS_VIEW_HALF + 2e-9
    lo = _COS_VIEW_HALF - 2e-9
    for e in range(m):
        bx = -work[0, e]  # x_j − x_i
        by = -work[1, e]
        dot = vx * bx + vy * by
        den = nv * work[12, e]
        scale = 1.0 if dot > hi * den else (_OUTSIDE_VIEW if dot < lo * den else 0.0)
        work[13, e] = 1.0 if (nv < 1e-12) | (work[12, e] < 1e-12) else scale


@kernel
def _forces(sel, pos, vel, vpref, rad, indptr, nbr, rel, segs, range2,
            dtb, v0, sigma, u0, rr, umans):
    n_sel = sel.shape[0]
    out = np.zeros((n_sel, 2))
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
    width = max(longest_list(sel, indptr), 1)
    for c in prange((n_sel + CHUNK - 1) // CHUNK):
        work = np.empty((14, width))
        for ii in range(c * CHUNK, min(n_sel, (c + 1) * CHUNK)):
            i = sel[ii]
            lo = indptr[i]
            m = indptr[i + 1] - lo
            for e in range(m):
                j = nbr[lo + e]
                work[0, e] = -rel[lo + e, 0]
                work[1, e] = -rel[lo + e, 1]
                work[2, e] = speed[j]
                work[3, e] = e_b[j, 0]
                work[4, e] = e_b[j, 1]
                work[5, e] = rad[i] + rad[j]
            _pair_terms(m, work, range2, dtb, sigma, umans)
            vix = vel[i, 0]
            viy = vel[i, 1]
            nvi = math.sqrt(vix * vix + viy * viy)
            _view_scales(m, work, vix, viy, nvi)
            fx = 0.0
            fy = 0.0
            for e in range(m):
                if work[6, e] == 0.0:
                    continue
                dvdb = v0 / sigma * math.exp(work[7, e])  # −dV/db
                if umans:
                    gx = work[0, e] * dvdb * work[8, e]
                    gy = work[1, e] * dvdb * work[8, e]
                else:
                    s = dvdb * work[8, e] / work[9, e]
                    gx = s * work[10, e]
                    gy = s * work[11, e]
                scale = work[13, e]
                if scale == 0.0:  # near the edge of the view: decided as angle_below does
                    seen = angle_below_norms(vix, viy, nvi, -work[0, e], -work[1, e], work[12, e],
                                             _VIEW_HALF, _COS_VIEW_HALF)
                    scale = 1.0 if seen else _OUTSIDE_VIEW
                fx += scale * gx
                fy += scale * gy
            px = pos[i, 0]
            py = pos[i, 1]
            for s_ in range(segs.shape[0]):
                cx, cy = nearest_on_segment(px, py, segs[s_, 0], segs[s_, 1], segs[s_, 2],
                                            segs[s_, 3])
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
