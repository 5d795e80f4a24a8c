"""Numba kernels of the sampling controllers (RVO's collision times, DWA's rollout): one pass
over candidates × people × obstacle edges, without the (C, K, n) arrays of a numpy version.
Conventions and the disk–segment time to collision are :mod:`crowdkit.geometry`'s."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from crowdkit.geometry import nearest_on_segment, ttc_segment

INF = np.inf


@njit(cache=True)
def _ttc(px, py, wx, wy, r):
    """Earliest t ≥ 0 with ‖p + w t‖ < r; 0 if overlapping and not separating, +inf if never."""
    a = wx * wx + wy * wy
    b = px * wx + py * wy
    c = px * px + py * py - r * r
    if c < 0.0:
        return 0.0 if b < 0.0 else INF
    disc = b * b - a * c
    if disc <= 0.0 or a <= 1e-12:
        return INF
    t = (-b - math.sqrt(disc)) / a
    return t if t >= 0.0 else INF


@njit(cache=True)
def _wall_ttc(x, y, ux, uy, r, segs):
    """Time until a disk moving with u touches an edge it approaches, and that edge's gap now
    (distance − r); an edge already within r only counts (t = 0, gap 0) when
    the motion closes in on it."""
    best = INF
    gap = INF
    for s in range(segs.shape[0]):
        cx, cy = nearest_on_segment(x, y, segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
        dx = x - cx
        dy = y - cy
        if dx * dx + dy * dy < r * r:
            if ux * dx + uy * dy < -1e-12:
                return 0.0, 0.0
            continue
        t = ttc_segment(x, y, ux, uy, r, segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
        if t < best:
            best = t
            gap = math.sqrt(dx * dx + dy * dy) - r
    return best, gap


@njit(cache=True)
def _ramp_ttc(px, py, v0x, v0y, tx, ty, qx, qy, r, step, dt, t_max):
    """:func:`_ttc` for a robot whose velocity goes from v0 towards t by at most ``step`` per
    step of ``dt`` (the drive's clamp, x ← x + vΔt), then stays at t; p relative position,
    q the other's velocity. Already within r: the plain rule with t. +inf once the ramp is past
    ``t_max`` without a contact (a later one does not matter to the caller)."""
    dvx = tx - v0x
    dvy = ty - v0y
    dv = math.sqrt(dvx * dvx + dvy * dvy)
    if px * px + py * py < r * r or dv <= 1e-12 or not step < INF:
        return _ttc(px, py, tx - qx, ty - qy, r)
    n = int(math.ceil(dv / step - 1e-9))
    t0 = 0.0
    for k in range(1, n + 1):
        f = min(k * step / dv, 1.0)
        wx = v0x + f * dvx - qx
        wy = v0y + f * dvy - qy
        t = _ttc(px, py, wx, wy, r)
        if k == n or t <= dt:
            return t0 + t
        px += wx * dt
        py += wy * dt
        t0 += dt
        if t0 > t_max:
            return INF
    return INF


@njit(cache=True)
def _ramp_wall_ttc(x, y, v0x, v0y, tx, ty, r, segs, gaps, step, dt, t_max):
    """:func:`_wall_ttc` (time only) along the drive's ramp from v0 towards t (as _ramp_ttc);
    ``segs`` nearest first, ``gaps`` their gaps (distance − r) at the start; a time beyond
    ``t_max`` may come out as any other time beyond it (+inf).

    Each step looks only at the edges it can reach when it matters: within dt for a step before
    the last one (it only ends the ramp with a touch within dt), by ``t_max`` for the last one;
    reachable means gap at the start ≤ way gone since + ‖v‖ × that time (the gap shrinks at most
    by the way gone; 10⁻⁶ relative and 1 nm to spare). A farther edge is touched later than
    that, so it changes nothing."""
    dvx = tx - v0x
    dvy = ty - v0y
    dv = math.sqrt(dvx * dvx + dvy * dvy)
    if dv <= 1e-12 or not step < INF:
        return _wall_ttc(x, y, tx, ty, r, segs)[0]
    n = int(math.ceil(dv / step - 1e-9))
    t0 = 0.0
    gone = 0.0  # ≥ the distance from the start
    for k in range(1, n + 1):
        f = min(k * step / dv, 1.0)
        vx = v0x + f * dvx
        vy = v0y + f * dvy
        speed = math.sqrt(vx * vx + vy * vy)
        way = speed * (max(t_max - t0, 0.0) if k == n else dt)
        reach = (gone + way) * (1.0 + 1e-6) + 1e-9
        m = 0
        while m < segs.shape[0] and gaps[m] <= reach:
            m += 1
        t = _wall_ttc(x, y, vx, vy, r, segs[:m])[0]
        if k == n or t <= dt:
            return t0 + t
        x += vx * dt
        y += vy * dt
        t0 += dt
        gone += way
    return INF


@njit(cache=True)
def rvo_times(cand, nxt, vc, pos, rel, pv, radius, moving, reciprocal, segs, seg_radius, step, dt,
              horizon, obstacle_horizon):
    """Per candidate v' (the drive reaching it from v_c by at most ``step`` m/s per step dt,
    ``nxt`` its velocity after this step): time to the first collision with a moving person
    (reciprocal velocity 2v' − v_c, which the pair reaches at twice the rate), +inf beyond
    ``horizon``; with a static one or an obstacle edge, +inf beyond ``obstacle_horizon``; for
    ``nxt``, the time to an edge and that edge's gap now, and the fastest closing speed on a
    person or an edge already within its radius (m/s) → (tc, to, tw, gw, closing), each (C,).

    A person is skipped for a candidate when even the fastest closing of the ramp cannot close
    the gap before the time already found or the horizon (exact: the result is the same as
    without the skip). Closing is measured along the line of centres û (person → robot): the
    distance d(t) ≥ (x_r(t) − x_j(t))·û, and every velocity of the ramp lies on the segment
    v_c → target, so d shrinks at most at max(−v_c·û, −target·û) + v_j·û (1 µm to spare).
    Likewise a candidate's ramp looks only at the edges within its reach in ``obstacle_horizon`` (at
    max(‖v_c‖, ‖v'‖), 1 mm to spare): a farther edge is touched after the horizon, where the
    wall time does not count (and that time does not depend on the edges' order)."""
    nc = cand.shape[0]
    n = rel.shape[0]
    tc = np.full(nc, INF)
    to = np.full(nc, INF)
    tw = np.full(nc, INF)
    gw = np.full(nc, INF)
    closing = np.zeros(nc)
    d = np.empty(n)
    q_close = np.empty(n)  # each person's closing speed along û
    ux = np.zeros(n)  # û: unit vector from person j to the robot
    uy = np.zeros(n)
    for j in range(n):
        d[j] = math.sqrt(rel[j, 0] ** 2 + rel[j, 1] ** 2)
        if d[j] > 0.0:
            ux[j] = -rel[j, 0] / d[j]
            uy[j] = -rel[j, 1] / d[j]
        q_close[j] = pv[j, 0] * ux[j] + pv[j, 1] * uy[j]
    order = np.argsort(d - radius)  # nearest first: an early contact prunes the rest
    vcs = math.sqrt(vc[0] ** 2 + vc[1] ** 2)
    ns = segs.shape[0]
    seg_dx = np.empty(ns)  # the robot's offset from each edge's nearest point, and its length
    seg_dy = np.empty(ns)
    seg_d = np.empty(ns)
    for s in range(ns):
        cx, cy = nearest_on_segment(pos[0], pos[1], segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
        seg_dx[s] = pos[0] - cx
        seg_dy[s] = pos[1] - cy
        seg_d[s] = math.sqrt(seg_dx[s] ** 2 + seg_dy[s] ** 2)
    by_gap = np.argsort(seg_d)
    near_segs = segs[by_gap]  # nearest first: the edges a ramp can reach are a prefix
    gap_sorted = seg_d[by_gap] - seg_radius
    for c in range(nc):
        vx = cand[c, 0]
        vy = cand[c, 1]
        nx = nxt[c, 0]
        ny = nxt[c, 1]
        for j in order:
            recip = moving[j] and reciprocal
            tx = 2.0 * vx - vc[0] if recip else vx
            ty = 2.0 * vy - vc[1] if recip else vy
            t_max = min(tc[c], horizon) if moving[j] else min(to[c], obstacle_horizon)
            w_max = max(-vc[0] * ux[j] - vc[1] * uy[j], -tx * ux[j] - ty * uy[j]) + q_close[j]
            if d[j] - radius[j] <= t_max * max(w_max, 0.0) + 1e-6 or d[j] == 0.0:
                t = _ramp_ttc(-rel[j, 0], -rel[j, 1], vc[0], vc[1], tx, ty, pv[j, 0], pv[j, 1],
                              radius[j], 2.0 * step if recip else step, dt, t_max)
                if moving[j]:
                    tc[c] = min(tc[c], t)
                else:
                    to[c] = min(to[c], t)
            if d[j] < radius[j] and d[j] > 1e-12:
                k = ((nx - pv[j, 0]) * rel[j, 0] + (ny - pv[j, 1]) * rel[j, 1]) / d[j]
                closing[c] = max(closing[c], k)
        # every velocity of the ramp lies between v_c and v': speed ≤ the larger one
        reach = max(vcs, math.sqrt(vx * vx + vy * vy)) * obstacle_horizon + 1e-3
        m = 0
        while m < ns and gap_sorted[m] <= reach:
            m += 1
        if m:
            to[c] = min(to[c], _ramp_wall_ttc(pos[0], pos[1], vc[0], vc[1], vx, vy, seg_radius,
                                              near_segs[:m], gap_sorted, step, dt,
                                              obstacle_horizon))
        if tc[c] > horizon:
            tc[c] = INF
        if to[c] > obstacle_horizon:
            to[c] = INF
        tw[c], gw[c] = _wall_ttc(pos[0], pos[1], nx, ny, seg_radius, segs)
        for s in range(ns):
            dd = seg_d[s]
            if dd < seg_radius and dd > 1e-12:
                closing[c] = max(closing[c], -(nx * seg_dx[s] + ny * seg_dy[s]) / dd)
    return tc, to, tw, gw, closing


@njit(cache=True)
def wall_times(cand, pos, r, segs):
    """Per candidate velocity: :func:`_wall_ttc` of a disk of radius r at
    ``pos`` → (t, gap), each (C,)."""
    nc = cand.shape[0]
    t = np.full(nc, INF)
    gap = np.full(nc, INF)
    for c in range(nc):
        t[c], gap[c] = _wall_ttc(pos[0], pos[1], cand[c, 0], cand[c, 1], r, segs)
    return t, gap


@njit(cache=True)
def dwa_hit_times(cand, pos, xy, pv, radius, robot_r, segs, ts, margin):
    """Per candidate: the first sampled time of ``ts`` at which the robot (x + v t) comes within
    ``margin`` of a person (predicted x_j + v_j t) or an edge, counting only obstacles it gets
    closer to than at t = 0 → (C,), +inf if none."""
    nc = cand.shape[0]
    n = xy.shape[0]
    out = np.full(nc, INF)
    d0p = np.empty(n)
    for j in range(n):
        d0p[j] = (math.sqrt((xy[j, 0] - pos[0]) ** 2 + (xy[j, 1] - pos[1]) ** 2)
                  - radius[j] - robot_r)
    d0s = np.empty(segs.shape[0])
    for s in range(segs.shape[0]):
        cx, cy = nearest_on_segment(pos[0], pos[1], segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
        d0s[s] = math.sqrt((pos[0] - cx) ** 2 + (pos[1] - cy) ** 2) - robot_r
    for c in range(nc):
        for k in range(ts.shape[0]):
            t = ts[k]
            x = pos[0] + cand[c, 0] * t
            y = pos[1] + cand[c, 1] * t
            hit = False
            for j in range(n):
                d = math.sqrt((x - xy[j, 0] - pv[j, 0] * t) ** 2
                              + (y - xy[j, 1] - pv[j, 1] * t) ** 2) \
                    - radius[j] - robot_r
                if d < margin and d < d0p[j] - 1e-9:
                    hit = True
                    break
            if not hit:
                for s in range(segs.shape[0]):
                    cx, cy = nearest_on_segment(x, y, segs[s, 0], segs[s, 1], segs[s, 2],
                                                segs[s, 3])
                    d = math.sqrt((x - cx) ** 2 + (y - cy) ** 2) - robot_r
                    if d < margin and d < d0s[s] - 1e-9:
                        hit = True
                        break
            if hit:
                out[c] = t
                break
    return out
