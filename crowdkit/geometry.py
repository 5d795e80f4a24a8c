"""Disk and segment geometry shared by the simulator and the challenge (SI units, metres).

Obstacles are polygons ((k, 2) vertices) or their edge segments [x0, y0, x1, y1]
(:func:`polygon_edges`); ORCA reads them as RVO2 stores them (:class:`ObstacleVertices`).
Times to collision (TTC): p = x_i − x_j, u = v_i − v_j, a collision is ‖p + u t‖ ≤ R with
R = r_i + r_j; TTC is 0 when the disks already overlap (as UMANS) and +inf without a future
collision (:func:`ttc_disks`, :func:`ttc_segment`, numba kernels).

Motion within a step is linear (the simulator's x ← x + vΔt), so a contact *during* a step is
found exactly from the two end points: the relative position a + s b, s ∈ [0, 1], of two disks
that both move linearly (:func:`swept_distance`, :func:`first_touch`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from crowdkit.errors import InputError

INF = np.inf


def as_points(xy, name: str) -> np.ndarray:
    """``xy`` as finite positions (n, 2) in metres (empty: (0, 2)); InputError naming ``name``."""
    p = np.asarray(xy, dtype=float)
    if p.size == 0:
        return np.empty((0, 2))
    if p.ndim != 2 or p.shape[1] != 2:
        raise InputError(f"{name} must have shape (n, 2), got {p.shape}")
    if not np.isfinite(p).all():
        raise InputError(f"{name} has non-finite positions")
    return p


def nearest_on_segments(p: np.ndarray, segs: np.ndarray) -> np.ndarray:
    """The nearest point of each segment (k, 4) to points p (..., 2) → (..., k, 2)."""
    if p.shape == (2,):  # one point (a controller's step): compiled, the same arithmetic
        return _nearest_on_segments_1(np.asarray(p, np.float64),
                                      np.ascontiguousarray(segs, np.float64))
    a, b = segs[:, :2], segs[:, 2:]
    ab = b - a
    L2 = np.maximum(np.einsum("kd,kd->k", ab, ab), 1e-12)
    ap = p[..., None, :] - a
    s = np.clip(np.einsum("...kd,kd->...k", ap, ab) / L2, 0.0, 1.0)
    return a + s[..., None] * ab


@njit(cache=True)
def _nearest_on_segments_1(p, segs):
    out = np.empty((segs.shape[0], 2))
    for k in range(segs.shape[0]):
        ax = segs[k, 0]
        ay = segs[k, 1]
        abx = segs[k, 2] - ax
        aby = segs[k, 3] - ay
        s = ((p[0] - ax) * abx + (p[1] - ay) * aby) / max(abx * abx + aby * aby, 1e-12)
        s = min(max(s, 0.0), 1.0)
        out[k, 0] = ax + s * abx
        out[k, 1] = ay + s * aby
    return out


def seg_dist(p: np.ndarray, segs: np.ndarray) -> np.ndarray:
    """Distance from points p (..., 2) to segments (k, 4) → (..., k)."""
    q = nearest_on_segments(p, segs)
    return np.hypot(p[..., None, 0] - q[..., 0], p[..., None, 1] - q[..., 1])


def swept_distance(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """min over s ∈ [0, 1] of ‖a + s b‖ (a, b: (..., 2)) and the s where it is reached."""
    bb = np.einsum("...d,...d->...", b, b)
    s = np.clip(-np.einsum("...d,...d->...", a, b) / np.maximum(bb, 1e-300), 0.0, 1.0)
    s = np.where(bb > 0, s, 0.0)
    q = a + s[..., None] * b
    return np.hypot(q[..., 0], q[..., 1]), s


def first_touch(a: np.ndarray, b: np.ndarray, r) -> np.ndarray:
    """Smallest s ∈ [0, 1] with ‖a + s b‖ ≤ r (0 when already touching), +inf if none."""
    qa = np.einsum("...d,...d->...", b, b)
    qb = np.einsum("...d,...d->...", a, b)
    qc = np.einsum("...d,...d->...", a, a) - np.asarray(r) ** 2
    disc = qb * qb - qa * qc
    with np.errstate(invalid="ignore", divide="ignore"):
        s = (-qb - np.sqrt(np.maximum(disc, 0.0))) / qa
    s = np.where((disc >= 0) & (qa > 0) & (s >= 0) & (s <= 1), s, np.inf)
    return np.where(qc <= 0, 0.0, s)


@njit(cache=True)
def time_to_collision(p, w, r) -> np.ndarray:
    """Earliest t ≥ 0 with ‖p + w t‖ < r for each row (relative positions p (n, 2), relative
    velocities w (n, 2), radii r (n,)); +inf if never; 0 if overlapping and not separating."""
    out = np.empty(p.shape[0])
    for k in range(p.shape[0]):
        a = w[k, 0] * w[k, 0] + w[k, 1] * w[k, 1]
        b = p[k, 0] * w[k, 0] + p[k, 1] * w[k, 1]
        c = p[k, 0] * p[k, 0] + p[k, 1] * p[k, 1] - r[k] * r[k]
        disc = b * b - a * c
        t = (-b - math.sqrt(max(disc, 0.0))) / max(a, 1e-12)
        if c < 0.0:
            out[k] = 0.0 if b < 0.0 else np.inf
        elif disc > 0.0 and t >= 0.0 and a > 1e-12:
            out[k] = t
        else:
            out[k] = np.inf
    return out


@njit(cache=True)
def _point_seg_dist(x, y, segs, k):
    """Distance from (x, y) to segment k of ``segs``: :func:`seg_dist`'s arithmetic, scalar."""
    ax = segs[k, 0]
    ay = segs[k, 1]
    ex = segs[k, 2] - ax
    ey = segs[k, 3] - ay
    s = ((x - ax) * ex + (y - ay) * ey) / max(ex * ex + ey * ey, 1e-12)
    s = min(max(s, 0.0), 1.0)
    return math.hypot(x - (ax + s * ex), y - (ay + s * ey))


@njit(cache=True)
def min_seg_dist(x: float, y: float, segs: np.ndarray) -> float:
    """Distance from the point (x, y) to the nearest of segments (k, 4) (m); +inf if k = 0."""
    best = np.inf
    for k in range(segs.shape[0]):
        best = min(best, _point_seg_dist(x, y, segs, k))
    return best


@njit(cache=True)
def _approach_hit(x, y, r, segs, d0):
    """Is the disk of radius r at (x, y) within r of a segment, and closer to it than ``d0``?"""
    for k in range(segs.shape[0]):
        d = _point_seg_dist(x, y, segs, k)
        if d < r and d < d0[k] - 1e-12:
            return True
    return False


@njit(cache=True)
def _segment_touch(p0, d, r, segs, n_samples, n_bisect):
    if segs.shape[0] == 0:
        return np.inf
    d0 = np.empty(segs.shape[0])
    for k in range(segs.shape[0]):
        d0[k] = _point_seg_dist(p0[0], p0[1], segs, k)
    step = 1.0 / n_samples  # s_i = i/n as numpy's linspace computes it (i·step, the last 1)
    lo = 0.0
    for i in range(1, n_samples + 1):
        hi = 1.0 if i == n_samples else i * step
        if _approach_hit(p0[0] + hi * d[0], p0[1] + hi * d[1], r, segs, d0):
            for _ in range(n_bisect):
                m = 0.5 * (lo + hi)
                if _approach_hit(p0[0] + m * d[0], p0[1] + m * d[1], r, segs, d0):
                    hi = m
                else:
                    lo = m
            return lo
        lo = hi
    return np.inf


def segment_touch(p0: np.ndarray, d: np.ndarray, r: float, segs: np.ndarray, *,
                  n_samples: int = 8, n_bisect: int = 20) -> float:
    """First s ∈ [0, 1] at which a disk of radius r moving from p0 by d touches a segment that
    it is approaching (+inf if none). A disk already touching may slide along or leave.

    The path is sampled at s = i/n_samples; inside the first interval with a hit, ``n_bisect``
    bisections give the last s found free (within 2⁻ⁿ of the touch)."""
    return _segment_touch(np.asarray(p0, np.float64), np.asarray(d, np.float64), float(r),
                          np.ascontiguousarray(segs, np.float64).reshape(-1, 4), int(n_samples),
                          int(n_bisect))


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


def polygon_edges(polygons: tuple[np.ndarray, ...]) -> np.ndarray:
    """Edge segments (k, 4) of closed polygons; a 2-point obstacle is one segment."""
    segs = []
    for p in polygons:
        p = np.asarray(p, dtype=np.float64).reshape(-1, 2)
        if len(p) == 1:
            segs.append(np.concatenate([p[0], p[0]]))
        elif len(p) == 2:
            segs.append(np.concatenate([p[0], p[1]]))
        else:
            for a, b in zip(p, np.roll(p, -1, axis=0)):
                segs.append(np.concatenate([a, b]))
    return np.asarray(segs, dtype=np.float64).reshape(-1, 4)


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
