"""ORCA: optimal reciprocal collision avoidance (van den Berg, Guy, Lin & Manocha, ISRR 2011).

For each neighbour j within ``range`` the velocity obstacle of the pair (truncated at
τ = ``timeHorizon``, default 5 s; when already overlapping, truncated at the step Δt) gives the
smallest change u that leaves it; agent i takes half: the half-plane
ORCA_ij = {v : (v − (v_c + u/2)) · n ≥ 0}. The new velocity solves the linear program

    v* = argmin_{v ∈ ∩_j ORCA_ij, ‖v‖ ≤ v_max} ‖v − v_p‖

as RVO2 (and UMANS's copy of it) solve it: the incremental 2D LP (linearProgram1/2) and, when it
is infeasible, the 3D LP (linearProgram3) that minimises the largest violation from the line
where the 2D LP failed, with the half-planes in order of increasing neighbour distance (RVO2's
sorted neighbour list, UMANS's sorted k-d tree query; see ``solve_orca``).
``global`` optimisation returns v*; as a cost for sampling or gradients, C(v) = ‖v − v_p‖ inside
all half-planes and (max violation + 2 v_max) outside (UMANS). Obstacles are ignored, as in UMANS.

Symmetry breaking: not here but in the engine, for every policy (``crowdkit.sim.policy``: a seeded
draw of ε = 0.01 m/s added to the new velocity, i.e. to v* for ORCA). Without it, RVO2's
arithmetic keeps the ten agents of Circle10 in a touching ring around the centre for 100 s, each v*
on a vertex of its half-planes at ≈ 0; perturbing v_p (RVO2's Blocks example) does not release it.

UMANS difference, reproduced with ``umans_bugs=True``: for an already
overlapping pair UMANS uses the squared length |w|² where RVO2 uses |w| (w = v_i − v_j − p/Δt),
so the line's direction is not a unit vector and its point moves by ½(R/Δt − |w|²) w/|w|²:
overlapping neighbours constrain far less than in RVO2.

Dense crowds (measured on our Circle scenarios): the LP is infeasible for many agents in the
crowded centre, and the fallback only minimises the largest violation, so disks do overlap
(Circle25: ≈ 7 cm in RVO2 itself, up to ≈ 10 cm here where UMANS's a_max clamp and contact forces
come on top). Overlap-free runs: the simulation's ``prevent_overlaps`` option; a shorter
``range`` (2 m, ``policies/ORCA-ShortRange.xml``) also avoids the ring without ε.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from crowdkit.sim._jit import kernel
from crowdkit.sim.costs._base import CostFunction

_EPS = 1e-5


@njit(cache=True)
def _det(ax, ay, bx, by):
    return ax * by - ay * bx


@njit(cache=True)
def _orca_lines(i, vel, rad, indptr, nbr, rel, range2, time_horizon, dt, lines, keys, umans):
    """The half-planes of agent i (horizon ``time_horizon``) in ``lines``, their squared
    neighbour distances in ``keys``; returns their count.

    A row is (point_x, point_y, dir_x, dir_y); the feasible side is left of dir. Overlapping
    pairs use the step Δt as horizon (they must separate within one step); with ``umans``,
    UMANS's arithmetic there (|w|² where RVO2 has |w|, see the module docstring).
    """
    inv_th = 1.0 / time_horizon
    cnt = 0
    for k in range(indptr[i], indptr[i + 1]):
        px = rel[k, 0]
        py = rel[k, 1]
        dist2 = px * px + py * py
        if dist2 > range2:
            continue
        keys[cnt] = dist2
        j = nbr[k]
        vx = vel[i, 0] - vel[j, 0]
        vy = vel[i, 1] - vel[j, 1]
        r = rad[i] + rad[j]
        r2 = r * r
        if dist2 > r2:
            wx = vx - inv_th * px
            wy = vy - inv_th * py
            wl2 = wx * wx + wy * wy
            dot1 = wx * px + wy * py
            if dot1 < 0.0 and dot1 * dot1 > r2 * wl2:
                # the cut-off disk of radius R/τ is the nearest part of the velocity obstacle
                wl = math.sqrt(wl2)
                ux_ = wx / wl
                uy_ = wy / wl
                dx = uy_
                dy = -ux_
                ux = (r * inv_th - wl) * ux_
                uy = (r * inv_th - wl) * uy_
            else:
                leg = math.sqrt(dist2 - r2)
                if _det(px, py, wx, wy) > 0.0:
                    dx = (px * leg - py * r) / dist2
                    dy = (px * r + py * leg) / dist2
                else:
                    dx = -(px * leg + py * r) / dist2
                    dy = -(-px * r + py * leg) / dist2
                d2 = vx * dx + vy * dy
                ux = d2 * dx - vx
                uy = d2 * dy - vy
        else:
            inv_dt = 1.0 / dt
            wx = vx - inv_dt * px
            wy = vy - inv_dt * py
            wl = math.sqrt(wx * wx + wy * wy)
            if wl < 1e-12:
                continue
            if umans:  # UMANS takes the squared length |w|² for |w| here
                wl = wl * wl
            ux_ = wx / wl
            uy_ = wy / wl
            dx = uy_
            dy = -ux_
            ux = (r * inv_dt - wl) * ux_
            uy = (r * inv_dt - wl) * uy_
        lines[cnt, 0] = vel[i, 0] + 0.5 * ux
        lines[cnt, 1] = vel[i, 1] + 0.5 * uy
        lines[cnt, 2] = dx
        lines[cnt, 3] = dy
        cnt += 1
    return cnt


@njit(cache=True)
def _sort_by_distance(lines, keys):
    """Rows of ``lines`` in order of increasing ``keys`` (stable insertion sort, in place)."""
    for a in range(1, lines.shape[0]):
        kk = keys[a]
        r0, r1, r2, r3 = lines[a, 0], lines[a, 1], lines[a, 2], lines[a, 3]
        b = a
        while b > 0 and keys[b - 1] > kk:
            keys[b] = keys[b - 1]
            lines[b, 0] = lines[b - 1, 0]
            lines[b, 1] = lines[b - 1, 1]
            lines[b, 2] = lines[b - 1, 2]
            lines[b, 3] = lines[b - 1, 3]
            b -= 1
        keys[b] = kk
        lines[b, 0] = r0
        lines[b, 1] = r1
        lines[b, 2] = r2
        lines[b, 3] = r3


@njit(cache=True)
def _lp1(lines, no, radius, ox, oy, dir_opt, rx, ry):
    px = lines[no, 0]
    py = lines[no, 1]
    dx = lines[no, 2]
    dy = lines[no, 3]
    dot = px * dx + py * dy
    disc = dot * dot + radius * radius - (px * px + py * py)
    if disc < 0.0:
        return False, rx, ry
    sd = math.sqrt(disc)
    t_left = -dot - sd
    t_right = -dot + sd
    for i in range(no):
        den = _det(dx, dy, lines[i, 2], lines[i, 3])
        num = _det(lines[i, 2], lines[i, 3], px - lines[i, 0], py - lines[i, 1])
        if abs(den) <= _EPS:
            if num < 0.0:
                return False, rx, ry
            continue
        t = num / den
        if den >= 0.0:
            t_right = min(t_right, t)
        else:
            t_left = max(t_left, t)
        if t_left > t_right:
            return False, rx, ry
    if dir_opt:
        t = t_right if ox * dx + oy * dy > 0.0 else t_left
    else:
        t = dx * (ox - px) + dy * (oy - py)
        t = min(max(t, t_left), t_right)
    return True, px + t * dx, py + t * dy


@njit(cache=True)
def _lp2(lines, radius, ox, oy, dir_opt):
    if dir_opt:
        rx = ox * radius
        ry = oy * radius
    elif ox * ox + oy * oy > radius * radius:
        n = math.sqrt(ox * ox + oy * oy)
        rx = ox / n * radius
        ry = oy / n * radius
    else:
        rx = ox
        ry = oy
    for i in range(lines.shape[0]):
        if _det(lines[i, 2], lines[i, 3], lines[i, 0] - rx, lines[i, 1] - ry) > 0.0:
            ok, nx, ny = _lp1(lines, i, radius, ox, oy, dir_opt, rx, ry)
            if not ok:
                return i, rx, ry
            rx = nx
            ry = ny
    return lines.shape[0], rx, ry


@njit(cache=True)
def _lp3(lines, n_hard, begin, radius, rx, ry, proj):
    """Minimise the largest violation of the soft lines ``n_hard:`` over the disk ‖v‖ ≤ radius,
    keeping the first ``n_hard`` lines hard (RVO2's linearProgram3; ``proj`` is scratch)."""
    distance = 0.0
    for i in range(begin, lines.shape[0]):
        if _det(lines[i, 2], lines[i, 3], lines[i, 0] - rx, lines[i, 1] - ry) > distance:
            for j in range(n_hard):
                proj[j, 0] = lines[j, 0]
                proj[j, 1] = lines[j, 1]
                proj[j, 2] = lines[j, 2]
                proj[j, 3] = lines[j, 3]
            cnt = n_hard
            for j in range(n_hard, i):
                det = _det(lines[i, 2], lines[i, 3], lines[j, 2], lines[j, 3])
                if abs(det) <= _EPS:
                    if lines[i, 2] * lines[j, 2] + lines[i, 3] * lines[j, 3] > 0.0:
                        continue  # parallel and same direction: line j is never the binding one
                    qx = 0.5 * (lines[i, 0] + lines[j, 0])
                    qy = 0.5 * (lines[i, 1] + lines[j, 1])
                else:
                    t = _det(lines[j, 2], lines[j, 3], lines[i, 0] - lines[j, 0],
                             lines[i, 1] - lines[j, 1]) / det
                    qx = lines[i, 0] + t * lines[i, 2]
                    qy = lines[i, 1] + t * lines[i, 3]
                ddx = lines[j, 2] - lines[i, 2]
                ddy = lines[j, 3] - lines[i, 3]
                nn = math.sqrt(ddx * ddx + ddy * ddy)
                proj[cnt, 0] = qx
                proj[cnt, 1] = qy
                proj[cnt, 2] = ddx / nn
                proj[cnt, 3] = ddy / nn
                cnt += 1
            fail, nx, ny = _lp2(proj[:cnt], radius, -lines[i, 3], lines[i, 2], True)
            if fail >= cnt:
                rx = nx
                ry = ny
            distance = _det(lines[i, 2], lines[i, 3], lines[i, 0] - rx, lines[i, 1] - ry)
    return rx, ry


@njit(cache=True)
def solve_orca(lines, keys, vmax, ox, oy, proj):
    """v* of the ORCA linear program: the point of the disk ‖v‖ ≤ v_max closest to the preferred
    velocity (ox, oy) left of every line; when there is none, RVO2's 3D fallback, the velocity
    that minimises the largest violation (``proj`` is scratch of at least len(lines) rows).

    A feasible program has one optimum whatever the order of the lines, so the rows are sorted
    by neighbour distance ``keys`` (RVO2's and UMANS's order) only when the fallback is needed,
    where the order matters: the 2D LP is rerun in that order and the 3D LP starts where it
    failed. ``lines`` and ``keys`` may be reordered.
    """
    return solve_orca_hard(lines, keys, 0, vmax, ox, oy, proj)


@njit(cache=True)
def solve_orca_hard(lines, keys, n_hard, vmax, ox, oy, proj):
    """``solve_orca`` with the first ``n_hard`` lines hard (RVO2's obstacle lines): in the 3D
    fallback only the other lines may be violated; they alone are sorted by ``keys``."""
    fail, rx, ry = _lp2(lines, vmax, ox, oy, False)
    if fail < lines.shape[0]:
        _sort_by_distance(lines[n_hard:], keys[n_hard:])
        fail, rx, ry = _lp2(lines, vmax, ox, oy, False)
        rx, ry = _lp3(lines, n_hard, fail, vmax, rx, ry, proj)
    return rx, ry


@kernel
def _global(sel, vel, vpref, rad, vmax, indptr, nbr, rel, range2, th, dt, umans):
    """v* of agents ``sel``."""
    out = np.zeros((sel.shape[0], 2))
    # one scratch table for all agents: agent i owns rows indptr[i]:indptr[i+1] (thread-safe)
    lines_all = np.empty((indptr[-1], 4))
    proj_all = np.empty((indptr[-1], 4))
    keys_all = np.empty(indptr[-1])
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        lines = lines_all[indptr[i]:indptr[i + 1]]
        proj = proj_all[indptr[i]:indptr[i + 1]]
        keys = keys_all[indptr[i]:indptr[i + 1]]
        cnt = _orca_lines(i, vel, rad, indptr, nbr, rel, range2, th, dt, lines, keys, umans)
        rx, ry = solve_orca(lines[:cnt], keys[:cnt], vmax[i], vpref[i, 0], vpref[i, 1], proj)
        out[ii, 0] = rx
        out[ii, 1] = ry
    return out


@kernel
def _cost(sel, cand, vel, vpref, rad, vmax, indptr, nbr, rel, range2, th, dt, umans):
    out = np.empty((sel.shape[0], cand.shape[1]))
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        lines = np.empty((indptr[i + 1] - indptr[i], 4))
        keys = np.empty(indptr[i + 1] - indptr[i])
        n = _orca_lines(i, vel, rad, indptr, nbr, rel, range2, th, dt, lines, keys, umans)
        for s in range(cand.shape[1]):
            vx = cand[ii, s, 0]
            vy = cand[ii, s, 1]
            worst = -np.inf
            for q in range(n):
                worst = max(worst, _det(lines[q, 2], lines[q, 3], lines[q, 0] - vx, lines[q, 1] - vy))
            if worst <= 0.0:
                out[ii, s] = math.sqrt((vx - vpref[i, 0]) ** 2 + (vy - vpref[i, 1]) ** 2)
            else:
                out[ii, s] = worst + 2.0 * vmax[i]
    return out


@dataclass(frozen=True)
class ORCA(CostFunction):
    timeHorizon: float = 5.0
    name = "ORCA"

    def cost(self, ctx, sel, cand):
        return _cost(sel, np.ascontiguousarray(cand, dtype=np.float64), ctx.vel, ctx.vpref,
                     ctx.rad, ctx.max_speed, ctx.indptr, ctx.nbr, ctx.rel, self.range ** 2,
                     self.timeHorizon, ctx.dt, self.umans_bugs)

    def global_minimum(self, ctx, sel):
        return _global(sel, ctx.vel, ctx.vpref, ctx.rad, ctx.max_speed, ctx.indptr, ctx.nbr,
                       ctx.rel, self.range ** 2, self.timeHorizon, ctx.dt, self.umans_bugs)
