"""RandomFunction: noise, C(v) ~ U[−1, 1] and ∇C ~ U[−1, 1]² (UMANS test function).

Drawn from the simulation's seeded generator, so the same seed gives the same noise. Default
range 0 (no neighbours needed).
"""

from __future__ import annotations

from dataclasses import dataclass

from crowdkit.sim.costs._base import CostFunction


@dataclass(frozen=True)
class RandomFunction(CostFunction):
    range: float = 0.0
    name = "RandomFunction"

    def cost(self, ctx, sel, cand):
        return ctx.rng.uniform(-1.0, 1.0, size=cand.shape[:2])

    def gradient(self, ctx, sel):
        return ctx.rng.uniform(-1.0, 1.0, size=(sel.shape[0], 2))
