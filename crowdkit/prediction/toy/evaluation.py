"""Scores of generated toy samples (D4.3 2.1.4.4.1): 1-NN two-sample accuracy and EMD per condition.

Per condition, S_r = the first |S_r| real futures (frame order, the reference's
``real_samples[:20]``) and S_g = |S_g| samples of G for the condition's observation; the
leave-one-out 1-NN accuracy (0.5 ideal) and the EMD (POT; ground metric the mean Euclidean distance
over predicted points) per condition and their means (crowdkit.metrics). Evaluation noise
comes from a fixed seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from crowdkit.errors import InputError
from crowdkit.metrics import by_condition, emd, nn_two_sample_accuracy
from crowdkit.prediction.toy.data import ToySet
from crowdkit.prediction.windows import windows_from_arrays


@dataclass(frozen=True)
class ToyEval:
    """1-NN accuracies (fractions; 0.5 ideal) and EMD (m) at one iteration, per
    condition and mean."""

    iteration: int
    nn_acc: float
    nn_acc_real: float
    nn_acc_fake: float
    emd: float
    nn_acc_per_condition: tuple[float, ...]
    emd_per_condition: tuple[float, ...]
    metric: str

    def row(self) -> dict[str, float]:
        """A flat record (one line of the curves table)."""
        out = {"iteration": self.iteration, "nn_acc": self.nn_acc, "nn_acc_real": self.nn_acc_real,
               "nn_acc_fake": self.nn_acc_fake, "emd": self.emd}
        out.update({f"nn_acc_c{c}": v for c, v in enumerate(self.nn_acc_per_condition)})
        out.update({f"emd_c{c}": v for c, v in enumerate(self.emd_per_condition)})
        return out


def score_samples(*, fake: np.ndarray, real: np.ndarray, real_condition: np.ndarray,
                  iteration: int = 0, metric: str = "euclidean") -> ToyEval:
    """Score fake samples (C, |S_g|, n_pred, 2), row c for condition c, against S_r (with
    labels)."""
    fake = np.asarray(fake, dtype=np.float64)
    if fake.ndim != 4:
        raise InputError(f"fake must be (C, n_fake, n_pred, 2), got {fake.shape}")
    fake_condition = np.repeat(np.arange(fake.shape[0]), fake.shape[1])
    flat = fake.reshape(-1, *fake.shape[2:])
    nn, nn_mean = by_condition(nn_two_sample_accuracy, real, flat, real_condition=real_condition,
                               fake_condition=fake_condition, metric=metric)
    em, em_mean = by_condition(emd, real, flat, real_condition=real_condition,
                               fake_condition=fake_condition, metric=metric)
    conds = sorted(nn)
    return ToyEval(
        iteration=int(iteration), nn_acc=nn_mean,
        nn_acc_real=float(np.mean([nn[c].real for c in conds])),
        nn_acc_fake=float(np.mean([nn[c].fake for c in conds])), emd=em_mean,
        nn_acc_per_condition=tuple(nn[c].overall for c in conds),
        emd_per_condition=tuple(em[c].value for c in conds), metric=em[conds[0]].metric,
    )


def sample_conditions(model, toy: ToySet, *, k: int = 20, seed: int = 0,
                      scale: float = 1.0) -> np.ndarray:
    """|S_g| = k samples of G for each condition's observation: (C, k, n_pred, 2), in toy units.

    ``scale``: the factor by which the model's training coordinates exceed the toy's.
    """
    from crowdkit.prediction.train import predict

    obs = toy.condition_obs() * scale
    ws = windows_from_arrays(obs, np.zeros((len(obs), toy.params.n_pred, 2)), dt_s=toy.params.dt_s,
                             scene="toy")
    return np.swapaxes(predict(model, ws, k=k, seed=seed), 0, 1) / scale


def evaluate_toy(model, toy: ToySet, *, real: tuple[np.ndarray, np.ndarray] | None = None,
                 n_real: int = 20,
                 n_fake: int = 20, seed: int = 0, iteration: int = 0, metric: str = "euclidean",
                 scale: float = 1.0) -> tuple[ToyEval, np.ndarray]:
    """(scores, samples (C, n_fake, n_pred, 2)) of ``model``; S_r is ``real`` or
    ``toy.real_set``."""
    real_fut, real_cond = real if real is not None else toy.real_set(n_per_condition=n_real)
    fake = sample_conditions(model, toy, k=n_fake, seed=seed, scale=scale)
    return score_samples(fake=fake, real=real_fut, real_condition=real_cond, iteration=iteration,
                         metric=metric), fake


def summary_table(curves):
    """Final 1-NN and EMD per variant: mean and sd over seeds of each seed's last evaluation."""
    last = curves.loc[curves.groupby(["variant", "seed"])["iteration"].idxmax()]
    agg = last.groupby("variant", sort=False).agg(
        nn_acc_mean=("nn_acc", "mean"), nn_acc_std=("nn_acc", "std"), emd_mean=("emd", "mean"),
        emd_std=("emd", "std"), seeds=("seed", "nunique"), iteration=("iteration", "max"))
    return agg.reset_index()
