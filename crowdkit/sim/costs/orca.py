"""ORCA: optimal reciprocal collision avoidance (van den Berg, Guy, Lin & Manocha, ISRR 2011).

For each neighbour j within ``range`` the velocity obstacle of the pair (truncated at
τ = ``timeHorizon``, default 5 s; when already overlapping, truncated at the step Δt) gives the
smallest change u that leaves it; agent i takes half: the half-plane
ORCA_ij = {v : (v − (v_c + u/2)) · n ≥ 0}. The new velocity solves the linear program

    v* = argmin_{v ∈ ∩_j ORCA_ij, ‖v‖ ≤ v_max} ‖v − v_p‖

as RVO2 (and UMANS's copy of it) solve it: the incremental 2D LP (linearProgram1/2) and, when it
is infeasible, the 3D LP (linearProgram3) that minimises the largest violation, with the
half-planes nearest first (see ``solve_orca``). ``maxNeighbors`` = k > 0 keeps only the k nearest
neighbours (RVO2's parameter; CrowdNav's humans use 10); the default 0 keeps all, as UMANS.
``global`` optimisation returns v*; as a cost, C(v) = ‖v − v_p‖ inside all half-planes and
(max violation + 2 v_max) outside (UMANS).
Obstacles (``timeHorizonObst`` τ_O > 0, RVO2's, not UMANS's): the polygons' edges facing the agent
within τ_O v_max + r enter as RVO2's hard half-planes (``obstacle_lines``), ahead of the
neighbours'; the default τ_O = 0 ignores obstacles as UMANS's ORCA does.
``umans_bugs=True``: for an overlapping pair UMANS uses |w|² where RVO2 uses |w|
(w = v_i − v_j − p/Δt), a non-unit line direction. Symmetry breaking, overlaps in dense crowds
and their measured reasons: docs/simulator.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from crowdkit.geometry import obstacle_vertices
from crowdkit.sim._jit import kernel
from crowdkit.sim.costs._base import CostFunction
from crowdkit.sim.neighbours import nearest_neighbours

_EPS = 1e-5


@njit(cache=True)
def _det(ax, ay, bx, by):
    return ax * by - ay * bx


@njit(cache=True)
def _insert_sorted(keys, items, m, key, item):
    """Insert (key, item) into the first m entries of ``keys``, ``items`` (sorted by key), after
    the entries of equal key (stable): entries m and beyond are overwritten from m on."""
    b = m
    while b > 0 and keys[b - 1] > key:
        keys[b] = keys[b - 1]
        items[b] = items[b - 1]
        b -= 1
    keys[b] = key
    items[b] = item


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
def _leg(rx, ry, r, d2, left):
    """Unit direction of the tangent from the agent to the disk of radius r at the vertex
    (rx, ry), d2 = rx² + ry² > r²: the left or the right one."""
    leg = math.sqrt(d2 - r * r)
    if left:
        return (rx * leg - ry * r) / d2, (rx * r + ry * leg) / d2
    return (rx * leg + ry * r) / d2, (-rx * r + ry * leg) / d2


@njit(cache=True)
def _touching_line(lines, cnt, dx, dy):
    """Row ``cnt`` of ``lines``: the half-plane through v = 0 with direction (dx, dy), for an
    obstacle already touched (no velocity towards it); returns cnt + 1."""
    lines[cnt, 0] = 0.0
    lines[cnt, 1] = 0.0
    lines[cnt, 2] = dx
    lines[cnt, 3] = dy
    return cnt + 1


@njit(cache=True)
def obstacle_lines(px, py, vx, vy, r, vmax, tau, opt, onext, oprev, odir, oconvex, lines, order,
                   dist):
    """RVO2's half-planes for static obstacles of an agent at (px, py) with velocity (vx, vy),
    radius r, speed limit v_max, obstacle horizon τ_O (``ObstacleVertices`` arrays ``opt`` …);
    returns their count, written to ``lines`` in RVO2's order (``order``, ``dist``: scratch of
    len(opt)). Returns 0 when τ_O ≤ 0.

    The edges k → next[k] that face the agent (it is on their right) within τ_O v_max + r are
    taken nearest first; an edge whose truncated velocity obstacle lies inside the lines built
    so far is skipped. The agent takes full responsibility (the obstacle does not move): the
    line passes through the projection of v_c onto the velocity obstacle {v : the disk reaches
    the edge within τ_O}, bounded by the cut-off segment between the vertices/τ_O (disks of radius
    r/τ_O) and by the tangent legs at convex vertices (a leg pointing into the neighbouring edge is
    replaced by that edge, and v_c projected on such a "foreign" leg adds no line). An agent
    already touching the edge gets the line through 0 that forbids moving into it.
    """
    m = opt.shape[0]
    if tau <= 0.0 or m == 0:
        return 0
    range2 = (tau * vmax + r) ** 2
    n = 0
    for k in range(m):
        ax = opt[k, 0]
        ay = opt[k, 1]
        ex = opt[onext[k], 0] - ax
        ey = opt[onext[k], 1] - ay
        if _det(ax - px, ay - py, ex, ey) >= 0.0:
            continue  # the agent is on the edge's left (closed) side
        s = ((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey)
        s = min(max(s, 0.0), 1.0)
        d2 = (ax + s * ex - px) ** 2 + (ay + s * ey - py) ** 2
        if d2 >= range2:
            continue
        _insert_sorted(dist, order, n, d2, k)  # after equal distances (RVO2's stable order)
        n += 1
    inv = 1.0 / tau
    r2 = r * r
    cnt = 0
    for q in range(n):
        v1 = order[q]
        v2 = onext[v1]
        r1x = opt[v1, 0] - px
        r1y = opt[v1, 1] - py
        r2x = opt[v2, 0] - px
        r2y = opt[v2, 1] - py
        covered = False
        for j in range(cnt):
            if (_det(inv * r1x - lines[j, 0], inv * r1y - lines[j, 1], lines[j, 2], lines[j, 3])
                    - inv * r >= -_EPS and
                    _det(inv * r2x - lines[j, 0], inv * r2y - lines[j, 1], lines[j, 2], lines[j, 3])
                    - inv * r >= -_EPS):
                covered = True
                break
        if covered:
            continue
        d1 = r1x * r1x + r1y * r1y
        d2 = r2x * r2x + r2y * r2y
        ox = r2x - r1x
        oy = r2y - r1y
        s = (-r1x * ox - r1y * oy) / (ox * ox + oy * oy)
        dline = (-r1x - s * ox) ** 2 + (-r1y - s * oy) ** 2
        # already touching: a vertex or the edge itself
        if s < 0.0 and d1 <= r2:
            if oconvex[v1]:
                nn = math.sqrt(d1)
                cnt = _touching_line(lines, cnt, -r1y / nn, r1x / nn)
            continue
        if s > 1.0 and d2 <= r2:
            # the next edge handles it unless the agent sees this vertex from this edge's side
            if oconvex[v2] and _det(r2x, r2y, odir[v2, 0], odir[v2, 1]) >= 0.0:
                nn = math.sqrt(d2)
                cnt = _touching_line(lines, cnt, -r2y / nn, r2x / nn)
            continue
        if 0.0 <= s < 1.0 and dline <= r2:
            cnt = _touching_line(lines, cnt, -odir[v1, 0], -odir[v1, 1])
            continue
        # the legs; seen obliquely, both come from one vertex
        if s < 0.0 and dline <= r2:
            if not oconvex[v1]:
                continue
            v2 = v1
            lx, ly = _leg(r1x, r1y, r, d1, True)
            rx_, ry_ = _leg(r1x, r1y, r, d1, False)
        elif s > 1.0 and dline <= r2:
            if not oconvex[v2]:
                continue
            v1 = v2
            lx, ly = _leg(r2x, r2y, r, d2, True)
            rx_, ry_ = _leg(r2x, r2y, r, d2, False)
        else:
            if oconvex[v1]:
                lx, ly = _leg(r1x, r1y, r, d1, True)
            else:  # a concave vertex: the leg continues the cut-off line
                lx, ly = -odir[v1, 0], -odir[v1, 1]
            if oconvex[v2]:
                rx_, ry_ = _leg(r2x, r2y, r, d2, False)
            else:
                rx_, ry_ = odir[v1, 0], odir[v1, 1]
        # a leg that points into the neighbouring edge is replaced by it ("foreign" leg)
        left_foreign = False
        right_foreign = False
        pv = oprev[v1]
        if oconvex[v1] and _det(lx, ly, -odir[pv, 0], -odir[pv, 1]) >= 0.0:
            lx, ly = -odir[pv, 0], -odir[pv, 1]
            left_foreign = True
        if oconvex[v2] and _det(rx_, ry_, odir[v2, 0], odir[v2, 1]) <= 0.0:
            rx_, ry_ = odir[v2, 0], odir[v2, 1]
            right_foreign = True
        # cut-off centres (vertices / τ_O) and where v_c projects
        c1x = inv * (opt[v1, 0] - px)
        c1y = inv * (opt[v1, 1] - py)
        c2x = inv * (opt[v2, 0] - px)
        c2y = inv * (opt[v2, 1] - py)
        cvx = c2x - c1x
        cvy = c2y - c1y
        single = v1 == v2
        if single:
            t = 0.5
        else:
            t = ((vx - c1x) * cvx + (vy - c1y) * cvy) / (cvx * cvx + cvy * cvy)
        t_left = (vx - c1x) * lx + (vy - c1y) * ly
        t_right = (vx - c2x) * rx_ + (vy - c2y) * ry_
        if (t < 0.0 and t_left < 0.0) or (single and t_left < 0.0 and t_right < 0.0):
            cx, cy = c1x, c1y  # onto the left cut-off circle
        elif t > 1.0 and t_right < 0.0:
            cx, cy = c2x, c2y  # onto the right cut-off circle
        else:
            cx = np.nan
            cy = np.nan
        if not np.isnan(cx):
            wx = vx - cx
            wy = vy - cy
            wl = math.sqrt(wx * wx + wy * wy)
            if wl < 1e-12:
                continue
            wx /= wl
            wy /= wl
            lines[cnt, 0] = cx + r * inv * wx
            lines[cnt, 1] = cy + r * inv * wy
            lines[cnt, 2] = wy
            lines[cnt, 3] = -wx
            cnt += 1
            continue
        # onto the cut-off segment, the left leg or the right leg, whichever is nearest to v_c
        inf = np.inf
        dc = inf if (t < 0.0 or t > 1.0 or single) else \
            (vx - c1x - t * cvx) ** 2 + (vy - c1y - t * cvy) ** 2
        dl = inf if t_left < 0.0 else (vx - c1x - t_left * lx) ** 2 + (vy - c1y - t_left * ly) ** 2
        dr = inf if t_right < 0.0 else \
            (vx - c2x - t_right * rx_) ** 2 + (vy - c2y - t_right * ry_) ** 2
        if dc <= dl and dc <= dr:
            dx, dy = -odir[v1, 0], -odir[v1, 1]
            bx, by = c1x, c1y
        elif dl <= dr:
            if left_foreign:
                continue
            dx, dy = lx, ly
            bx, by = c1x, c1y
        else:
            if right_foreign:
                continue
            dx, dy = -rx_, -ry_
            bx, by = c2x, c2y
        lines[cnt, 0] = bx - r * inv * dy
        lines[cnt, 1] = by + r * inv * dx
        lines[cnt, 2] = dx
        lines[cnt, 3] = dy
        cnt += 1
    return cnt


@njit(cache=True)
def _sort_by_distance(lines, keys, tmp):
    """Rows of ``lines`` in order of increasing ``keys`` ≥ 0, stable, in place (``tmp``: scratch
    of at least as many rows).

    Beyond 32 rows a bucket pass first (n buckets of equal width in k, i.e. of equal area for
    squared distances, a stable counting sort); then insertion sort, which then only moves
    entries within a bucket: the same order as a stable sort, in O(n) for a crowd's spread of
    distances instead of insertion sort's O(n²) (4× faster on 150 lines). Both passes move
    (key, row index) pairs; the rows are gathered once at the end."""
    n = lines.shape[0]
    kmax = 0.0
    for a in range(n):
        kmax = max(kmax, keys[a])
    row = np.arange(n)
    sk = keys.copy()
    if n > 32 and kmax > 0.0:
        scale = n / kmax
        start = np.zeros(n + 1, dtype=np.int64)
        bucket = np.empty(n, dtype=np.int64)
        for a in range(n):
            b = min(max(int(keys[a] * scale), 0), n - 1)  # monotone in k: buckets keep the order
            bucket[a] = b
            start[b + 1] += 1
        for b in range(n):
            start[b + 1] += start[b]
        for a in range(n):
            p = start[bucket[a]]
            start[bucket[a]] = p + 1
            row[p] = a
            sk[p] = keys[a]
    for a in range(1, n):
        _insert_sorted(sk, row, a, sk[a], row[a])
    for a in range(n):
        r = row[a]
        tmp[a, 0] = lines[r, 0]
        tmp[a, 1] = lines[r, 1]
        tmp[a, 2] = lines[r, 2]
        tmp[a, 3] = lines[r, 3]
    for a in range(n):
        lines[a, 0] = tmp[a, 0]
        lines[a, 1] = tmp[a, 1]
        lines[a, 2] = tmp[a, 2]
        lines[a, 3] = tmp[a, 3]
        keys[a] = sk[a]


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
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
        _sort_by_distance(lines[n_hard:], keys[n_hard:], proj)  # proj: scratch until lp3
        fail, rx, ry = _lp2(lines, vmax, ox, oy, False)
        rx, ry = _lp3(lines, n_hard, fail, vmax, rx, ry, proj)
    return rx, ry


@njit(cache=True)
def agent_lines(i, pos, vel, rad, vmax, indptr, nbr, rel, range2, th, dt, umans, tau_o, opt,
                 onext, oprev, odir, oconvex, lines, keys, order, dist):
    """Agent i's obstacle lines (the first ``n_obst`` rows) then its neighbours' lines (keys:
    squared neighbour distances); returns (n_obst, total)."""
    n_o = obstacle_lines(pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1], rad[i], vmax[i], tau_o, opt,
                         onext, oprev, odir, oconvex, lines, order, dist)
    for q in range(n_o):
        keys[q] = 0.0
    cnt = _orca_lines(i, vel, rad, indptr, nbr, rel, range2, th, dt, lines[n_o:], keys[n_o:],
                      umans)
    return n_o, n_o + cnt


@kernel(error_model="numpy")
def _global(sel, pos, vel, vpref, rad, vmax, indptr, nbr, rel, range2, th, dt, umans,
            tau_o, opt, onext, oprev, odir, oconvex):
    """v* of agents ``sel``."""
    out = np.zeros((sel.shape[0], 2))
    m = opt.shape[0] if tau_o > 0.0 else 0
    # one scratch table for all agents: agent i owns rows indptr[i] + i m : indptr[i+1] + (i+1) m
    rows = indptr[-1] + m * vel.shape[0]
    lines_all = np.empty((rows, 4))
    proj_all = np.empty((rows, 4))
    keys_all = np.empty(rows)
    order_all = np.empty((vel.shape[0], max(m, 1)), dtype=np.int64)
    dist_all = np.empty((vel.shape[0], max(m, 1)))
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        a = indptr[i] + i * m
        b = indptr[i + 1] + (i + 1) * m
        lines = lines_all[a:b]
        keys = keys_all[a:b]
        if m:
            n_o, cnt = agent_lines(i, pos, vel, rad, vmax, indptr, nbr, rel, range2, th, dt,
                                   umans, tau_o, opt, onext, oprev, odir, oconvex, lines, keys,
                                   order_all[i], dist_all[i])
        else:  # the same lines; this call is inlined (through agent_lines it took 2× the time)
            n_o = 0
            cnt = _orca_lines(i, vel, rad, indptr, nbr, rel, range2, th, dt, lines, keys, umans)
        rx, ry = solve_orca_hard(lines[:cnt], keys[:cnt], n_o, vmax[i], vpref[i, 0], vpref[i, 1],
                                 proj_all[a:b])
        out[ii, 0] = rx
        out[ii, 1] = ry
    return out


@kernel
def _cost(sel, cand, pos, vel, vpref, rad, vmax, indptr, nbr, rel, range2, th, dt, umans, tau_o,
          opt, onext, oprev, odir, oconvex):
    out = np.empty((sel.shape[0], cand.shape[1]))
    m = opt.shape[0] if tau_o > 0.0 else 0
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        size = indptr[i + 1] - indptr[i] + m
        lines = np.empty((size, 4))
        keys = np.empty(size)
        order = np.empty(max(m, 1), dtype=np.int64)
        dist = np.empty(max(m, 1))
        _, n = agent_lines(i, pos, vel, rad, vmax, indptr, nbr, rel, range2, th, dt, umans,
                            tau_o, opt, onext, oprev, odir, oconvex, lines, keys, order, dist)
        for s in range(cand.shape[1]):
            vx = cand[ii, s, 0]
            vy = cand[ii, s, 1]
            worst = -np.inf
            for q in range(n):
                worst = max(worst, _det(lines[q, 2], lines[q, 3], lines[q, 0] - vx,
                                        lines[q, 1] - vy))
            if worst <= 0.0:
                out[ii, s] = math.sqrt((vx - vpref[i, 0]) ** 2 + (vy - vpref[i, 1]) ** 2)
            else:
                out[ii, s] = worst + 2.0 * vmax[i]
    return out


_NO_OBSTACLES = obstacle_vertices(())


def obstacle_args(ctx, tau_o: float) -> tuple:
    ov = ctx.obstacles if ctx.obstacles is not None and tau_o > 0.0 else _NO_OBSTACLES
    return (float(tau_o), ov.point, ov.next, ov.prev, ov.unit_dir, ov.convex)


@dataclass(frozen=True)
class ORCA(CostFunction):
    timeHorizon: float = 5.0
    timeHorizonObst: float = 0.0  # τ_O in s (RVO2's name); 0: obstacles ignored, as in UMANS
    maxNeighbors: int = 0  # RVO2's: only the k nearest within range; 0: all of them, as in UMANS
    name = "ORCA"

    def __post_init__(self):
        k = self.maxNeighbors
        if not (float(k).is_integer() and k >= 0):
            raise ValueError(f"maxNeighbors must be an integer ≥ 0, got {k!r}")
        object.__setattr__(self, "maxNeighbors", int(k))

    def neighbours(self, ctx):
        if self.maxNeighbors == 0:
            return ctx.indptr, ctx.nbr, ctx.rel
        return nearest_neighbours(ctx.indptr, ctx.nbr, ctx.rel, self.range, self.maxNeighbors)

    def cost(self, ctx, sel, cand):
        return _cost(sel, np.ascontiguousarray(cand, dtype=np.float64), ctx.pos, ctx.vel,
                     ctx.vpref, ctx.rad, ctx.max_speed, *self.neighbours(ctx),
                     self.range ** 2, self.timeHorizon, ctx.dt, self.umans_bugs,
                     *obstacle_args(ctx, self.timeHorizonObst))

    def global_minimum(self, ctx, sel):
        return _global(sel, ctx.pos, ctx.vel, ctx.vpref, ctx.rad, ctx.max_speed,
                       *self.neighbours(ctx), self.range ** 2, self.timeHorizon, ctx.dt,
                       self.umans_bugs, *obstacle_args(ctx, self.timeHorizonObst))
