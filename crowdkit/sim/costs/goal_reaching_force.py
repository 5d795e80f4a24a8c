"""GoalReachingForce: the driving term of the social force model (Helbing & Molnár 1995).

F = (v_p − v_c) / max(τ, Δt), with τ the policy's ``RelaxationTime`` and Δt the step: the agent
relaxes towards its preferred velocity v_p. Force-based (see ``_base.ForceBasedFunction``);
UMANS defaults: ``range`` 0 (no neighbours needed), ``coeff`` 1, ``agentMass`` 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from crowdkit.sim.costs._base import ForceBasedFunction


@njit(cache=True)
def _force(sel, vpref, vel, relax):
    out = np.empty((sel.shape[0], 2))
    for ii in range(sel.shape[0]):
        i = sel[ii]
        out[ii, 0] = (vpref[i, 0] - vel[i, 0]) / relax
        out[ii, 1] = (vpref[i, 1] - vel[i, 1]) / relax
    return out


@dataclass(frozen=True)
class GoalReachingForce(ForceBasedFunction):
    range: float = 0.0
    name = "GoalReachingForce"

    def force(self, ctx, sel):
        return _force(sel, ctx.vpref, ctx.vel, float(max(ctx.tau, ctx.dt)))
