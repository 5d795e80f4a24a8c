"""Social force (Helbing & Molnár 1995, Phys. Rev. E 51; radius-aware exponential form of
Helbing, Farkas & Vicsek 2000, Nature 407).

dv/dt = (v_pref − v)/τ + Σ_j A exp(−g_ij/B) n̂_ij w(φ) + Σ_walls A_w exp(−g/B_w) n̂, with g the
gap between the bodies (m) and w(φ) = λ + (1 − λ)(1 + cos φ)/2 the anisotropy. The command
v_c + a Δt, as the drive makes it (‖Δv‖ ≤ a_max Δt), is then bounded, per standing person
(slower than ``standing_mps``) and then per wall or pillar edge, to a speed towards it u that the
drive can still cancel before contact (one step at u, then braking at a_max:
u Δt + u²/(2 a_max) ≤ g − ``wall_margin_m``), the change away from the edge first.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from crowdkit.challenge.controllers.base import (
    Controller,
    Observation,
    limit_velocity,
    people_within,
    preferred_velocity,
)
from crowdkit.geometry import nearest_on_segments


@dataclass(frozen=True, kw_only=True, eq=False)
class SocialForce(Controller):
    """Radius-aware social force (module docstring); the command is v_c + a Δt."""

    name: str = "sf"
    relaxation_s: float = 0.25  # τ; with A tuned on held-out seeds (docs/challenge.md): τ = 0.5 s,
    strength_mps2: float = 3.0  # A;  A = 4 m/s² left it stalled between the pushes of a flow
    range_m: float = 0.5  # B
    anisotropy: float = 0.3  # λ
    wall_strength_mps2: float = 4.0
    wall_range_m: float = 0.2
    cutoff_m: float = 5.0
    wall_margin_m: float = 0.05  # the braking bound keeps this gap to walls, pillars, people
    standing_mps: float = 0.1  # people slower than this are bounded as walls (0: none)

    def act(self, obs: Observation) -> np.ndarray:
        a = (preferred_velocity(obs) - obs.velocity) / self.relaxation_s
        xy, pv, pr = people_within(obs, self.cutoff_m)
        if len(xy):
            rel = obs.position - xy  # from the person to the robot
            d = np.maximum(np.hypot(rel[:, 0], rel[:, 1]), 1e-9)
            n_hat = rel / d[:, None]
            gap = d - pr - obs.radius_m
            speed = np.hypot(*obs.velocity)
            cos_phi = (-n_hat @ obs.velocity) / speed if speed > 1e-9 else np.zeros(len(d))
            w = self.anisotropy + (1 - self.anisotropy) * (1 + cos_phi) / 2
            a = a + (self.strength_mps2 * np.exp(-gap / self.range_m) * w) @ n_hat
        if len(obs.segments):
            rel = obs.position - nearest_on_segments(obs.position, obs.segments)
            d = np.maximum(np.hypot(rel[:, 0], rel[:, 1]), 1e-9)
            near = d < self.cutoff_m
            gap = d[near] - obs.radius_m
            a = a + ((self.wall_strength_mps2 * np.exp(-gap / self.wall_range_m))
                     @ (rel[near] / d[near, None]))
        vc, am, dt = obs.velocity, obs.max_accel_mps2, obs.dt_s
        # what the drive makes of v_c + a Δt (the runner's clamp), then the braking bound
        v = limit_velocity(vc + a * dt, v_current=vc, max_speed_mps=obs.max_speed_mps,
                           max_accel_mps2=am, dt_s=dt)
        # the drive's braking bound on the speed towards each standing person (slower than
        # ``standing_mps``: the goal term otherwise pushed the robot into one in its way), then
        # towards each wall edge (last: walls have the final say)
        normals, rooms = [], []
        if self.standing_mps > 0 and len(xy):
            still = np.hypot(pv[:, 0], pv[:, 1]) < self.standing_mps
            rp = obs.position - xy[still]
            dp = np.maximum(np.hypot(rp[:, 0], rp[:, 1]), 1e-9)
            normals.append(rp / dp[:, None])
            rooms.append(dp - pr[still] - obs.radius_m - self.wall_margin_m)
        if len(obs.segments):
            normals.append(rel[near] / d[near, None])
            rooms.append(d[near] - obs.radius_m - self.wall_margin_m)
        if normals:
            n_hat, room = np.vstack(normals), np.maximum(np.concatenate(rooms), 0.0)
            # u Δt + u²/(2 a_max) ≤ room: one step at u, then braking
            u_max = room / dt if np.isinf(am) else am * (np.sqrt(dt * dt + 2 * room / am) - dt)
            for nk, uk in zip(n_hat, u_max):
                excess = -(v @ nk) - uk
                if excess <= 0:
                    continue
                dv = v + excess * nk - vc
                lim = am * dt
                if np.hypot(*dv) > lim:  # out of reach: the change away from the edge first
                    dn = min(float(dv @ nk), lim)
                    along = dv - (dv @ nk) * nk
                    rest = np.sqrt(max(lim * lim - dn * dn, 0.0))
                    dv = dn * nk + along * min(1.0, rest / max(np.hypot(*along), 1e-300))
                v = vc + dv
        return v
