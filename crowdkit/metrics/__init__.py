"""Metrics: ADE/FDE (m), KDE-NLL, the leave-one-out 1-NN two-sample test, EMD
(POT), local density."""

from crowdkit.metrics.density import local_density
from crowdkit.metrics.displacement import REDUCTIONS, DisplacementErrors, ade_fde
from crowdkit.metrics.likelihood import KdeNll, kde_log_pdf, kde_nll
from crowdkit.metrics.two_sample import (
    METRICS,
    EMDResult,
    NNAccuracy,
    OptimalTransportError,
    by_condition,
    emd,
    nn_two_sample_accuracy,
    pairwise_distances,
)

__all__ = [
    "REDUCTIONS", "DisplacementErrors", "ade_fde", "KdeNll", "kde_log_pdf", "kde_nll",
    "METRICS", "EMDResult", "NNAccuracy", "OptimalTransportError", "by_condition", "emd",
    "nn_two_sample_accuracy", "pairwise_distances", "local_density",
]
