"""Robot controllers, one per module, and their registry (D4.3 §3.5.2's navigation techniques
and the field's standard baselines): straight to goal, DWA, RVO, ORCA, social force."""

from crowdkit.challenge.controllers.base import (
                                                 Controller,
                                                 Observation,
                                                 limit_velocity,
                                                 obstacle_segments,
                                                 people_within,
                                                 polar_samples,
                                                 preferred_velocity,
)
from crowdkit.challenge.controllers.dwa import DynamicWindow
from crowdkit.challenge.controllers.orca import OptimalReciprocal
from crowdkit.challenge.controllers.registry import CONTROLLERS, make_controller
from crowdkit.challenge.controllers.rvo import ReciprocalVelocityObstacle
from crowdkit.challenge.controllers.sf import SocialForce
from crowdkit.challenge.controllers.straight import StraightToGoal

__all__ = ["CONTROLLERS", "Controller", "DynamicWindow", "Observation", "OptimalReciprocal",
           "ReciprocalVelocityObstacle", "SocialForce", "StraightToGoal", "limit_velocity",
           "make_controller", "obstacle_segments", "people_within", "polar_samples",
           "preferred_velocity"]
