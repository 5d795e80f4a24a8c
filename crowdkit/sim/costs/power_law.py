"""PowerLaw: the universal power-law interaction (Karamouzas, Skinner & Guy, PRL 113, 2014).

Energy E(τ) = k/τ² · e^{−τ/τ0} of the time to collision τ. With x = x_i − x_j, v = v_i − v_j,
a = v·v, b = −x·v, c = x·x − R², d = b² − ac, τ = (b − √d)/a, the force is

    F = −k e^{−τ/τ0} (2/τ + 1/τ0) / (a τ²) · (v − (a x + b v)/√d),

summed over neighbours within ``range``; a pair is ignored when c ≤ 0 (already overlapping:
contact forces act), d ≤ 0 (no collision), τ < 0.001 or τ > τ0. No obstacle force (as UMANS).
Defaults (UMANS): k 1.5, tau0 3, range 5, agentMass 1. UMANS's comment that the TTC derivation
"seems incorrect" concerns this very formula of the paper, which we keep.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import prange

from crowdkit.sim._jit import kernel
from crowdkit.sim.costs._base import ForceBasedFunction


@kernel
def _forces(sel, vel, rad, indptr, nbr, rel, range2, k_, tau0):
    out = np.zeros((sel.shape[0], 2))
    for ii in prange(sel.shape[0]):
        i = sel[ii]
        fx = 0.0
        fy = 0.0
        for kk in range(indptr[i], indptr[i + 1]):
            xx = -rel[kk, 0]
            xy = -rel[kk, 1]
            if xx * xx + xy * xy > range2:
                continue
            j = nbr[kk]
            r = rad[i] + rad[j]
            vx = vel[i, 0] - vel[j, 0]
            vy = vel[i, 1] - vel[j, 1]
            a = vx * vx + vy * vy
            b = -(xx * vx + xy * vy)
            c = xx * xx + xy * xy - r * r
            if c <= 0.0 or a <= 0.0:
                continue
            d = b * b - a * c
            if d <= 0.0:
                continue
            sd = math.sqrt(d)
            tau = (b - sd) / a
            if tau < 0.001 or tau > tau0:
                continue
            m = -k_ * math.exp(-tau / tau0) * (2.0 / tau + 1.0 / tau0) / (a * tau * tau)
            fx += m * (vx - (a * xx + b * vx) / sd)
            fy += m * (vy - (a * xy + b * vy) / sd)
        out[ii, 0] = fx
        out[ii, 1] = fy
    return out


@dataclass(frozen=True)
class PowerLaw(ForceBasedFunction):
    k: float = 1.5
    tau0: float = 3.0
    name = "PowerLaw"

    def force(self, ctx, sel):
        return _forces(sel, ctx.vel, ctx.rad, ctx.indptr, ctx.nbr, ctx.rel, self.range ** 2,
                       self.k, self.tau0)
