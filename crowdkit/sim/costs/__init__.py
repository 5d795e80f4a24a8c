"""The registered UMANS cost functions, one module each, looked up by their XML ``name``."""

from __future__ import annotations

from crowdkit.sim.costs._base import CostFunction, ForceBasedFunction
from crowdkit.sim.costs.foe_avoidance import FOEAvoidance
from crowdkit.sim.costs.goal_reaching_force import GoalReachingForce
from crowdkit.sim.costs.karamouzas import Karamouzas
from crowdkit.sim.costs.moussaid import Moussaid
from crowdkit.sim.costs.orca import ORCA
from crowdkit.sim.costs.paris import Paris
from crowdkit.sim.costs.pledestrians import PLEdestrians
from crowdkit.sim.costs.power_law import PowerLaw
from crowdkit.sim.costs.random_function import RandomFunction
from crowdkit.sim.costs.rvo import RVO
from crowdkit.sim.costs.social_forces_avoidance import SocialForcesAvoidance
from crowdkit.sim.costs.ttca_dca import TtcaDca
from crowdkit.sim.costs.van_toll import VanToll

REGISTRY: dict[str, type[CostFunction]] = {
    cls.name: cls
    for cls in (GoalReachingForce, SocialForcesAvoidance, PowerLaw, ORCA, RVO, PLEdestrians,
                Karamouzas, Moussaid, TtcaDca, FOEAvoidance, Paris, VanToll, RandomFunction)
}

__all__ = ["REGISTRY", "CostFunction", "ForceBasedFunction", *sorted(REGISTRY)]
