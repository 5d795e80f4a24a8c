"""Straight to goal, the baseline: v_max towards the current waypoint, blind to the crowd.

At the final goal it slows down to stop on it (v² ≤ 2 a_max d, :func:`preferred_velocity`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from crowdkit.challenge.controllers.base import Controller, Observation, preferred_velocity


@dataclass(frozen=True, kw_only=True, eq=False)
class StraightToGoal(Controller):
    """Baseline: full speed towards the goal, blind to the crowd."""

    name: str = "straight"

    def act(self, obs: Observation) -> np.ndarray:
        return preferred_velocity(obs)
