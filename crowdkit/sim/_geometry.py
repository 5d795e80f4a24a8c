"""Numba helpers shared by the cost kernels: time to collision (TTC) with neighbours and
obstacles, angles (the disk and segment primitives are :mod:`crowdkit.geometry`'s).

Conventions: p = x_i − x_j (relative position of the querying agent), u = v_i − v_j (its relative
velocity); a collision means ‖p + u t‖ ≤ R with R = r_i + r_j. Obstacles are edge segments
(a_x, a_y, b_x, b_y). TTC is 0 when the disks already overlap (as UMANS) and +inf without a
future collision.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from crowdkit.geometry import nearest_on_segment, ttc_disks, ttc_segment

INF = np.inf


@njit(cache=True)
def ttc_first(i, ux, uy, px, py, rad, vel, indptr, nbr, rel, segs, range2, ignore_current):
    """Time to the first collision of agent i at velocity u with its neighbours within range.

    ``rel[k] = x_j − x_i`` for the k-th neighbour (minimal image in toric worlds); obstacles
    farther than the range are skipped. ``ignore_current`` drops neighbours already touching
    (TTC = 0), as UMANS's ``ComputeTimeToFirstCollision(..., ignoreCurrentCollisions)``.
    """
    best = INF
    ri = rad[i]
    for k in range(indptr[i], indptr[i + 1]):
        rx = rel[k, 0]
        ry = rel[k, 1]
        if rx * rx + ry * ry > range2:
            continue
        j = nbr[k]
        t = ttc_disks(-rx, -ry, ux - vel[j, 0], uy - vel[j, 1], ri + rad[j])
        if ignore_current and t == 0.0:
            continue
        if t < best:
            best = t
    return min(best, ttc_obstacles(px, py, ux, uy, ri, segs, range2, ignore_current))


@njit(cache=True, inline="always")
def ttc_prepare(i, rad, vel, indptr, nbr, rel, range2, ignore_current, out):
    """Candidate-independent part of :func:`ttc_first` for agent i's neighbours.

    Fills rows (p_x, p_y, c = ‖p‖² − R², v_jx, v_jy, gap = ‖p‖ − R) of ``out`` (≥ 6 columns) for
    the neighbours within range (p = x_i − x_j), sorted by gap, and returns
    (count, touching, fastest ‖v_j‖): neighbours already touching are dropped when
    ``ignore_current``, otherwise ``touching`` says that every TTC is 0.
    """
    cnt = 0
    touching = False
    ri = rad[i]
    vnb = 0.0
    for k in range(indptr[i], indptr[i + 1]):
        rx = rel[k, 0]
        ry = rel[k, 1]
        if rx * rx + ry * ry > range2:
            continue
        j = nbr[k]
        px = -rx
        py = -ry
        radius = ri + rad[j]
        c = px * px + py * py - radius * radius
        if c <= 0.0:
            touching = True
            continue
        gap = math.sqrt(px * px + py * py) - radius
        q = cnt  # insertion sort by gap: the nearest neighbours come first
        while q > 0 and out[q - 1, 5] > gap:
            for col in range(6):
                out[q, col] = out[q - 1, col]
            q -= 1
        out[q, 0] = px
        out[q, 1] = py
        out[q, 2] = c
        out[q, 3] = vel[j, 0]
        out[q, 4] = vel[j, 1]
        out[q, 5] = gap
        vj = math.sqrt(vel[j, 0] ** 2 + vel[j, 1] ** 2)
        if vj > vnb:
            vnb = vj
        cnt += 1
    return cnt, touching and not ignore_current, vnb


@njit(cache=True, inline="always")
def _prepared_disk_ttc(q, vx, vy, prep):
    """TTC with prepared neighbour q at velocity (vx, vy) (ttc_disks on a
    ``prep`` row); INF if none."""
    ux = vx - prep[q, 3]
    uy = vy - prep[q, 4]
    a = ux * ux + uy * uy
    b = prep[q, 0] * ux + prep[q, 1] * uy
    if a <= 1e-12 or b >= 0.0:
        return INF
    d = b * b - a * prep[q, 2]
    if d <= 0.0:
        return INF
    return (-b - math.sqrt(d)) / a


@njit(cache=True, inline="always")
def ttc_prepared(vx, vy, prep, cnt, skip_zero, vnb):
    """min over the prepared neighbours of the disk TTC at velocity (vx, vy) (as ttc_disks);
    ``skip_zero`` drops a TTC that rounds to 0, as ttc_first's ``ignore_current`` does.

    Neighbours are sorted by gap, and neighbour j cannot be hit before gap_j / (‖v‖ + max ‖v_j‖),
    so the scan stops once that bound exceeds the best TTC found (with a 1e−6 relative margin,
    far above rounding, so the minimum is the same as a full scan's)."""
    best = INF
    reach = (math.sqrt(vx * vx + vy * vy) + vnb) * (1.0 + 1e-6)
    for q in range(cnt):
        if prep[q, 5] > reach * best:
            break
        t = _prepared_disk_ttc(q, vx, vy, prep)
        if t == INF:
            continue
        if skip_zero and t == 0.0:
            continue
        if t < best:
            best = t
    return best


@njit(cache=True, inline="always")
def collides_before(i, vx, vy, px, py, rad, prep, cnt, touching, segs, range2, ignore_current,
                    limit, vnb):
    """``ttc_fast(...) < limit``, stopping at the first neighbour that collides that early (or
    once the gap-sorted neighbours are too far to be reached before ``limit``)."""
    if touching:
        return 0.0 < limit
    reach = (math.sqrt(vx * vx + vy * vy) + vnb) * (1.0 + 1e-6) * limit
    for q in range(cnt):
        if prep[q, 5] > reach:
            break
        t = _prepared_disk_ttc(q, vx, vy, prep)
        if t == INF:
            continue
        if ignore_current and t == 0.0:
            continue
        if t < limit:
            return True
    if segs.shape[0]:
        return ttc_obstacles(px, py, vx, vy, rad[i], segs, range2, ignore_current) < limit
    return False


@njit(cache=True, inline="always")
def ttc_obstacles(px, py, ux, uy, ri, segs, range2, ignore_current):
    """min TTC against the obstacle segments within range (the second half of ttc_first)."""
    best = INF
    for s in range(segs.shape[0]):
        ax = segs[s, 0]
        ay = segs[s, 1]
        bx = segs[s, 2]
        by = segs[s, 3]
        cx, cy = nearest_on_segment(px, py, ax, ay, bx, by)
        if (px - cx) ** 2 + (py - cy) ** 2 > range2:
            continue
        t = ttc_segment(px, py, ux, uy, ri, ax, ay, bx, by)
        if ignore_current and t == 0.0:
            continue
        if t < best:
            best = t
    return best


@njit(cache=True, inline="always")
def ttc_fast(i, vx, vy, px, py, rad, prep, cnt, touching, segs, range2, ignore_current, vnb):
    """Same value as :func:`ttc_first` from a :func:`ttc_prepare` table."""
    if touching:
        return 0.0
    best = ttc_prepared(vx, vy, prep, cnt, ignore_current, vnb)
    if segs.shape[0]:
        t = ttc_obstacles(px, py, vx, vy, rad[i], segs, range2, ignore_current)
        if t < best:
            best = t
    return best


@njit(cache=True)
def angle_between(ax, ay, bx, by):
    """Unsigned angle in [0, π] between two vectors; 0 when either is (nearly) zero."""
    na = math.sqrt(ax * ax + ay * ay)
    nb = math.sqrt(bx * bx + by * by)
    if na < 1e-12 or nb < 1e-12:
        return 0.0
    c = (ax * bx + ay * by) / (na * nb)
    if c > 1.0:
        c = 1.0
    elif c < -1.0:
        c = -1.0
    return math.acos(c)


@njit(cache=True)
def angle_below(ax, ay, bx, by, limit, cos_limit):
    """``angle_between(a, b) < limit`` with ``cos_limit = cos(limit)``: decided on the cosine when
    it is clearly on one side (no acos), else by acos itself, so the answer is the same."""
    if limit <= 0.0:  # an angle is never negative
        return False
    if limit > math.pi:
        return True
    na = math.sqrt(ax * ax + ay * ay)
    nb = math.sqrt(bx * bx + by * by)
    if na < 1e-12 or nb < 1e-12:
        return 0.0 < limit
    c = (ax * bx + ay * by) / (na * nb)
    if c > cos_limit + 1e-9:
        return True
    if c < cos_limit - 1e-9:
        return False
    if c > 1.0:
        c = 1.0
    elif c < -1.0:
        c = -1.0
    return math.acos(c) < limit


@njit(cache=True)
def cos_between(ax, ay, bx, by):
    """cos of the angle between two vectors; 1 when either is (nearly) zero (no deviation)."""
    na = math.sqrt(ax * ax + ay * ay)
    nb = math.sqrt(bx * bx + by * by)
    if na < 1e-12 or nb < 1e-12:
        return 1.0
    return (ax * bx + ay * by) / (na * nb)
