"""Numba helpers shared by the cost kernels: time to collision (TTC), point–segment distance,
and the obstacle polygons as RVO2 stores them (:class:`ObstacleVertices`, ORCA's obstacles).

Conventions: p = x_i − x_j (relative position of the querying agent), u = v_i − v_j (its relative
velocity); a collision means ‖p + u t‖ ≤ R with R = r_i + r_j. Obstacles are edge segments
(a_x, a_y, b_x, b_y). TTC is 0 when the disks already overlap (as UMANS) and +inf without a
future collision.
"""

from __future__ import annotations

import math

import numpy as np
from dataclasses import dataclass

from numba import njit

INF = np.inf


@njit(cache=True)
def ttc_disks(px, py, ux, uy, radius):
    """TTC of two disks with summed radius ``radius``: smallest t ≥ 0 with ‖p + u t‖ = R."""
    c = px * px + py * py - radius * radius
    if c <= 0.0:
        return 0.0
    a = ux * ux + uy * uy
    b = px * ux + py * uy  # half of the linear coefficient
    if a <= 1e-12 or b >= 0.0:  # c > 0 and b >= 0: both roots lie in the past
        return INF
    d = b * b - a * c
    if d <= 0.0:
        return INF
    return (-b - math.sqrt(d)) / a


@njit(cache=True)
def nearest_on_segment(x, y, ax, ay, bx, by):
    """Closest point (cx, cy) of segment [a, b] to (x, y)."""
    ex = bx - ax
    ey = by - ay
    l2 = ex * ex + ey * ey
    if l2 <= 1e-24:
        return ax, ay
    s = ((x - ax) * ex + (y - ay) * ey) / l2
    if s < 0.0:
        s = 0.0
    elif s > 1.0:
        s = 1.0
    return ax + s * ex, ay + s * ey


@njit(cache=True)
def ttc_segment(x, y, ux, uy, r, ax, ay, bx, by):
    """TTC of a disk (centre (x, y), radius r, velocity u) with the static segment [a, b]."""
    cx, cy = nearest_on_segment(x, y, ax, ay, bx, by)
    if (x - cx) ** 2 + (y - cy) ** 2 <= r * r:
        return 0.0
    t = min(ttc_disks(x - ax, y - ay, ux, uy, r), ttc_disks(x - bx, y - by, ux, uy, r))
    ex = bx - ax
    ey = by - ay
    length = math.sqrt(ex * ex + ey * ey)
    if length <= 1e-12:
        return t
    ex /= length
    ey /= length
    nx = -ey
    ny = ex
    h = (x - ax) * nx + (y - ay) * ny  # signed distance of the centre to the segment's line
    vn = ux * nx + uy * ny
    if h > 0.0 and vn < 0.0:
        ti = (h - r) / (-vn)
    elif h < 0.0 and vn > 0.0:
        ti = (-h - r) / vn
    else:
        return t
    if ti < 0.0:
        return t
    s = (x + ux * ti - ax) * ex + (y + uy * ti - ay) * ey
    if 0.0 <= s <= length and ti < t:
        t = ti
    return t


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
    """TTC with prepared neighbour q at velocity (vx, vy) (ttc_disks on a ``prep`` row); INF if none."""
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


@dataclass(frozen=True, eq=False)
class ObstacleVertices:
    """Obstacle polygons as RVO2 stores them for ORCA: vertex k starts the edge k → ``next[k]``.

    Polygons of ≥ 3 vertices are made counterclockwise (RVO2's convention: the free side is on
    the right of every edge); a 2-point obstacle is a two-sided segment (two vertices, each the
    other's next and previous, both convex); single points and repeated vertices are dropped.
    """

    point: np.ndarray  # (m, 2) m
    next: np.ndarray  # (m,) int64, the edge's other end
    prev: np.ndarray  # (m,) int64
    unit_dir: np.ndarray  # (m, 2) unit vector of edge k
    convex: np.ndarray  # (m,) bool: the polygon is convex at vertex k

    def __len__(self) -> int:
        return int(self.point.shape[0])


def obstacle_vertices(polygons) -> ObstacleVertices:
    """The :class:`ObstacleVertices` of obstacle polygons (each (k, 2) vertices)."""
    pts, nxt, prv, conv = [], [], [], []
    for poly in polygons:
        p = np.asarray(poly, dtype=np.float64).reshape(-1, 2)
        if len(p) > 1:  # drop repeated consecutive vertices (the closing one included)
            keep = np.hypot(*(p - np.roll(p, 1, axis=0)).T) > 1e-12
            p = p[keep] if keep.any() else p[:1]
        k = len(p)
        if k < 2:
            continue
        if k > 2:
            area2 = float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))
            if area2 < 0:
                p = p[::-1]
        base = len(pts)
        for i in range(k):
            a, b, c = p[i - 1], p[i], p[(i + 1) % k]
            pts.append(b)
            nxt.append(base + (i + 1) % k)
            prv.append(base + (i - 1) % k)
            # RVO2: convex where the turn a → b → c is to the left (or straight)
            turn = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
            conv.append(k == 2 or turn >= 0)
    point = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
    nxt_a = np.asarray(nxt, dtype=np.int64)
    d = point[nxt_a] - point if len(point) else np.zeros((0, 2))
    unit = d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-300)[:, None]
    return ObstacleVertices(point=point, next=nxt_a, prev=np.asarray(prv, dtype=np.int64),
                            unit_dir=np.ascontiguousarray(unit),
                            convex=np.asarray(conv, dtype=bool))
