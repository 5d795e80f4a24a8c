"""GoalReachingForce: the driving term of the social force model (Helbing & Molnár 1995).

F = (v_p − v_c) / max(τ, Δt), with τ the policy's ``RelaxationTime`` and Δt the step: the agent
relaxes towards its preferred velocity v_p. Force-based (see ``_base.ForceBasedFunction``);
UMANS defaults: ``range`` 0 (no neighbours needed), ``coeff`` 1, ``agentMass`` 1.
"""

from __future__ import annotations

from dataclasses import dataclass

from crowdkit.sim.costs._base import ForceBasedFunction


@dataclass(frozen=True)
class GoalReachingForce(ForceBasedFunction):
    range: float = 0.0
    name = "GoalReachingForce"

    def force(self, ctx, sel):
        return (ctx.vpref[sel] - ctx.vel[sel]) / max(ctx.tau, ctx.dt)
