"""Base classes of cost functions C_k(v) over candidate velocities v (UMANS ``CostFunction``).

A policy minimises C(v) = Σ_k coeff_k · C_k(v). Each cost function has ``coeff`` (default 1) and
``range`` (m, default 5: neighbours farther than this are ignored). Parameter names are UMANS's XML
attribute names, so a scenario file maps onto the dataclass fields one to one.

Default gradient: central finite difference with δ = 0.1 m/s (as UMANS); a gradient that is not
finite (a candidate of infinite cost) is replaced by 0 so the agent keeps its velocity.
Force-based functions (Helbing-style) use C(v) = ½‖v − v_t‖²/Δt with the target velocity
v_t = v_c + F/m·Δt, hence ∇C(v_c) = −F/m exactly and a force model is reproduced by the
gradient method.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from crowdkit.sim.context import StepContext

FD_DELTA = 0.1  # m/s, UMANS's finite-difference step
_FD_OFFSETS = np.array([[FD_DELTA, 0.0], [-FD_DELTA, 0.0], [0.0, FD_DELTA], [0.0, -FD_DELTA]])


@dataclass(frozen=True)
class CostFunction:
    """One term C_k(v) of a policy. Subclasses implement :meth:`cost` (vectorised
    over candidates)."""

    coeff: float = 1.0
    range: float = 5.0
    umans_bugs: bool = False  # reproduce UMANS's known bugs (not an XML attribute)

    name: ClassVar[str] = ""

    @classmethod
    def xml_params(cls) -> tuple[str, ...]:
        """XML attribute names this function accepts (besides ``name``)."""
        return tuple(f.name for f in dataclasses.fields(cls) if f.name != "umans_bugs")

    @classmethod
    def from_xml(cls, params: dict[str, float], *, umans_bugs: bool = False) -> CostFunction:
        """Build from parsed XML attributes (already checked against :meth:`xml_params`)."""
        return cls(**params, umans_bugs=umans_bugs)

    def cost(self, ctx: StepContext, sel: np.ndarray, cand: np.ndarray) -> np.ndarray:
        """C_k at candidates ``cand`` (ns, S, 2) for agents ``sel`` → (ns, S); +inf = forbidden."""
        raise NotImplementedError

    def gradient(self, ctx: StepContext, sel: np.ndarray) -> np.ndarray:
        """∇C_k at the current velocity v_c of agents ``sel`` → (ns, 2)."""
        cand = ctx.vel[sel][:, None, :] + _FD_OFFSETS[None, :, :]
        c = self.cost(ctx, sel, cand)
        with np.errstate(invalid="ignore"):
            g = np.stack([(c[:, 0] - c[:, 1]), (c[:, 2] - c[:, 3])], axis=1) / (2 * FD_DELTA)
        g[~np.isfinite(g)] = 0.0
        return g

    def global_minimum(self, ctx: StepContext, sel: np.ndarray) -> np.ndarray | None:
        """Closed-form argmin of C_k (ns, 2), or None when there is none (then sampling is used)."""
        return None

    def least_cost_candidate(self, ctx: StepContext, sel: np.ndarray, cand: np.ndarray,
                             coeff: float) -> np.ndarray | None:
        """v* (ns, 2) of a sampling policy whose only cost is coeff·C_k: the candidate of least
        cost, first on ties, 0 when that cost is not finite (the policy's choice from
        :meth:`cost`), found faster; None where there is no such shortcut."""
        return None


@dataclass(frozen=True)
class ForceBasedFunction(CostFunction):
    """A force model F as a cost: C(v) = ½‖v − (v_c + F/m Δt)‖²/Δt (``agentMass`` m, default 1)."""

    agentMass: float = 1.0

    def force(self, ctx: StepContext, sel: np.ndarray) -> np.ndarray:
        """The force F (N for mass in kg) on agents ``sel`` → (ns, 2)."""
        raise NotImplementedError

    def target_velocity(self, ctx: StepContext, sel: np.ndarray) -> np.ndarray:
        return ctx.vel[sel] + self.force(ctx, sel) / self.agentMass * ctx.dt

    def cost(self, ctx, sel, cand):
        vt = self.target_velocity(ctx, sel)
        d = cand - vt[:, None, :]
        return 0.5 * np.einsum("nsk,nsk->ns", d, d) / ctx.dt

    def gradient(self, ctx, sel):
        return -self.force(ctx, sel) / self.agentMass

    def global_minimum(self, ctx, sel):
        return self.target_velocity(ctx, sel)
