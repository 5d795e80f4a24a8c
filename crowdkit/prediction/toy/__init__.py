"""The multi-modal toy benchmark of D4.3 section 2.1.4.4: data (Figure 9), GAN variants and their
training, and the 1-NN / EMD evaluation (Figures 12, 13); the figures are in
``crowdkit.prediction.plot``. Protocol and choices: docs/prediction.md.
"""

from crowdkit.prediction.toy.data import (
    NOISE_KINDS,
    ToyParams,
    ToySet,
    generate_toy,
    toy_params_from_dict,
)
from crowdkit.prediction.toy.evaluation import (
    ToyEval,
    evaluate_toy,
    sample_conditions,
    score_samples,
    summary_table,
)
from crowdkit.prediction.toy.train import (
    BASES,
    TOY_SCALE,
    TOY_SIZES,
    TOY_TRAINING,
    TOY_VARIANTS,
    VARIANT_LABELS,
    ToyRun,
    eval_iterations,
    snapshot_iterations,
    train_toy,
    variant_config,
)

__all__ = [
    "NOISE_KINDS", "ToyParams", "ToySet", "generate_toy", "toy_params_from_dict",
    "ToyEval", "evaluate_toy", "sample_conditions", "score_samples", "summary_table",
    "BASES", "TOY_SCALE", "TOY_SIZES", "TOY_TRAINING", "TOY_VARIANTS", "VARIANT_LABELS", "ToyRun",
    "eval_iterations", "snapshot_iterations", "train_toy", "variant_config",
]
