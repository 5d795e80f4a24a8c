"""Policies: a weighted sum of cost functions C(v) = Σ_k coeff_k C_k(v) plus an optimisation method.

- ``gradient``: a = −Σ_k coeff_k ∇C_k(v_c) (force models are reproduced exactly, see costs._base).
- ``sampling``: evaluate C on candidate velocities, v* = argmin, a = (v* − v_c)/max(τ, Δt).
- ``global``: with exactly one cost function, its closed form (ORCA's linear program; a force
  model's v_c + F/m Δt); otherwise, or when the function has none, regular sampling with
  :meth:`SamplingParameters.approximate_global` (base 0, unit direction, radius v_max, 360°,
  11 speeds × 36 angles, base included), as UMANS.

Then a is clamped to a_max and v_new = clamp(v_c + a Δt, v_max); an agent at its goal (v_p = 0)
stops at once (UMANS). If every candidate costs +∞, v* = 0 (as UMANS); an undefined sampling
direction (zero current/preferred velocity) falls back to the preferred direction, then to +x.

Symmetry breaking (not in UMANS or RVO2): every agent with a neighbour within its policy's range
and a goal to reach gets a seeded draw d, uniform in the disk of radius
ε = ``Scenario.symmetry_breaking_mps`` (``SYMMETRY_BREAKING_MPS`` = 0.01 m/s, 0 with
``umans_bugs``), added before the clamps: a ← a + d/Δt (``sampling``, ``global``:
v* ← v* + d·max(τ, Δt)/Δt). One draw pair per agent of the policy per step, used or not. Why, and
the measured outcomes: docs/simulator.md.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from crowdkit.sim import _jit
from crowdkit.sim.context import StepContext
from crowdkit.sim.costs import CostFunction
from crowdkit.sim.costs.orca import ORCA, _global, obstacle_args

SYMMETRY_BREAKING_MPS = 0.01  # ε, m/s
OPTIMISATION_METHODS = ("gradient", "sampling", "global")
SAMPLING_TYPES = ("regular", "random")
SAMPLING_BASES = ("zero", "current velocity")
SAMPLING_DIRECTIONS = ("unit", "current velocity", "preferred velocity")
SAMPLING_RADII = ("preferred speed", "maximum speed", "maximum acceleration")


@dataclass(frozen=True)
class SamplingParameters:
    """Where candidates lie: a disk or cone around ``base`` (UMANS names and defaults)."""

    type: str = "regular"  # SamplingType
    base: str = "zero"  # SamplingBase
    base_direction: str = "current velocity"  # SamplingBaseDirection
    radius: str = "preferred speed"  # SamplingRadius
    angle_deg: float = 180.0  # SamplingAngle: full opening of the cone
    speed_samples: int = 4  # SpeedSamples
    angle_samples: int = 11  # AngleSamples
    random_samples: int = 100  # RandomSamples
    include_base: bool = False  # IncludeBaseAsSample

    @staticmethod
    def approximate_global() -> SamplingParameters:
        return SamplingParameters(type="regular", base="zero", base_direction="unit",
                                  radius="maximum speed", angle_deg=360.0, speed_samples=11,
                                  angle_samples=36, include_base=True)

    def n_candidates(self) -> int:
        if self.type == "random":
            return self.random_samples
        if self.include_base:
            return 1 + max(self.speed_samples - 1, 0) * self.angle_samples
        return self.speed_samples * self.angle_samples

    def regular_grid(self) -> np.ndarray:
        """(S, 2) of (relative length in [0, 1], angle in rad) for regular sampling."""
        half = self.angle_deg / 360.0 * np.pi
        steps = self.angle_samples if self.angle_deg == 360 else max(self.angle_samples - 1, 1)
        angles = -half + np.arange(self.angle_samples) * (2 * half / steps)
        if self.include_base:
            n = max(self.speed_samples - 1, 1)
            lengths = np.arange(1, self.speed_samples) / n
            grid = [(0.0, -half)]
        else:
            lengths = np.arange(1, self.speed_samples + 1) / self.speed_samples
            grid = []
        grid += [(length, a) for length in lengths for a in angles]
        return np.asarray(grid, dtype=np.float64).reshape(-1, 2)

    def candidates(self, ctx: StepContext, sel: np.ndarray) -> np.ndarray:
        """Candidate velocities (ns, S, 2) for agents ``sel``."""
        v = ctx.vel[sel]
        ns = sel.shape[0]
        base = np.zeros((ns, 2)) if self.base == "zero" else v.copy()
        if self.radius == "preferred speed":
            rad = ctx.pref_speed[sel]
        elif self.radius == "maximum speed":
            rad = ctx.max_speed[sel]
        else:
            rad = np.minimum(2 * ctx.max_speed[sel], ctx.max_acc[sel] * ctx.dt)
        unit = np.tile([1.0, 0.0], (ns, 1))
        if self.base_direction == "unit":
            d = unit
        else:
            d = v if self.base_direction == "current velocity" else ctx.vpref[sel]
            d = _unit_or(d, _unit_or(ctx.vpref[sel], unit))
        theta0 = np.arctan2(d[:, 1], d[:, 0])
        if self.type == "random":
            half = self.angle_deg / 360.0 * np.pi
            ang = ctx.rng.uniform(-half, half, size=(ns, self.random_samples))
            length = ctx.rng.uniform(0.0, 1.0, size=(ns, self.random_samples))
        else:
            length, ang = self._grid
        return _polar_candidates(base, rad, theta0, length, ang)

    @functools.cached_property
    def _grid(self) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`regular_grid` as rows (1, S) of relative lengths and of angles (computed once:
        the parameters are frozen)."""
        grid = self.regular_grid()
        return np.ascontiguousarray(grid[None, :, 0]), np.ascontiguousarray(grid[None, :, 1])


@_jit.kernel
def _polar_candidates(base, rad, theta0, length, ang):
    """(ns, S, 2) candidates base + length·rad·(cos θ, sin θ), θ = θ0 + ang, written in one pass;
    ``length`` and ``ang`` have one row per agent (random sampling) or one row for all."""
    ns = base.shape[0]
    m = length.shape[1]
    out = np.empty((ns, m, 2))
    for ii in prange(ns):
        row = np.int64(ii) if length.shape[0] > 1 else np.int64(0)
        for k in range(m):
            th = theta0[ii] + ang[row, k]
            r = length[row, k] * rad[ii]
            out[ii, k, 0] = base[ii, 0] + r * math.cos(th)
            out[ii, k, 1] = base[ii, 1] + r * math.sin(th)
    return out


@njit(cache=True)
def _best_candidate(cand, costs, coeffs):
    """v* = the candidate of least total cost Σ_k coeff_k C_k (the first one on ties, a NaN
    counting as least, as np.argmin), or 0 when that cost is not finite; ``costs`` a tuple of
    (ns, S) arrays."""
    ns, m = cand.shape[0], cand.shape[1]
    out = np.empty((ns, 2))
    for ii in range(ns):
        best = 0
        low = np.inf
        for k in range(m):
            total = 0.0
            for c in range(len(costs)):
                total += coeffs[c] * costs[c][ii, k]
            if np.isnan(total):
                best = k
                low = total
                break
            if total < low or k == 0:
                best = k
                low = total
        ok = np.isfinite(low)
        out[ii, 0] = cand[ii, best, 0] if ok else 0.0
        out[ii, 1] = cand[ii, best, 1] if ok else 0.0
    return out


@njit(cache=True)
def _new_velocity(acc, vel, vpref, max_acc, max_speed, sel, dt):
    """clamp(v_c + clamp(a, a_max) Δt, v_max), 0 where v_p = 0 (as two :func:`clamp_norm`)."""
    out = np.empty((sel.shape[0], 2))
    for ii in range(sel.shape[0]):
        i = sel[ii]
        if vpref[i, 0] == 0.0 and vpref[i, 1] == 0.0:
            out[ii, 0] = 0.0
            out[ii, 1] = 0.0
            continue
        ax = acc[ii, 0]
        ay = acc[ii, 1]
        n = math.sqrt(ax * ax + ay * ay)
        if n > max_acc[i]:
            f = max_acc[i] / max(n, 1e-300)
            ax *= f
            ay *= f
        vx = vel[i, 0] + ax * dt
        vy = vel[i, 1] + ay * dt
        n = math.sqrt(vx * vx + vy * vy)
        if n > max_speed[i]:
            f = max_speed[i] / max(n, 1e-300)
            vx *= f
            vy *= f
        out[ii, 0] = vx
        out[ii, 1] = vy
    return out


@njit(cache=True)
def _symmetry_kick(sel, vpref, indptr, rel, range2, eps, uniform):
    """d = ε√u₁ (cos 2πu₀, sin 2πu₀) from ``uniform`` (ns, 2) for each agent of ``sel`` with a
    neighbour within √range2 and v_p ≠ 0; 0 for the others."""
    out = np.zeros((sel.shape[0], 2))
    for ii in range(sel.shape[0]):
        i = sel[ii]
        if vpref[i, 0] == 0.0 and vpref[i, 1] == 0.0:
            continue
        near = False
        for k in range(indptr[i], indptr[i + 1]):
            if rel[k, 0] * rel[k, 0] + rel[k, 1] * rel[k, 1] <= range2:
                near = True
                break
        if near:
            m = eps * math.sqrt(uniform[ii, 1])
            out[ii, 0] = m * math.cos(2.0 * math.pi * uniform[ii, 0])
            out[ii, 1] = m * math.sin(2.0 * math.pi * uniform[ii, 0])
    return out


@njit(cache=True)
def _toward_best(sel, best, uniform, eps, range2, relax, indptr, rel, vel, vpref, max_acc,
                 max_speed, dt):
    """v_new of a sampling or global policy from its v* ``best``: the symmetry kick d from
    ``uniform`` (no rows: no kick), a* = (v* + d·relax/Δt − v_c)/relax, the clamps; the
    arithmetic of :meth:`Policy.acceleration` and :func:`_new_velocity`."""
    n = sel.shape[0]
    kicked = uniform.shape[0] > 0
    kick = _symmetry_kick(sel, vpref, indptr, rel, range2, eps, uniform) if kicked else best
    f = relax / dt
    acc = np.empty((n, 2))
    for ii in range(n):
        i = sel[ii]
        bx = best[ii, 0]
        by = best[ii, 1]
        if kicked:
            bx = bx + kick[ii, 0] * f
            by = by + kick[ii, 1] * f
        acc[ii, 0] = (bx - vel[i, 0]) / relax
        acc[ii, 1] = (by - vel[i, 1]) / relax
    return _new_velocity(acc, vel, vpref, max_acc, max_speed, sel, dt)


@njit(cache=True)
def _down_gradient(sel, grads, coeffs, uniform, eps, range2, indptr, rel, vel, vpref, max_acc,
                   max_speed, dt):
    """v_new of a gradient policy from its costs' gradients ``grads`` (a tuple of (ns, 2)): the
    symmetry kick d from ``uniform`` (no rows: no kick), a* = d/Δt − Σ_k coeff_k ∇C_k, the
    clamps; the arithmetic of :meth:`Policy.acceleration` and :func:`_new_velocity`."""
    n = sel.shape[0]
    kicked = uniform.shape[0] > 0
    kick = _symmetry_kick(sel, vpref, indptr, rel, range2, eps, uniform) if kicked else grads[0]
    acc = np.empty((n, 2))
    for ii in range(n):
        gx = 0.0
        gy = 0.0
        for c in range(len(grads)):
            gx += coeffs[c] * grads[c][ii, 0]
            gy += coeffs[c] * grads[c][ii, 1]
        acc[ii, 0] = kick[ii, 0] / dt - gx if kicked else -gx
        acc[ii, 1] = kick[ii, 1] / dt - gy if kicked else -gy
    return _new_velocity(acc, vel, vpref, max_acc, max_speed, sel, dt)


_orca_global = _global.serial  # a global name, so that the kernel below can call it


@njit(cache=True)
def _orca_new_velocity(sel, uniform, eps, relax, pos, vel, vpref, rad, max_speed, max_acc,
                       indptr, rel, o_indptr, o_nbr, o_rel, range2, th, dt, umans, tau_o, opt,
                       onext, oprev, odir, oconvex):
    """:meth:`Policy.new_velocity` of a ``global`` policy of one ORCA cost, in one call: v*
    (over the neighbours ``o_*``), then :func:`_toward_best`."""
    best = _orca_global(sel, pos, vel, vpref, rad, max_speed, o_indptr, o_nbr, o_rel, range2, th,
                        dt, umans, tau_o, opt, onext, oprev, odir, oconvex)
    return _toward_best(sel, best, uniform, eps, range2, relax, indptr, rel, vel, vpref, max_acc,
                        max_speed, dt)


def _unit_or(d: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(d, axis=1)
    ok = n > 1e-12
    out = fallback.copy()
    out[ok] = d[ok] / n[ok, None]
    return out


def clamp_norm(v: np.ndarray, vmax: np.ndarray) -> np.ndarray:
    """Scale rows of v down to norm ≤ vmax (rows)."""
    n = np.linalg.norm(v, axis=1)
    s = np.where(n > vmax, vmax / np.maximum(n, 1e-300), 1.0)
    return v * s[:, None]


@dataclass(frozen=True)
class Policy:
    """One UMANS ``<Policy>``: cost functions with their coefficients and an optimisation method."""

    id: int
    costs: tuple[CostFunction, ...]
    method: str = "gradient"  # OptimizationMethod
    sampling: SamplingParameters = field(default_factory=SamplingParameters)
    relaxation_time_s: float = 0.0  # RelaxationTime τ
    contact_force_scale: float = 5000.0  # ContactForceScale (N/m, divided by the 80 kg mass)

    @functools.cached_property
    def interaction_range(self) -> float:
        """Neighbour query radius: the largest ``range`` of its cost functions (m; computed once:
        the policy is frozen)."""
        return max((c.range for c in self.costs), default=0.0)

    def best_velocity_sampling(self, ctx, sel, params: SamplingParameters) -> np.ndarray:
        """The candidate of least total cost C = Σ_k coeff_k C_k (0 when that is not finite)."""
        cand = params.candidates(ctx, sel)
        ctx.tau = self.relaxation_time_s
        if not self.costs:  # C = 0 everywhere: the first candidate
            return _best_candidate(cand, (np.zeros(cand.shape[:2]),), np.ones(1))
        if len(self.costs) == 1:
            best = self.costs[0].least_cost_candidate(ctx, sel, cand, float(self._coeffs[0]))
            if best is not None:
                return best
        costs = tuple(np.ascontiguousarray(c.cost(ctx, sel, cand), dtype=np.float64)
                      for c in self.costs)
        return _best_candidate(cand, costs, self._coeffs)

    def symmetry_kick(self, ctx: StepContext, sel: np.ndarray) -> np.ndarray | None:
        """The symmetry-breaking draws d (ns, 2) of agents ``sel`` (module docstring), or None
        when ε = 0 or the policy has no range (e.g. a commanded robot): no draw is taken then."""
        eps = ctx.symmetry_breaking_mps
        if eps <= 0.0 or self.interaction_range <= 0.0:
            return None
        uniform = ctx.rng.random((sel.size, 2))
        return _symmetry_kick(sel, ctx.vpref, ctx.indptr, ctx.rel, self.interaction_range ** 2,
                              eps, uniform)

    def best_velocity(self, ctx: StepContext, sel: np.ndarray) -> np.ndarray:
        """v* of a ``sampling`` or ``global`` policy for agents ``sel`` (module docstring)."""
        ctx.tau = self.relaxation_time_s
        best = None
        if self.method == "global" and len(self.costs) == 1:
            best = self.costs[0].global_minimum(ctx, sel)
        if best is None:
            params = (self.sampling if self.method == "sampling"
                      else SamplingParameters.approximate_global())
            best = self.best_velocity_sampling(ctx, sel, params)
        return best

    def acceleration(self, ctx: StepContext, sel: np.ndarray,
                     kick: np.ndarray | None = None) -> np.ndarray:
        """a* (before clamping) for agents ``sel``, plus kick/Δt (see :meth:`symmetry_kick`)."""
        ctx.tau = self.relaxation_time_s
        if self.method == "gradient":
            g = np.zeros((sel.shape[0], 2))
            for c in self.costs:
                g += c.coeff * c.gradient(ctx, sel)
            return -g if kick is None else kick / ctx.dt - g
        best = self.best_velocity(ctx, sel)
        relax = max(self.relaxation_time_s, ctx.dt)
        if kick is not None:  # the same a ← a + d/Δt, written so that d adds to v* for τ ≤ Δt
            best = best + kick * (relax / ctx.dt)
        return (best - ctx.vel[sel]) / relax

    @functools.cached_property
    def _orca(self) -> ORCA | None:
        """The ORCA cost of a ``global`` policy of only that cost (one compiled call per step)."""
        one = self.method == "global" and len(self.costs) == 1
        return self.costs[0] if one and type(self.costs[0]) is ORCA else None

    @functools.cached_property
    def _coeffs(self) -> np.ndarray:
        return np.array([c.coeff for c in self.costs], dtype=np.float64)

    def new_velocity(self, ctx: StepContext, sel: np.ndarray) -> np.ndarray:
        """v_new = clamp(v_c + clamp(a* + d/Δt, a_max) Δt, v_max); 0 for agents at their goal.

        The same arithmetic as :meth:`symmetry_kick`, :meth:`acceleration` and
        :func:`_new_velocity` one after the other, with the parts after the costs compiled into
        one call (:func:`_down_gradient`, :func:`_toward_best`)."""
        eps = ctx.symmetry_breaking_mps
        draw = eps > 0.0 and self.interaction_range > 0.0  # as symmetry_kick
        uniform = ctx.rng.random((sel.size, 2)) if draw else np.zeros((0, 2))
        tail = (uniform, eps, self.interaction_range ** 2)
        state = (ctx.indptr, ctx.rel, ctx.vel, ctx.vpref, ctx.max_acc, ctx.max_speed, ctx.dt)
        relax = max(self.relaxation_time_s, ctx.dt)
        orca = self._orca
        if orca is not None and not _jit.is_parallel():
            return _orca_new_velocity(
                sel, uniform, eps, relax, ctx.pos, ctx.vel, ctx.vpref, ctx.rad, ctx.max_speed,
                ctx.max_acc, ctx.indptr, ctx.rel, *orca.neighbours(ctx), orca.range ** 2,
                orca.timeHorizon, ctx.dt, orca.umans_bugs,
                *obstacle_args(ctx, orca.timeHorizonObst))
        if self.method == "gradient":
            if not self.costs:  # a* = −0
                return _new_velocity(-np.zeros((sel.size, 2)), *state[2:6], sel, ctx.dt)
            ctx.tau = self.relaxation_time_s
            grads = tuple(np.ascontiguousarray(c.gradient(ctx, sel), dtype=np.float64)
                          for c in self.costs)
            return _down_gradient(sel, grads, self._coeffs, *tail, *state)
        return _toward_best(sel, np.ascontiguousarray(self.best_velocity(ctx, sel)), *tail, relax,
                            *state)
