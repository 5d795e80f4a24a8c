"""Sampling of virtual agents in the blind spots: Algorithm 1 of D4.3 (section 2.2.5.3).

``impute_crowd`` computes the territories of the communities (robot + detected agents) and the
occupancy likelihood q(x) (``likelihood``); then each of H hypotheses (stream
``SeedSequence(seed).spawn(H)[h]``) repeats: draw a cell from q by inverse CDF; move to the
strictly higher local maximum of q within r_s = 2 m; place a virtual agent at that cell's centre
in the community c(x_s) of its territory, with that community's velocity v_k; multiply q by the
new agent's factor F_s (inside its 5 m window); until max q < eps_s = 0.5 over the blind cells
within r_nav = 8 m (the LiDAR range; D4.3 gives none) of the robot. It returns the virtual
agents only. q is 0 within ``min_separation_m`` (2 x 0.25 m body radius) of the robot and of
every known or placed agent, and on visible cells, so bodies never overlap; ``max_agents`` (200)
and ``max_draws`` (1000) cap each hypothesis; ``Hypothesis.stop_reason`` says which rule
stopped it ("empty": no blind cell or q = 0). Pass B(x) restricted to the walkable area: a blind
cell farther than 5 m from every agent keeps q = 1 > eps_s and gets filled.

Options of :class:`ImputationParams` (D4.3 default first; "reference" is the reference code):
``draw_region`` "r_nav" | "grid" (reference); ``eps_scale`` "absolute" | "relative" (ours: stop
below eps_s times the initial max q, immune to the histograms' scale); ``stop_rule`` "eps_s" |
"n_tries" (reference: 12 draws); ``rejection`` "none" | "distance" (reference: nearest agent
within [0.7, 5] m); ``n_hypotheses`` 5 (reference 1); ``r_s_m`` 2 (reference: a 1 m half-width
square). Speed (numba kernel and its numpy twin): docs/imputation.md, section Speed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numba as nb
import numpy as np

from crowdkit.errors import InputError
from crowdkit.grid import Grid
from crowdkit.imputation.likelihood import (
    TieLookup,
    _check_histograms,
    histogram_range_m,
    tie_factor,
)
from crowdkit.imputation.territory import (
    Territories,
    TerritoryParams,
    as_agent_arrays,
    compute_territories,
)

__all__ = ["ImputationParams", "Hypothesis", "impute_crowd"]


@dataclass(frozen=True)
class ImputationParams:
    """Parameters of Algorithm 1; defaults are D4.3's, options reproduce the reference code."""

    territory: TerritoryParams = field(default_factory=TerritoryParams)
    n_hypotheses: int = 5
    eps_s: float = 0.5
    eps_scale: Literal["absolute", "relative"] = "absolute"
    r_s_m: float = 2.0
    r_nav_m: float = 8.0
    draw_region: Literal["r_nav", "grid"] = "r_nav"
    stop_rule: Literal["eps_s", "n_tries"] = "eps_s"
    n_tries: int = 12
    rejection: Literal["none", "distance"] = "none"
    reject_min_m: float = 0.7
    reject_max_m: float = 5.0
    min_separation_m: float = 0.5
    max_agents: int = 200
    max_draws: int = 1000
    window_m: float | None = None   # None: the histograms' range (max rho_edges, else 5 m)

    def __post_init__(self) -> None:
        checks = {
            "n_hypotheses": self.n_hypotheses >= 1, "eps_s": self.eps_s >= 0,
            "r_s_m": self.r_s_m >= 0, "r_nav_m": self.r_nav_m > 0, "n_tries": self.n_tries >= 0,
            "min_separation_m": self.min_separation_m >= 0, "max_agents": self.max_agents >= 0,
            "max_draws": self.max_draws >= 0,
            "draw_region": self.draw_region in ("r_nav", "grid"),
            "stop_rule": self.stop_rule in ("eps_s", "n_tries"),
            "eps_scale": self.eps_scale in ("relative", "absolute"),
            "rejection": self.rejection in ("none", "distance"),
            "reject_min_m": 0 <= self.reject_min_m < self.reject_max_m,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise InputError(f"invalid ImputationParams {bad}: {self}", argument=bad[0])


@dataclass(frozen=True, eq=False)   # holds arrays: compare fields, not records
class Hypothesis:
    """One imputed crowd Z^+(h) minus Z: virtual agents only.

    positions (n, 2) m, velocities (n, 2) m/s, community (n,) labels; q (ny, nx) the likelihood
    before sampling (shared by all hypotheses, read-only); n_draws and stop_reason for diagnostics.
    """

    positions: np.ndarray
    velocities: np.ndarray
    community: np.ndarray
    q: np.ndarray
    n_draws: int
    stop_reason: str


class _BlindField:
    """q(x) kept on the blind cells only (a flat vector); cells are looked up through a slice."""

    def __init__(self, grid: Grid, blind: np.ndarray, territories: Territories,
                 histograms: TieLookup, radius_m: float):
        self.grid, self.histograms, self.radius_m = grid, histograms, radius_m
        self.iy, self.ix = np.nonzero(blind)
        self.index = np.full(grid.shape, -1, dtype=np.int64)
        self.index[self.iy, self.ix] = np.arange(self.iy.size)
        X, Y = grid.centers()
        self.x, self.y = X[self.iy, self.ix], Y[self.iy, self.ix]
        self.label = territories.labels[self.iy, self.ix]
        self.velocity = territories.velocity[self.iy, self.ix]
        self.q = np.ones(self.iy.size)
        # stencils of the virtual agents' factors, one per community, filled on demand
        self.community_velocity = territories.community_velocity
        self.sten_id = np.searchsorted(territories.communities, self.label).astype(np.int64)
        self.n_sten = int(np.ceil(radius_m * grid.cells_per_m))
        k, w = len(territories.communities), 2 * self.n_sten + 1
        self.strong, self.absent = np.ones((k, w, w)), np.ones((k, w, w))
        self.have = np.zeros(k, dtype=np.bool_)

    def near(self, xy: np.ndarray, radius_m: float, *, strict: bool = False) -> np.ndarray:
        """Blind-cell indices whose centre is within radius_m of xy (< if strict, else <=)."""
        g = self.grid
        r = radius_m * g.cells_per_m
        cx, cy = (xy[0] - g.x_min_m) * g.cells_per_m, (xy[1] - g.y_min_m) * g.cells_per_m
        ix0, ix1 = max(int(np.floor(cx - r)), 0), min(int(np.ceil(cx + r)) + 1, g.nx)
        iy0, iy1 = max(int(np.floor(cy - r)), 0), min(int(np.ceil(cy + r)) + 1, g.ny)
        if ix0 >= ix1 or iy0 >= iy1:
            return np.empty(0, dtype=np.int64)
        idx = self.index[iy0:iy1, ix0:ix1].ravel()
        idx = idx[idx >= 0]
        d2 = (self.x[idx] - xy[0]) ** 2 + (self.y[idx] - xy[1]) ** 2
        return idx[d2 < radius_m ** 2] if strict else idx[d2 <= radius_m ** 2]

    def multiply(self, q: np.ndarray, xy: np.ndarray, v: np.ndarray, community: int) -> None:
        """q *= F_i in place, on the live blind cells of agent i's window."""
        idx = self.near(xy, self.radius_m)
        idx = idx[q[idx] > 0]
        if idx.size:
            heading = float(np.arctan2(v[1], v[0]))
            q[idx] *= tie_factor(self.histograms, self.x[idx] - xy[0], self.y[idx] - xy[1],
                                 heading, self.label[idx] == community)

    def exclude(self, q: np.ndarray, xy: np.ndarray, radius_m: float) -> None:
        """q = 0 on cells closer than radius_m to an agent (bodies must not overlap)."""
        if radius_m > 0:
            q[self.near(xy, radius_m, strict=True)] = 0.0

    def add_stencil(self, s: int) -> None:
        """Strong and absent F of community s on the lattice of cell offsets within the window.

        A virtual agent sits on a cell centre and moves with its community's velocity v_k, so
        its displacements to other cells are whole cell offsets and its heading one of K: the
        factors are looked up once per community and gathered for every agent placed.
        """
        n = self.n_sten
        off = np.arange(-n, n + 1) * self.grid.cell_m
        dx, dy = np.meshgrid(off, off)               # [oy + n, ox + n]
        v = self.community_velocity[s]
        heading = float(np.arctan2(v[1], v[0]))
        self.strong[s] = tie_factor(self.histograms, dx, dy, heading, np.ones(dx.shape, bool))
        self.absent[s] = tie_factor(self.histograms, dx, dy, heading, np.zeros(dx.shape, bool))
        self.have[s] = True

    def to_map(self, q: np.ndarray) -> np.ndarray:
        out = np.zeros(self.grid.shape)
        out[self.iy, self.ix] = q
        return out


_REASONS = ("empty", "n_tries", "eps_s", "max_agents", "max_draws")
_NEED_STENCIL = -1


@nb.njit(cache=True, nogil=True)
def _sample_kernel(q, index, iy, ix, x, y, label, sten_id, have, strong, absent, n_sten,
                   domain, near_robot, pts, n_fixed, placed, state, u, eps, use_tries, n_tries,
                   max_agents, max_draws, r_s_m, min_sep_m, reject, rej_min, rej_max, radius_m,
                   cpm):
    """The sampling loop of one hypothesis (see ``_sample_hypothesis_numpy``, its plain twin).

    ``state`` = [n_placed, n_draws, pending cell]; it returns a reason code, or _NEED_STENCIL
    when the pending cell's community has no stencil yet (the caller adds it and calls again).
    """
    ny, nx = index.shape
    cdf = np.empty(domain.size)
    while True:
        j = state[2]
        if j < 0:
            total = 0.0
            for k in range(domain.size):
                total += q[domain[k]]
                cdf[k] = total
            if domain.size == 0 or not total > 0:
                return 0
            if use_tries:
                if state[1] >= n_tries:
                    return 1
            else:
                m = 0.0
                for k in range(near_robot.size):
                    if q[near_robot[k]] > m:
                        m = q[near_robot[k]]
                if m < eps:
                    return 2
            if state[0] >= max_agents:
                return 3
            if state[1] >= max_draws:
                return 4
            t = u[state[1]] * total
            state[1] += 1
            lo, hi = 0, domain.size            # first k with cdf[k] > t
            while lo < hi:
                mid = (lo + hi) // 2
                if cdf[mid] > t:
                    hi = mid
                else:
                    lo = mid + 1
            j = domain[min(lo, domain.size - 1)]
            if r_s_m > 0:                      # local maximum of q within r_s
                r = r_s_m * cpm
                cx, cy = ix[j] + 0.5, iy[j] + 0.5
                best, bq = j, q[j]
                for yy in range(max(int(np.floor(cy - r)), 0), min(int(np.ceil(cy + r)) + 1, ny)):
                    for xx in range(max(int(np.floor(cx - r)), 0),
                                    min(int(np.ceil(cx + r)) + 1, nx)):
                        c = index[yy, xx]
                        if c >= 0 and q[c] > bq and \
                                (x[c] - x[j]) ** 2 + (y[c] - y[j]) ** 2 <= r_s_m ** 2:
                            best, bq = c, q[c]
                j = best
            n_all = n_fixed + state[0]
            d_min = np.inf
            for a in range(n_all):
                d = np.sqrt((pts[a, 0] - x[j]) ** 2 + (pts[a, 1] - y[j]) ** 2)
                d_min = min(d_min, d)
            if reject and n_all > 0 and (d_min < rej_min or d_min > rej_max):
                continue
            if n_all > 0 and d_min < min_sep_m:   # cannot happen while q is kept right
                q[j] = 0.0
                continue
        s = sten_id[j]
        if not have[s]:
            state[2] = j
            return _NEED_STENCIL
        state[2] = -1
        n_all = n_fixed + state[0]
        pts[n_all, 0], pts[n_all, 1] = x[j], y[j]
        placed[state[0]] = j
        state[0] += 1
        r = radius_m * cpm                      # q *= F_j on its window, 0 within min_sep
        cx, cy = ix[j] + 0.5, iy[j] + 0.5
        for yy in range(max(int(np.floor(cy - r)), 0), min(int(np.ceil(cy + r)) + 1, ny)):
            for xx in range(max(int(np.floor(cx - r)), 0), min(int(np.ceil(cx + r)) + 1, nx)):
                c = index[yy, xx]
                if c < 0:
                    continue
                d2 = (x[c] - x[j]) ** 2 + (y[c] - y[j]) ** 2
                if d2 > radius_m ** 2:
                    continue
                oy, ox = iy[c] - iy[j] + n_sten, ix[c] - ix[j] + n_sten
                if label[c] == label[j]:
                    q[c] *= strong[s, oy, ox]
                else:
                    q[c] *= absent[s, oy, ox]
                if d2 < min_sep_m ** 2:
                    q[c] = 0.0


def _sample_hypothesis(fld: _BlindField, q0: np.ndarray, agents_xy: np.ndarray,
                       near_robot: np.ndarray, domain: np.ndarray, eps: float,
                       params: ImputationParams, rng: np.random.Generator):
    """One hypothesis: the numba kernel, fed with stencils on demand."""
    q = q0.copy()
    u = rng.random(params.max_draws)
    pts = np.empty((len(agents_xy) + params.max_agents, 2))
    pts[:len(agents_xy)] = agents_xy
    placed = np.empty(params.max_agents, dtype=np.int64)
    state = np.array([0, 0, -1], dtype=np.int64)
    while True:
        code = _sample_kernel(q, fld.index, fld.iy, fld.ix, fld.x, fld.y, fld.label, fld.sten_id,
                              fld.have, fld.strong, fld.absent, fld.n_sten, domain, near_robot,
                              pts, len(agents_xy), placed, state, u, eps,
                              params.stop_rule == "n_tries", params.n_tries, params.max_agents,
                              params.max_draws, params.r_s_m, params.min_separation_m,
                              params.rejection == "distance", params.reject_min_m,
                              params.reject_max_m, fld.radius_m, fld.grid.cells_per_m)
        if code != _NEED_STENCIL:
            break
        fld.add_stencil(int(fld.sten_id[state[2]]))
    idx = placed[:state[0]].copy()
    return (np.column_stack([fld.x[idx], fld.y[idx]]), fld.velocity[idx].reshape(-1, 2),
            fld.label[idx], int(state[1]), _REASONS[code])


def _sample_hypothesis_numpy(fld: _BlindField, q0: np.ndarray, agents_xy: np.ndarray,
                             near_robot: np.ndarray, domain: np.ndarray, eps: float,
                             params: ImputationParams, rng: np.random.Generator):
    """The same loop in plain numpy, step by step as in the module docstring (tests compare)."""
    q = q0.copy()
    u = rng.random(params.max_draws)
    placed: list[int] = []
    everyone = np.empty((len(agents_xy) + params.max_agents, 2))
    everyone[:len(agents_xy)] = agents_xy
    n_all, n_draws = len(agents_xy), 0
    while True:
        cdf = np.cumsum(q[domain])
        if domain.size == 0 or not cdf[-1] > 0:
            reason = "empty"
            break
        if params.stop_rule == "n_tries" and n_draws >= params.n_tries:
            reason = "n_tries"
            break
        if params.stop_rule == "eps_s" and q[near_robot].max(initial=0.0) < eps:
            reason = "eps_s"
            break
        if len(placed) >= params.max_agents:
            reason = "max_agents"
            break
        if n_draws >= params.max_draws:
            reason = "max_draws"
            break
        k = int(np.searchsorted(cdf, u[n_draws] * cdf[-1], side="right"))   # 1. draw from q
        n_draws += 1
        j = int(domain[min(k, domain.size - 1)])
        if params.r_s_m > 0:                                                  # 2. local max
            nb = fld.near(np.array([fld.x[j], fld.y[j]]), params.r_s_m)
            k = int(nb[np.argmax(q[nb])])
            if q[k] > q[j]:
                j = k
        xy = np.array([fld.x[j], fld.y[j]])
        d = np.sqrt(((everyone[:n_all] - xy) ** 2).sum(axis=1))
        if params.rejection == "distance" and d.size and not (
                params.reject_min_m <= d.min() <= params.reject_max_m):
            continue
        if d.size and d.min() < params.min_separation_m:
            q[j] = 0.0
            continue
        placed.append(j)                                                      # 3. add it
        everyone[n_all] = xy
        n_all += 1
        idx = fld.near(xy, fld.radius_m)                                      # 4. update q
        s = int(fld.sten_id[j])
        if not fld.have[s]:
            fld.add_stencil(s)
        oy, ox = fld.iy[idx] - fld.iy[j] + fld.n_sten, fld.ix[idx] - fld.ix[j] + fld.n_sten
        same = fld.label[idx] == fld.label[j]
        q[idx] *= np.where(same, fld.strong[s, oy, ox], fld.absent[s, oy, ox])
        fld.exclude(q, xy, params.min_separation_m)
    idx = np.asarray(placed, dtype=np.int64)
    return (np.column_stack([fld.x[idx], fld.y[idx]]), fld.velocity[idx].reshape(-1, 2),
            fld.label[idx], n_draws, reason)


def impute_crowd(*, grid: Grid, blind, robot_xy, robot_v, agents_xy, agents_v, community,
                 histograms: TieLookup, params: ImputationParams = ImputationParams(),
                 seed: int = 0, robot_community: int | None = None,
                 _engine: str = "numba") -> list[Hypothesis]:
    """H hypotheses of virtual agents in the blind spots (Algorithm 1 of D4.3).

    ``blind`` (ny, nx) bool, True = blind cell. ``robot_xy``/``robot_v`` (2,) m and m/s;
    ``agents_xy``/``agents_v`` (m, 2) the detected agents (m may be 0); ``community`` (m,) their
    integer labels (connected components of strong ties). ``robot_community`` is the robot's
    label when the robot was part of the tie graph; None gives it a community of its own.
    (``_engine="numpy"`` runs the plain-numpy twin of the sampling kernel, for tests.)
    """
    _check_histograms(histograms)
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    b = np.asarray(blind)
    if b.shape != grid.shape or b.dtype != bool:
        raise InputError(f"blind must be a boolean map of shape {grid.shape}, "
                         f"got {b.shape} {b.dtype}")
    rxy, rv = as_agent_arrays(np.reshape(robot_xy, (1, 2)), np.reshape(robot_v, (1, 2)), "robot")
    pxy, pv = as_agent_arrays(agents_xy, agents_v, "agents")
    c = np.asarray(community)
    if c.size == 0:
        c = c.astype(np.int64).reshape(0)
    if c.shape != (len(pxy),) or not np.issubdtype(c.dtype, np.integer):
        raise InputError(f"community must be ({len(pxy)},) integers, got {c.shape} {c.dtype}")
    if robot_community is None:
        robot_community = int(c.max()) + 1 if c.size else 0
    all_xy, all_v = np.vstack([rxy, pxy]), np.vstack([rv, pv])
    all_c = np.concatenate([[int(robot_community)], c]).astype(np.int64)

    territories = compute_territories(grid=grid, agents_xy=all_xy, agents_v=all_v,
                                      community=all_c, params=params.territory)
    fld = _BlindField(grid, b, territories, histograms,
                      histogram_range_m(histograms, params.window_m))
    q0 = fld.q
    for i in range(len(all_xy)):   # Algorithm 1 lines 5-17, each agent on its window only
        fld.multiply(q0, all_xy[i], all_v[i], int(all_c[i]))
        fld.exclude(q0, all_xy[i], params.min_separation_m)
    q_map = fld.to_map(q0)
    q_map.flags.writeable = False

    near_robot = fld.near(rxy[0], params.r_nav_m)
    eps = params.eps_s
    if params.eps_scale == "relative":   # eps_s as a fraction of the initial peak near the robot
        eps *= q0[near_robot].max(initial=0.0)
    domain = near_robot if params.draw_region == "r_nav" else np.arange(fld.q.size)
    streams = np.random.SeedSequence(seed).spawn(params.n_hypotheses)
    sampler = _sample_hypothesis_numpy if _engine == "numpy" else _sample_hypothesis
    out = []
    for ss in streams:
        pos, vel, com, n_draws, reason = sampler(
            fld, q0, all_xy, near_robot, domain, eps, params, np.random.default_rng(ss))
        out.append(Hypothesis(positions=pos, velocities=vel, community=com, q=q_map,
                              n_draws=n_draws, stop_reason=reason))
    return out
