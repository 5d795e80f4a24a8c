"""Sample-set metrics of predictive distributions (D4.3 section 2.1.4.4.1).

Both compare a set of real trajectories S_r with a set of generated ones S_g, each of shape
(n, T, 2) holding the *predicted* points only (callers drop the observed part, as the
Social-Ways ``calc_statistics.py`` does). Ground metric (``metric=``), named in every result:

- ``"euclidean"`` (default): d(a, b) = (1/T) sum_t ||a_t - b_t||, the mean Euclidean distance over
  the predicted points, in metres (not POT's ``ot.dist`` default, the *squared* distance);
- ``"flat_euclidean"``: ||vec(a) - vec(b)||, the L2 norm of the concatenated points (the
  CVPRW-era toy script); a true vector norm, so 1-NN uses a cKDTree.

1-NN two-sample test: leave-one-out accuracy of a 1-NN classifier on S_r ∪ S_g (labels
real/fake); 50 % is ideal, ~100 % means the samples are far from the real ones, ~0 % that they
copy them. Ties go to the lower index (real before fake), as ``np.argmin`` does.

EMD: exact optimal transport between the two uniform empirical measures (POT ``ot.emd2``) on
the plain cost matrix d(real_i, fake_j) (the reference symmetrised it by mistake); any solver
status other than optimal raises ``OptimalTransportError`` (POT only warns).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.distance import cdist

from crowdkit.errors import CrowdkitError, InputError

METRICS = ("euclidean", "flat_euclidean")
_METRIC_NAMES = {"euclidean": "mean_euclidean_m", "flat_euclidean": "flat_euclidean_m"}
_POT_OPTIMAL = 1  # POT's emd result_code for "optimal"


class OptimalTransportError(CrowdkitError):
    """The exact OT solver stopped without an optimal plan (e.g. numItermax reached)."""


@dataclass(frozen=True)
class NNAccuracy:
    """Leave-one-out 1-NN two-sample accuracies (fractions in [0, 1]); 0.5 is ideal."""

    overall: float
    real: float
    fake: float
    metric: str


@dataclass(frozen=True)
class EMDResult:
    """EMD between two sample sets, with the name of its ground metric (``value`` in metres)."""

    value: float
    metric: str
    n_real: int
    n_fake: int


def _check_sets(real: np.ndarray, fake: np.ndarray, metric: str) -> tuple[np.ndarray, np.ndarray]:
    if metric not in METRICS:
        raise InputError(f"metric={metric!r} is not one of {METRICS}")
    real = np.asarray(real, dtype=np.float64)
    fake = np.asarray(fake, dtype=np.float64)
    for name, a in (("real", real), ("fake", fake)):
        if a.ndim != 3 or a.shape[-1] != 2 or a.shape[0] == 0:
            raise InputError(f"{name} must have shape (n>0, T, 2), got {a.shape}")
        if not np.isfinite(a).all():
            raise InputError(f"{name} contains NaN or inf")
    if real.shape[1] != fake.shape[1]:
        raise InputError(f"real and fake have different lengths T: {real.shape[1]} vs "
                         f"{fake.shape[1]}")
    return real, fake


def pairwise_distances(a: np.ndarray, b: np.ndarray, *, metric: str = "euclidean") -> np.ndarray:
    """The (n_a, n_b) matrix of trajectory distances d(a_i, b_j) in metres (see module
    docstring)."""
    a, b = _check_sets(a, b, metric)
    if metric == "flat_euclidean":
        return cdist(a.reshape(len(a), -1), b.reshape(len(b), -1))
    # One C-level cdist per time step keeps memory at n_a * n_b instead of n_a * n_b * T.
    d = np.zeros((len(a), len(b)))
    for t in range(a.shape[1]):
        d += cdist(a[:, t], b[:, t])
    return d / a.shape[1]


def nn_two_sample_accuracy(real: np.ndarray, fake: np.ndarray, *,
                           metric: str = "euclidean") -> NNAccuracy:
    """Leave-one-out 1-NN accuracy on S_r ∪ S_g: overall, real-side and fake-side fractions."""
    real, fake = _check_sets(real, fake, metric)
    n_r = len(real)
    pooled = np.concatenate([real, fake])
    if metric == "flat_euclidean":
        # k=2: the first neighbour of each point is (usually) the point itself; drop self by index.
        flat = pooled.reshape(len(pooled), -1)
        _, idx = cKDTree(flat).query(flat, k=2)
        self_first = idx[:, 0] == np.arange(len(pooled))
        nn = np.where(self_first, idx[:, 1], idx[:, 0])
    else:
        d = pairwise_distances(pooled, pooled, metric=metric)
        np.fill_diagonal(d, np.inf)  # leave one out: a sample is never its own neighbour
        nn = np.argmin(d, axis=1)
    real_ok = nn[:n_r] < n_r
    fake_ok = nn[n_r:] >= n_r
    return NNAccuracy(
        overall=float((real_ok.sum() + fake_ok.sum()) / len(pooled)),
        real=float(real_ok.mean()), fake=float(fake_ok.mean()), metric=_METRIC_NAMES[metric],
    )


def emd(real: np.ndarray, fake: np.ndarray, *, metric: str = "euclidean",
        num_iter_max: int = 10_000_000) -> EMDResult:
    """Exact EMD (POT ``ot.emd2``) between uniform measures on S_r and S_g, with the metric's name.

    Raises OptimalTransportError if the network simplex stops before optimality.
    """
    import ot  # POT is heavy to import; only pay for it when an EMD is asked for

    real, fake = _check_sets(real, fake, metric)
    cost = pairwise_distances(real, fake, metric=metric)
    a = np.full(len(real), 1.0 / len(real))
    b = np.full(len(fake), 1.0 / len(fake))
    with warnings.catch_warnings():
        # POT warns on non-optimal exits; the result code below turns that into an error.
        warnings.simplefilter("ignore", UserWarning)
        value, log = ot.emd2(a, b, cost, numItermax=int(num_iter_max), log=True)
    if int(log["result_code"]) != _POT_OPTIMAL:
        raise OptimalTransportError(
            f"ot.emd2 did not reach optimality ({log['warning']}); n_real={len(real)}, "
            f"n_fake={len(fake)}, num_iter_max={num_iter_max}"
        )
    return EMDResult(value=float(value), metric=_METRIC_NAMES[metric], n_real=len(real),
                     n_fake=len(fake))


def by_condition(
    fn: Callable[..., NNAccuracy | EMDResult],
    real: np.ndarray,
    fake: np.ndarray,
    *,
    real_condition: np.ndarray,
    fake_condition: np.ndarray,
    metric: str = "euclidean",
) -> tuple[dict[int, NNAccuracy | EMDResult], float]:
    """Apply ``nn_two_sample_accuracy`` or ``emd`` per condition; return (per condition, mean).

    The mean is over conditions of ``.overall`` (1-NN) or ``.value`` (EMD). Every condition
    present in ``real_condition`` must also have fake samples.
    """
    real_condition = np.asarray(real_condition)
    fake_condition = np.asarray(fake_condition)
    if real_condition.shape != (len(real),) or fake_condition.shape != (len(fake),):
        raise InputError("real_condition/fake_condition need one label per trajectory")
    out: dict[int, NNAccuracy | EMDResult] = {}
    for c in np.unique(real_condition):
        f = fake_condition == c
        if not f.any():
            raise InputError(f"condition {c!r} has real samples but no fake ones")
        out[c.item()] = fn(real[real_condition == c], fake[f], metric=metric)
    vals = [getattr(r, "overall", None) if isinstance(r, NNAccuracy) else r.value
            for r in out.values()]
    return out, float(np.mean(vals))
