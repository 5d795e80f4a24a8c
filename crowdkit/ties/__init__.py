"""Social ties (D4.3 2.2.5): delta_ij, strong/absent classification, polar histograms,
communities and normalised entropy. Plots live in ``crowdkit.ties.plot`` (imports matplotlib)."""

from crowdkit.ties.communities import (
                                       community_velocities,
                                       find_communities,
                                       strong_pairs,
                                       strong_pairs_by_frame,
)
from crowdkit.ties.entropy import normalised_entropy
from crowdkit.ties.histogram import (
                                       RHO_EDGES_M,
                                       THETA_EDGES_RAD,
                                       TieHistograms,
                                       bin_areas,
                                       histogram_ties,
                                       learn_histograms,
                                       training_frames,
)
from crowdkit.ties.ties import TIE_CATEGORIES, TieParams, compute_ties, wrap_angle

__all__ = [
    "RHO_EDGES_M", "THETA_EDGES_RAD", "TIE_CATEGORIES", "TieHistograms", "TieParams",
    "bin_areas", "community_velocities", "compute_ties", "find_communities", "histogram_ties",
    "learn_histograms", "normalised_entropy", "strong_pairs", "strong_pairs_by_frame",
    "training_frames", "wrap_angle",
]
