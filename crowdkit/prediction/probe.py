"""Supervised probes: how much an agent's observed history tells about its future beyond
constant velocity and the ``anchors_k20`` baseline (docs/prediction.md, "What the history
tells").

A probe (``HistoryProbe``, trained by ``fit_probe``) is a plain MLP (two hidden layers, ReLU)
on the observation in the agent's heading frame (the n_obs positions relative to p_0 and the
n_obs - 1 displacements, m), trained with Adam on the training split (each window also mirrored,
y -> -y) and scored on another split. It comes in two kinds:

- the mean probe (no anchors): one forecast per agent, constant velocity plus a learned residual,
  trained with the squared error: the best mean forecast the history supports;
- the anchor probe: the K anchors of the agent's speed bin (``fit_anchors``), each plus a learned
  residual given the observation and the anchor, trained winner-takes-all (the squared error of
  the refined anchor closest to the truth): best-of-K per agent, as that metric counts.

The last layer starts at zero, so an untrained probe is constant velocity or the anchors. The
epoch kept is the one with the lowest error on the scoring split, which favours the probe.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from crowdkit.errors import InputError
from crowdkit.prediction.baselines import ResidualAnchors, heading_frame
from crowdkit.prediction.windows import WindowSet

_MIRROR = np.array([1.0, -1.0])


@dataclass(frozen=True)
class ProbeParams:
    """Hidden width, epochs, batch size (agents), Adam learning rate and seed of a probe."""

    hidden: int = 128
    epochs: int = 6
    batch_size: int = 256
    lr: float = 1e-3
    seed: int = 0

    def __post_init__(self) -> None:
        for key in ("hidden", "epochs", "batch_size"):
            if getattr(self, key) < 1:
                raise InputError(f"{key}={getattr(self, key)} must be >= 1", argument=key)
        if not self.lr > 0:
            raise InputError(f"lr={self.lr} must be > 0", argument="lr")


def history_features(obs: np.ndarray) -> np.ndarray:
    """(N, 4 n_obs - 2) heading-frame positions relative to p_0 and displacements (m)."""
    origin, rot = heading_frame(obs)
    local = (obs - origin[:, None]) @ rot
    return np.concatenate([local.reshape(len(obs), -1),
                           np.diff(local, axis=1).reshape(len(obs), -1)], axis=1)


def _training_arrays(ws: WindowSet) -> tuple[np.ndarray, np.ndarray]:
    """Features and heading-frame futures of ``ws`` and of its mirror image."""
    origin, rot = heading_frame(ws.obs)
    x = history_features(ws.obs)
    y = (ws.fut - origin[:, None]) @ rot
    n = len(ws)
    x_m = (x.reshape(n, -1, 2) * _MIRROR).reshape(n, -1)
    return np.concatenate([x, x_m]), np.concatenate([y, y * _MIRROR])


class HistoryProbe:
    """An MLP refining K heading-frame base futures (constant velocity plus an anchor of the
    agent's speed bin; K = 1 and no anchor for the mean probe) given the observation."""

    def __init__(self, n_obs: int, n_pred: int, anchors: ResidualAnchors | None, hidden: int):
        import torch

        self.n_pred = n_pred
        self.anchors = self.edges = None
        n_in = 4 * n_obs - 2
        if anchors is not None:
            self.anchors = torch.as_tensor(anchors.anchors, dtype=torch.float32)
            self.edges = torch.as_tensor(anchors.edges, dtype=torch.float32)
            n_in += 2 * n_pred
        self.net = torch.nn.Sequential(
            torch.nn.Linear(n_in, hidden), torch.nn.ReLU(),
            torch.nn.Linear(hidden, hidden), torch.nn.ReLU(), torch.nn.Linear(hidden, 2 * n_pred))
        torch.nn.init.zeros_(self.net[-1].weight)  # untrained: the base futures
        torch.nn.init.zeros_(self.net[-1].bias)

    def local(self, x):
        """(K, N, n_pred, 2) heading-frame futures from features x (N, F)."""
        import torch

        n = len(x)
        speed = x[:, -2:].norm(dim=-1)  # the last displacement lies along +x
        steps = torch.arange(1, self.n_pred + 1, dtype=x.dtype)
        base = torch.stack([speed[:, None] * steps, torch.zeros(n, self.n_pred)], -1)[None]
        inp = x[None]
        if self.anchors is not None:
            a = self.anchors[torch.bucketize(speed, self.edges)].transpose(0, 1)  # (K, N, T, 2)
            base = base + a
            inp = torch.cat([inp.expand(len(a), -1, -1), a.reshape(len(a), n, -1)], -1)
        return base + self.net(inp).reshape(len(base), n, self.n_pred, 2)

    def predict(self, obs: np.ndarray) -> np.ndarray:
        """(K, N, n_pred, 2) world positions (m)."""
        import torch

        with torch.no_grad():
            out = self.local(torch.as_tensor(history_features(obs), dtype=torch.float32))
        origin, rot = heading_frame(obs)
        return out.numpy().astype(np.float64) @ np.swapaxes(rot, -1, -2)[None] + origin[:, None]

    def best_of_k_ade(self, ws: WindowSet) -> float:
        """ADE (m) of each agent's best of the K futures, averaged over agents."""
        err = np.linalg.norm(self.predict(ws.obs) - ws.fut[None], axis=-1).mean(-1)
        return float(err.min(0).mean())


def fit_probe(train: WindowSet, score: WindowSet, anchors: ResidualAnchors | None = None,
              params: ProbeParams = ProbeParams()) -> tuple[HistoryProbe, list[float]]:
    """Train a ``HistoryProbe`` on ``train`` (mirrored too) with the winner-takes-all squared
    error min_k mean_t ||y_k - y||^2 (for K = 1 the squared error); returns the probe at its
    best epoch on ``score`` and the best-of-K ADE on ``score`` after each epoch (entry 0:
    untrained, i.e. constant velocity or the anchors)."""
    import copy

    import torch

    if len(train) == 0 or len(score) == 0:
        raise InputError("the probe needs training and scoring windows")
    torch.manual_seed(params.seed)
    x, y = (torch.as_tensor(a, dtype=torch.float32) for a in _training_arrays(train))
    probe = HistoryProbe(train.obs.shape[1], train.fut.shape[1], anchors, params.hidden)
    opt = torch.optim.Adam(probe.net.parameters(), lr=params.lr)
    gen = torch.Generator().manual_seed(params.seed)
    history = [probe.best_of_k_ade(score)]
    best_state = copy.deepcopy(probe.net.state_dict())
    for _ in range(params.epochs):
        order = torch.randperm(len(x), generator=gen)
        for i in range(0, len(x), params.batch_size):
            idx = order[i: i + params.batch_size]
            err = ((probe.local(x[idx]) - y[idx][None]) ** 2).sum(-1).mean(-1)  # (K, B)
            opt.zero_grad()
            err.min(0).values.mean().backward()
            opt.step()
        history.append(probe.best_of_k_ade(score))
        if history[-1] < min(history[:-1]):
            best_state = copy.deepcopy(probe.net.state_dict())
    probe.net.load_state_dict(best_state)
    return probe, history
