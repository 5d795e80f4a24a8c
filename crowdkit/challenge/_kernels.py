"""Numba kernels of the sampling controllers (RVO's collision times, DWA's rollout): one pass
over candidates × people × obstacle edges, without the (C, K, n) arrays of a numpy version.
Conventions as in :mod:`crowdkit.challenge.geometry`; the disk–segment time to collision is the
simulator's (:func:`crowdkit.sim._geometry.ttc_segment`)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from crowdkit.sim._geometry import nearest_on_segment, ttc_segment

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
    """Time until a disk moving with u touches an edge it approaches; an edge already within r
    only counts (t = 0) when the motion closes in on it."""
    best = INF
    for s in range(segs.shape[0]):
        cx, cy = nearest_on_segment(x, y, segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
        dx = x - cx
        dy = y - cy
        if dx * dx + dy * dy < r * r:
            if ux * dx + uy * dy < -1e-12:
                return 0.0
            continue
        t = ttc_segment(x, y, ux, uy, r, segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
        if t < best:
            best = t
    return best


@njit(cache=True)
def rvo_times(cand, vc, pos, rel, pv, radius, moving, reciprocal, segs, seg_radius):
    """Per candidate: time to the first collision with a moving person (reciprocal velocity
    2v' − v_c), with a static one or an obstacle edge, and the fastest closing speed on a person
    already touched (m/s) → (tc, to, closing), each (C,)."""
    nc = cand.shape[0]
    n = rel.shape[0]
    tc = np.full(nc, INF)
    to = np.full(nc, INF)
    closing = np.zeros(nc)
    for c in range(nc):
        vx = cand[c, 0]
        vy = cand[c, 1]
        for j in range(n):
            if moving[j] and reciprocal:
                wx = 2.0 * vx - vc[0] - pv[j, 0]
                wy = 2.0 * vy - vc[1] - pv[j, 1]
            else:
                wx = vx - pv[j, 0]
                wy = vy - pv[j, 1]
            t = _ttc(-rel[j, 0], -rel[j, 1], wx, wy, radius[j])
            if moving[j]:
                tc[c] = min(tc[c], t)
            else:
                to[c] = min(to[c], t)
            d = math.sqrt(rel[j, 0] ** 2 + rel[j, 1] ** 2)
            if d < radius[j] and d > 1e-12:
                k = ((vx - pv[j, 0]) * rel[j, 0] + (vy - pv[j, 1]) * rel[j, 1]) / d
                closing[c] = max(closing[c], k)
        to[c] = min(to[c], _wall_ttc(pos[0], pos[1], vx, vy, seg_radius, segs))
    return tc, to, closing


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
        d0p[j] = math.sqrt((xy[j, 0] - pos[0]) ** 2 + (xy[j, 1] - pos[1]) ** 2) - radius[j] - robot_r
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
                d = math.sqrt((x - xy[j, 0] - pv[j, 0] * t) ** 2 + (y - xy[j, 1] - pv[j, 1] * t) ** 2) \
                    - radius[j] - robot_r
                if d < margin and d < d0p[j] - 1e-9:
                    hit = True
                    break
            if not hit:
                for s in range(segs.shape[0]):
                    cx, cy = nearest_on_segment(x, y, segs[s, 0], segs[s, 1], segs[s, 2], segs[s, 3])
                    d = math.sqrt((x - cx) ** 2 + (y - cy) ** 2) - robot_r
                    if d < margin and d < d0s[s] - 1e-9:
                        hit = True
                        break
            if hit:
                out[c] = t
                break
    return out
