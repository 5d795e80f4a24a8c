"""2D LiDAR ray casting against pedestrian bodies (circles) and wall segments (D4.3 §2.2.6).

The sensor is a SICK TiM571 as in D4.3: ``n_rays = 720`` rays over ``fov = 360°`` (0.5° steps),
range ``[range_min, range_max] = [0.05, 8] m``. Ray ``k`` points along the world angle

    theta_k = heading + start + k * fov / n_rays,    start = -fov / 2,

so the scan turns with the robot's heading. Each ray returns the distance (m) to its nearest hit
(``range_max`` on a miss) and what it hit: ``-1`` nothing, ``-2`` a wall, ``>= 0`` a body index.
Intersections are exact: the ray ``o + t u`` enters circle ``(c, r)`` at
``t1 = b - sqrt(b² - |w|² + r²)`` with ``w = c - o``, ``b = u·w`` (tangent rays miss), and
segments by line intersection, both within ``[range_min, range_max]``; one numba kernel does
both, visiting only the rays inside each body's angular interval ``phi ± asin(r/d)``.
``Scan.alone_hits`` counts, per body, the rays that would hit it alone (occlusion's denominator).

Options, off by default: ``range_noise_m`` (Gaussian sigma, m) and ``dropout`` (a lost return
reads as a miss), seeded. Body models: ``circle`` (one 0.25 m disk per pedestrian) and ``legs``
(two 0.06 m leg circles 0.25 m apart across the walking direction, swinging in antiphase with
amplitude ``swing_m`` and period ``stride_m`` of distance walked; one body owns both).
Choices against the reference code (entry-only hits, dead zone, no mocap): docs/perception.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numba as nb
import numpy as np

from crowdkit.errors import InputError

BODY_RADIUS_M = 0.25
LEG_RADIUS_M = 0.06
LEG_SPACING_M = 0.25

NO_HIT = -1
WALL_HIT = -2

_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True, eq=False)
class Scan:
    """One 2D scan: per-ray world angles (rad), ranges (m) and hit codes; per-body alone counts."""

    origin: np.ndarray
    heading: float
    angles: np.ndarray
    ranges: np.ndarray
    hit_kind: np.ndarray
    alone_hits: np.ndarray
    range_min: float
    range_max: float
    body_ids: np.ndarray | None = field(default=None)

    @property
    def n_bodies(self) -> int:
        return int(self.alone_hits.shape[0])

    @property
    def hits(self) -> np.ndarray:
        """Per body, the number of rays whose nearest hit is that body."""
        k = self.hit_kind[self.hit_kind >= 0]
        return np.bincount(k, minlength=self.n_bodies).astype(np.int64)

    @property
    def hit_points(self) -> np.ndarray:
        """(n_rays, 2) end points of the rays: the hit, or the point at range_max on a miss."""
        return self.origin + self.ranges[:, None] * np.column_stack(
            (np.cos(self.angles), np.sin(self.angles)))


@dataclass(frozen=True, eq=False)
class BodyCircles:
    """Circles to cast against: centres (m, 2), radii (m,), and the body index owning each."""

    centers: np.ndarray
    radii: np.ndarray
    owners: np.ndarray
    n_bodies: int


# --------------------------------------------------------------------------- kernel


@nb.njit(cache=True, nogil=True)
def _cast_frames(origins, headings, cos0, sin0, start, step, circ_off, cx, cy, cr, cown,
                 seg, rmin, rmax, exit_in_range, hits, alone, ranges_out, kind_out, store):
    """Cast one scan per frame f at origins[f]; frame f owns circles circ_off[f]:circ_off[f+1].

    ``cos0/sin0`` are the ray directions for heading 0 (angles start + k*step); owners are
    global body indices into ``hits``/``alone`` (accumulated). With ``store`` the per-ray
    results of frame f go to row f of ranges_out/kind_out, else to row 0 (scratch).
    """
    n = cos0.shape[0]
    n_frames = origins.shape[0]
    ux = np.empty(n)
    uy = np.empty(n)
    mark = np.full(n, -1, np.int64)
    for f in range(n_frames):
        row = f if store else 0
        rng = ranges_out[row]
        knd = kind_out[row]
        ox = origins[f, 0]
        oy = origins[f, 1]
        ch = np.cos(headings[f])
        sh = np.sin(headings[f])
        for k in range(n):
            ux[k] = ch * cos0[k] - sh * sin0[k]
            uy[k] = sh * cos0[k] + ch * sin0[k]
            rng[k] = np.inf
            knd[k] = -1
        theta0 = headings[f] + start
        for i in range(circ_off[f], circ_off[f + 1]):
            dx = cx[i] - ox
            dy = cy[i] - oy
            r = cr[i]
            d2 = dx * dx + dy * dy
            r2 = r * r
            if d2 <= r2:
                continue  # the body contains the sensor: never hit (module rule)
            d = np.sqrt(d2)
            if d - r > rmax:
                continue  # nothing of it is within range
            own = cown[i]
            cc = d2 - r2
            beta = np.arcsin(r / d)
            lo = (np.arctan2(dy, dx) - beta - theta0) % (2.0 * np.pi)
            hi = lo + 2.0 * beta
            # candidate rays: the angular interval, widened by one ray each side; a ray range
            # that wraps past 2*pi is split. The exact test below decides.
            for part in range(2):
                if part == 0:
                    k0 = int(np.ceil(lo / step)) - 1
                    k1 = int(np.floor(min(hi, 2.0 * np.pi) / step)) + 1
                else:
                    if hi < 2.0 * np.pi - step:
                        break
                    k0 = 0
                    k1 = int(np.floor((hi - 2.0 * np.pi) / step)) + 1
                if k0 < 0:
                    k0 = 0
                if k1 > n - 1:
                    k1 = n - 1
                for k in range(k0, k1 + 1):
                    b = ux[k] * dx + uy[k] * dy
                    if b <= 0.0:
                        continue
                    disc = b * b - cc
                    if disc <= 0.0:
                        continue
                    sq = np.sqrt(disc)
                    t1 = cc / (b + sq)  # = b - sq, without cancellation
                    if t1 < rmin or t1 > rmax:
                        continue
                    if exit_in_range and b + sq > rmax:
                        continue
                    if mark[k] != own:  # one count per body and ray (two legs)
                        mark[k] = own
                        alone[own] += 1
                    if t1 < rng[k]:
                        rng[k] = t1
                        knd[k] = own
        for j in range(seg.shape[0]):
            ax = seg[j, 0] - ox
            ay = seg[j, 1] - oy
            ex = seg[j, 2] - seg[j, 0]
            ey = seg[j, 3] - seg[j, 1]
            for k in range(n):
                den = ux[k] * ey - uy[k] * ex
                if den == 0.0:
                    continue  # parallel: a grazing ray sees no surface
                t = (ax * ey - ay * ex) / den
                s = (ax * uy[k] - ay * ux[k]) / den
                if s < 0.0 or s > 1.0 or t < rmin or t > rmax:
                    continue
                if t < rng[k]:
                    rng[k] = t
                    knd[k] = -2
        for k in range(n):
            if knd[k] >= 0:
                hits[knd[k]] += 1
            elif knd[k] == -1:
                rng[k] = rmax


# --------------------------------------------------------------------------- checks


def check_sensor(*, n_rays: int, fov_deg: float, range_min: float, range_max: float) -> None:
    """Raise InputError unless the sensor parameters make sense."""
    if isinstance(n_rays, bool) or not isinstance(n_rays, (int, np.integer)) or n_rays < 1:
        raise InputError(f"n_rays must be a positive integer, got {n_rays!r}", argument="n_rays")
    if not (np.isfinite(fov_deg) and 0.0 < fov_deg <= 360.0):
        raise InputError(f"fov_deg must be in (0, 360], got {fov_deg!r}", argument="fov_deg")
    if not (np.isfinite(range_min) and np.isfinite(range_max) and 0.0 <= range_min < range_max):
        raise InputError(
            f"need 0 <= range_min < range_max (finite), got range_min={range_min!r}, "
            f"range_max={range_max!r}",
            argument="range_max" if np.isfinite(range_min) and range_min >= 0 else "range_min")


def as_segments(segments) -> np.ndarray:
    """Wall segments as a (S, 4) float array [x0, y0, x1, y1] (accepts (S, 2, 2) too)."""
    if segments is None:
        return np.zeros((0, 4))
    s = np.asarray(segments, dtype=float)
    if s.ndim == 3 and s.shape[1:] == (2, 2):
        s = s.reshape(-1, 4)
    if s.ndim == 1 and s.shape == (4,):
        s = s[None, :]
    if s.ndim != 2 or s.shape[1] != 4:
        raise InputError(f"segments must have shape (S, 4) or (S, 2, 2), got {s.shape}")
    if not np.isfinite(s).all():
        raise InputError("segments contain NaN or inf")
    return np.ascontiguousarray(s)


def check_realism(*, range_noise_m: float, dropout: float) -> None:
    """Raise InputError unless sigma >= 0 (m) and the dropout probability is in [0, 1)."""
    if not (np.isfinite(range_noise_m) and range_noise_m >= 0.0):
        raise InputError(f"range_noise_m must be a finite sigma >= 0 in m, got {range_noise_m!r}",
                         argument="range_noise_m")
    if not (np.isfinite(dropout) and 0.0 <= dropout < 1.0):
        raise InputError(f"dropout must be a probability in [0, 1), got {dropout!r}",
                         argument="dropout")


def degrade_returns(ranges: np.ndarray, kinds: np.ndarray, *, range_noise_m: float,
                    dropout: float, range_min: float, range_max: float,
                    rng: np.random.Generator) -> None:
    """In place: Gaussian range noise (sigma ``range_noise_m``, m) and dropped returns on the
    rays that returned (kinds != -1); a dropped return becomes a miss (range_max, -1)."""
    ret = kinds != NO_HIT
    if range_noise_m > 0.0:
        noisy = ranges[ret] + rng.normal(0.0, range_noise_m, size=int(ret.sum()))
        ranges[ret] = np.clip(noisy, range_min, range_max)
    if dropout > 0.0:
        lost = ret & (rng.random(ranges.shape) < dropout)
        ranges[lost] = range_max
        kinds[lost] = NO_HIT


def degrade_scan(scan: Scan, *, range_noise_m: float = 0.0, dropout: float = 0.0,
                 rng: np.random.Generator) -> Scan:
    """A copy of ``scan`` with range noise and dropped returns (:func:`degrade_returns`)."""
    check_realism(range_noise_m=range_noise_m, dropout=dropout)
    ranges, kinds = scan.ranges.copy(), scan.hit_kind.copy()
    degrade_returns(ranges, kinds, range_noise_m=float(range_noise_m), dropout=float(dropout),
                    range_min=scan.range_min, range_max=scan.range_max, rng=rng)
    return replace(scan, ranges=ranges, hit_kind=kinds)


def ray_offsets(*, n_rays: int, fov_deg: float) -> tuple[np.ndarray, float]:
    """Ray angles relative to the heading, start + k*step with start = -fov/2, and the step."""
    fov = np.deg2rad(fov_deg)
    step = fov / n_rays
    return -0.5 * fov + step * np.arange(n_rays), step


def cast(*, origins, headings, circ_off, centers, radii, owners, n_bodies, segments,
         n_rays, fov_deg, range_min, range_max, exit_in_range, store):
    """Run the kernel over frames (already validated arrays); returns hits, alone, ranges, kinds."""
    rel, step = ray_offsets(n_rays=n_rays, fov_deg=fov_deg)
    n_rows = origins.shape[0] if store else 1
    ranges = np.empty((n_rows, n_rays))
    kinds = np.empty((n_rows, n_rays), dtype=np.int64)
    hits = np.zeros(n_bodies, dtype=np.int64)
    alone = np.zeros(n_bodies, dtype=np.int64)
    _cast_frames(np.ascontiguousarray(origins, dtype=float),
                 np.ascontiguousarray(headings, dtype=float),
                 np.cos(rel), np.sin(rel), float(rel[0]), float(step),
                 np.ascontiguousarray(circ_off, dtype=np.int64),
                 np.ascontiguousarray(centers[:, 0], dtype=float),
                 np.ascontiguousarray(centers[:, 1], dtype=float),
                 np.ascontiguousarray(radii, dtype=float),
                 np.ascontiguousarray(owners, dtype=np.int64),
                 segments, float(range_min), float(range_max), bool(exit_in_range),
                 hits, alone, ranges, kinds, bool(store))
    return hits, alone, ranges, kinds, rel


# --------------------------------------------------------------------------- public


def lidar_scan(*, origin, heading: float, centers, radii=BODY_RADIUS_M, owners=None,
               n_rays: int = 720, fov_deg: float = 360.0, range_min: float = 0.05,
               range_max: float = 8.0, segments=None, exit_in_range: bool = False,
               range_noise_m: float = 0.0, dropout: float = 0.0, seed: int = 0) -> Scan:
    """Cast ``n_rays`` rays from ``origin`` (m) turned by ``heading`` (rad)
    against circles and walls.

    ``centers`` (m, 2) and ``radii`` (scalar or (m,)) in metres are the circles; ``owners``
    (m,) maps each circle to a body index in [0, n_bodies) (default: circle i is body i).
    ``segments`` are walls [x0, y0, x1, y1]. ``range_noise_m``/``dropout``/``seed``: scan
    realism (module docstring). Returns a :class:`Scan`.
    """
    check_sensor(n_rays=n_rays, fov_deg=fov_deg, range_min=range_min, range_max=range_max)
    check_realism(range_noise_m=range_noise_m, dropout=dropout)
    o = np.asarray(origin, dtype=float)
    if o.shape != (2,) or not np.isfinite(o).all():
        raise InputError(f"origin must be a finite (x, y) pair, got {origin!r}")
    if not np.isfinite(heading):
        raise InputError(f"heading must be finite, got {heading!r}")
    c = np.asarray(centers, dtype=float).reshape(-1, 2) if np.size(centers) else np.zeros((0, 2))
    if not np.isfinite(c).all():
        raise InputError("centers contain NaN or inf")
    r = (np.broadcast_to(np.asarray(radii, dtype=float), (c.shape[0],)) if c.shape[0]
         else np.zeros(0))
    if not (np.isfinite(r).all() and (r > 0).all()):
        raise InputError("radii must be finite and > 0")
    if owners is None:
        own = np.arange(c.shape[0], dtype=np.int64)
        n_bodies = c.shape[0]
    else:
        own = np.asarray(owners)
        if (own.shape != (c.shape[0],) or not np.issubdtype(own.dtype, np.integer)
                or (own < 0).any()):
            raise InputError("owners must be one non-negative integer body index per circle")
        n_bodies = int(own.max()) + 1 if own.size else 0
        # the kernel counts a ray once per body only if a body's circles are contiguous
        order = np.argsort(own, kind="stable")
        c, r, own = c[order], r[order], own[order]
    hits, alone, ranges, kinds, rel = cast(
        origins=o[None, :], headings=np.array([float(heading)]),
        circ_off=np.array([0, c.shape[0]]), centers=c, radii=r, owners=own, n_bodies=n_bodies,
        segments=as_segments(segments), n_rays=n_rays, fov_deg=fov_deg, range_min=range_min,
        range_max=range_max, exit_in_range=exit_in_range, store=True)
    if range_noise_m > 0.0 or dropout > 0.0:
        degrade_returns(ranges, kinds, range_noise_m=float(range_noise_m), dropout=float(dropout),
                        range_min=float(range_min), range_max=float(range_max),
                        rng=np.random.default_rng(seed))
    return Scan(origin=o.copy(), heading=float(heading), angles=float(heading) + rel,
                ranges=ranges[0], hit_kind=kinds[0], alone_hits=alone,
                range_min=float(range_min), range_max=float(range_max))


def circle_bodies(*, positions, radius_m: float = BODY_RADIUS_M) -> BodyCircles:
    """The D4.3 body model: one circle of ``radius_m`` per pedestrian position (n, 2)."""
    p = np.asarray(positions, dtype=float).reshape(-1, 2)
    n = p.shape[0]
    return BodyCircles(centers=p, radii=np.full(n, float(radius_m)),
                       owners=np.arange(n, dtype=np.int64), n_bodies=n)


def leg_bodies(*, positions, headings, walked_m, leg_radius_m: float = LEG_RADIUS_M,
               leg_spacing_m: float = LEG_SPACING_M, stride_m: float = 1.4,
               swing_m: float = 0.15) -> BodyCircles:
    """Two leg circles per pedestrian (the LiDAR at 40 cm height sees legs; option ``legs``).

    Leg centres = position ± (leg_spacing_m / 2) n ± swing_m sin(2 pi walked_m / stride_m) e,
    with e the walking direction (``headings``, rad), n its left normal, the two legs in
    antiphase. Phase from distance walked, so a standing pedestrian keeps its stance.
    Circles 2i and 2i+1 belong to body i.
    """
    p = np.asarray(positions, dtype=float).reshape(-1, 2)
    h = np.asarray(headings, dtype=float).reshape(-1)
    s = np.asarray(walked_m, dtype=float).reshape(-1)
    if not (h.shape[0] == s.shape[0] == p.shape[0]):
        raise InputError("positions, headings and walked_m must have the same length")
    e = np.column_stack((np.cos(h), np.sin(h)))
    nrm = np.column_stack((-e[:, 1], e[:, 0]))
    swing = (swing_m * np.sin(_TWO_PI * s / stride_m))[:, None] * e
    half = 0.5 * leg_spacing_m * nrm
    left = p + half + swing
    right = p - half - swing
    n = p.shape[0]
    centers = np.empty((2 * n, 2))
    centers[0::2] = left
    centers[1::2] = right
    return BodyCircles(centers=centers, radii=np.full(2 * n, float(leg_radius_m)),
                       owners=np.repeat(np.arange(n, dtype=np.int64), 2), n_bodies=n)
