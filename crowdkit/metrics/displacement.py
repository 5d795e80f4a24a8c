"""Displacement errors of trajectory predictions (D4.3 section 2.1.4.2), in metres.

For pedestrian i with ground truth x_t^i and prediction x̂_t^i over t = 1..T:

    ADE_i = (1/T) sum_t ||x_t^i - x̂_t^i||,        FDE_i = ||x_T^i - x̂_T^i||

With K samples per pedestrian (K = 20 in the Social-GAN protocol):

- ``reduce="best_of_k"``: min over k of ADE_i and, independently, min over k of FDE_i
  (the Social-Ways code's ``test()`` and most published tables), then the mean over pedestrians.
- ``reduce="mean_of_k"``: the mean over k, then over pedestrians (the Social-Ways code prints it
  too).
- ``reduce="best_of_k_window"``: the Social-GAN ``evaluate_model.py`` rule: for every window
  (``group``) the sample k minimising the *sum* of the window's errors is kept, separately for ADE
  and FDE. Needs ``group``.

Results come per pedestrian, per scene and averaged over all pedestrians (``ade``/``fde``)
and over scenes (``ade_scene_mean``/``fde_scene_mean``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from crowdkit.errors import InputError

REDUCTIONS = ("best_of_k", "mean_of_k", "best_of_k_window")


@dataclass(frozen=True)
class DisplacementErrors:
    """ADE/FDE in metres: means over pedestrians, per-pedestrian values and per-scene means."""

    ade: float
    fde: float
    ade_per_agent: np.ndarray
    fde_per_agent: np.ndarray
    per_scene: dict[str, tuple[float, float]] = field(default_factory=dict)
    reduce: str = "best_of_k"
    k: int = 1

    @property
    def ade_scene_mean(self) -> float:
        """Mean of the per-scene ADEs (each scene weighs the same)."""
        return (float(np.mean([v[0] for v in self.per_scene.values()])) if self.per_scene
                else self.ade)

    @property
    def fde_scene_mean(self) -> float:
        """Mean of the per-scene FDEs."""
        return (float(np.mean([v[1] for v in self.per_scene.values()])) if self.per_scene
                else self.fde)


def _as_samples(pred: np.ndarray, truth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pred = np.asarray(pred, dtype=np.float64)
    truth = np.asarray(truth, dtype=np.float64)
    if truth.ndim != 3 or truth.shape[-1] != 2:
        raise InputError(f"truth must have shape (N, T, 2), got {truth.shape}")
    if pred.ndim == 3:
        pred = pred[None]
    if pred.ndim != 4 or pred.shape[1:] != truth.shape:
        raise InputError(
            f"pred must have shape (K, N, T, 2) or (N, T, 2) matching truth {truth.shape}, got "
            f"{pred.shape}"
        )
    if truth.shape[0] == 0 or truth.shape[1] == 0:
        raise InputError("ade_fde needs at least one pedestrian and one predicted step")
    if not (np.isfinite(pred).all() and np.isfinite(truth).all()):
        raise InputError("pred/truth contain NaN or inf")
    return pred, truth


def _window_best(err: np.ndarray, group: np.ndarray) -> np.ndarray:
    """Per pedestrian, the error of the sample k that minimises the sum over its window."""
    _, inv = np.unique(group, return_inverse=True)
    sums = np.zeros((err.shape[0], inv.max() + 1))
    for k in range(err.shape[0]):
        sums[k] = np.bincount(inv, weights=err[k], minlength=sums.shape[1])
    best_k = np.argmin(sums, axis=0)[inv]
    return err[best_k, np.arange(err.shape[1])]


def ade_fde(
    pred: np.ndarray,
    truth: np.ndarray,
    *,
    reduce: str = "best_of_k",
    scene: np.ndarray | None = None,
    group: np.ndarray | None = None,
) -> DisplacementErrors:
    """ADE/FDE (m) of ``pred`` (K, N, T, 2) or (N, T, 2) against ``truth`` (N, T, 2).

    ``scene`` (N,) labels give the per-scene means; ``group`` (N,) window ids are needed for
    ``reduce="best_of_k_window"``.
    """
    if reduce not in REDUCTIONS:
        raise InputError(f"reduce={reduce!r} is not one of {REDUCTIONS}")
    pred, truth = _as_samples(pred, truth)
    dist = np.linalg.norm(pred - truth[None], axis=-1)  # (K, N, T)
    ade_k, fde_k = dist.mean(axis=-1), dist[..., -1]
    if reduce == "best_of_k":
        ade_i, fde_i = ade_k.min(axis=0), fde_k.min(axis=0)
    elif reduce == "mean_of_k":
        ade_i, fde_i = ade_k.mean(axis=0), fde_k.mean(axis=0)
    else:
        if group is None or np.shape(group) != (truth.shape[0],):
            raise InputError("reduce='best_of_k_window' needs group= with one window id per "
                             "pedestrian")
        ade_i, fde_i = (_window_best(ade_k, np.asarray(group)),
                        _window_best(fde_k, np.asarray(group)))
    per_scene: dict[str, tuple[float, float]] = {}
    if scene is not None:
        scene = np.asarray(scene)
        if scene.shape != (truth.shape[0],):
            raise InputError(f"scene must have shape ({truth.shape[0]},), got {scene.shape}")
        for s in np.unique(scene):
            m = scene == s
            per_scene[str(s)] = (float(ade_i[m].mean()), float(fde_i[m].mean()))
    return DisplacementErrors(
        ade=float(ade_i.mean()), fde=float(fde_i.mean()), ade_per_agent=ade_i, fde_per_agent=fde_i,
        per_scene=per_scene, reduce=reduce, k=pred.shape[0],
    )
