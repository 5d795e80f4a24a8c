"""Trajectory prediction: windows and benchmarks, baselines, Social Ways (torch), training,
evaluation, published numbers, the toy study and plots (docs/prediction.md).

torch is imported only by ``socialways`` and ``train``; import them and ``evaluation``, ``toy``,
``plot`` explicitly (``from crowdkit.prediction.train import train, predict``).
"""

from crowdkit.prediction.baselines import (
    ResidualAnchors,
    constant_velocity,
    constant_velocity_samples,
    fit_anchors,
    linear_fit,
)
from crowdkit.prediction.windows import (
    BENCHMARKS,
    PLACES,
    SEQUENCES,
    Benchmark,
    WindowSet,
    WindowSpec,
    batch_indices,
    build_benchmark,
    build_temporal_benchmark,
    build_windows,
    concat_windows,
    folds_like_test,
    matched_folds,
    neighbour_index,
    observed_states,
    temporal_split,
    unseen_place_folds,
    unseen_recording_folds,
    windows_from_arrays,
)

__all__ = [
    "ResidualAnchors", "constant_velocity", "constant_velocity_samples", "fit_anchors",
    "linear_fit",
    "BENCHMARKS", "PLACES", "SEQUENCES", "Benchmark", "WindowSet", "WindowSpec", "batch_indices",
    "build_benchmark",
    "build_temporal_benchmark", "build_windows", "concat_windows", "neighbour_index",
    "observed_states", "temporal_split", "folds_like_test", "matched_folds", "unseen_place_folds",
    "unseen_recording_folds", "windows_from_arrays",
]
