"""Crowd imputation (D4.3 section 2.2.5-2.2.6): territories, q(x), sampling,
baselines, evaluation."""

from crowdkit.imputation.baselines import (
    PCFParams,
    PCFPrior,
    impute_pcf,
    impute_vanilla_mot,
    learn_pcf_prior,
    pair_correlation,
)
from crowdkit.imputation.evaluation import occupancy_map, occupancy_mse
from crowdkit.imputation.likelihood import compute_likelihood, update_likelihood
from crowdkit.imputation.sampling import Hypothesis, ImputationParams, impute_crowd
from crowdkit.imputation.territory import Territories, TerritoryParams, compute_territories

__all__ = ["PCFParams", "PCFPrior", "impute_pcf", "impute_vanilla_mot", "learn_pcf_prior",
           "pair_correlation", "occupancy_map", "occupancy_mse",
           "compute_likelihood", "update_likelihood", "Hypothesis", "ImputationParams",
           "impute_crowd", "Territories", "TerritoryParams", "compute_territories"]
