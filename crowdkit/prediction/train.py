"""Training and sampling of Social Ways: seeded, resumable, validated every epoch.

One iteration (the reference schedule, notes section 2.2): 1 + ``unroll_steps`` discriminator
updates on the same fake batch, then one generator update; with unrolling, D (weights *and* Adam
state, unlike the reference which restores only its Linear layers) is reset to its state after the
first update. No gradient flows through the unrolled steps (as in the reference, not Metz et al.).

Batches are whole windows (neighbours stay together), packed greedily up to ``batch_size`` agents
in an order shuffled per epoch (the reference walks frames in time order without shuffling).

Determinism: the batch order of epoch e comes from ``np.random.default_rng([seed, e])``; all noise
and soft labels come from one CPU ``torch.Generator`` seeded with ``seed``, whose state is saved in
the checkpoint; training runs under torch's deterministic settings (``deterministic``). Same seed,
data, code, thread count and machine give the same weights bit for bit, and a resumed run
continues exactly like an uninterrupted one (what changes the last bits: docs/prediction.md).

Checkpoints (``checkpoint_dir``): ``last.pt`` (model, both Adam states, the noise generator state,
torch's global RNG state, epoch/batch position, history) after every epoch and at the end, and
``best.pt`` (model state of the best validation ADE). They hold only tensors and plain Python
values and are read with ``torch.load(weights_only=True)``; files are replaced atomically.
"""

from __future__ import annotations

import contextlib
import copy
import math
import os
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from crowdkit.errors import InputError
from crowdkit.metrics import ade_fde
from crowdkit.prediction.socialways import (
    SocialWays,
    SocialWaysConfig,
    anchor_loss,
    discriminator_loss,
    generator_loss,
)
from crowdkit.prediction.windows import WindowSet, batch_indices, neighbour_index

LAST = "last.pt"
BEST = "best.pt"


@dataclass(frozen=True, eq=False)
class TrainResult:
    """The model with the best-validation weights loaded, and the per-epoch metrics."""

    model: SocialWays
    history: list[dict] = field(default_factory=list)
    best_epoch: int = -1
    best_val_ade: float = math.inf
    iterations: int = 0


def resolve_device(device: str) -> torch.device:
    """``"cpu"``, ``"cuda"`` or ``"auto"`` (CUDA when present)."""
    if device == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if device not in ("cpu", "cuda"):
        raise InputError(f"device {device!r} is not 'cpu', 'cuda' or 'auto'", argument="device")
    if device == "cuda" and not torch.cuda.is_available():
        raise InputError("device 'cuda' requested but CUDA is not available", argument="device")
    return torch.device(device)


class FrameTensors:
    """A WindowSet as device tensors, converted once; ``batch(idx)`` gives the agents ``idx``
    (whole windows = frames) with their padded neighbour index (-1 = padding, the mask) and
    their window label within the batch."""

    def __init__(self, ws: WindowSet, device: torch.device):
        self.group = ws.group
        self.device = device
        self.obs = torch.as_tensor(ws.obs, dtype=torch.float32, device=device)
        self.fut = torch.as_tensor(ws.fut, dtype=torch.float32, device=device)

    def batch(self, idx: np.ndarray):
        g = self.group[idx]
        local = np.concatenate([[0], np.cumsum(g[1:] != g[:-1])]) if g.size else g
        nbr = torch.as_tensor(neighbour_index(local), device=self.device)
        ii = torch.as_tensor(idx, device=self.device)
        return self.obs[ii], self.fut[ii], nbr, torch.as_tensor(local, device=self.device)


def augment(obs: torch.Tensor, fut: torch.Tensor, window: torch.Tensor, gen: torch.Generator):
    """Each window turned by theta ~ U(0, 2 pi) and mirrored (y -> -y before the turn) with
    probability 1/2, the same for all agents of the window (relative geometry is kept)."""
    n_w = int(window.max()) + 1 if window.numel() else 0
    theta = 2.0 * math.pi * torch.rand(n_w, generator=gen)
    sign = torch.where(torch.rand(n_w, generator=gen) < 0.5, -1.0, 1.0)
    cos, sin = torch.cos(theta), torch.sin(theta)
    # p' = R(theta) diag(1, sign) p, as row vectors p' = p @ M.
    m = torch.stack([torch.stack([cos, sin], -1), torch.stack([-sign * sin, sign * cos], -1)], -2)
    m = m.to(obs.device)[window]
    return obs @ m, fut @ m


def _check_data(cfg: SocialWaysConfig, ws: WindowSet, what: str) -> None:
    if len(ws) == 0:
        raise InputError(f"{what} set has no windows")
    if ws.obs.shape[1] != cfg.n_obs or ws.fut.shape[1] != cfg.n_pred:
        raise InputError(f"{what} windows are {ws.obs.shape[1]}+{ws.fut.shape[1]} steps, the model "
                         f"expects {cfg.n_obs}+{cfg.n_pred}")
    if abs(ws.dt_s - cfg.dt_s) > 1e-9:
        raise InputError(f"{what} windows have dt_s={ws.dt_s}, the model expects {cfg.dt_s}")


@torch.no_grad()
def predict(model: SocialWays, batch: WindowSet, *, k: int = 20, seed: int = 0,
            max_agents_per_chunk: int = 4096) -> np.ndarray:
    """K samples per agent, (K, N, n_pred, 2) world positions in metres, reproducible by
    ``seed``."""
    if k < 1:
        raise InputError(f"k={k} must be >= 1")
    _check_data(model.cfg, batch, "prediction")
    device = next(model.parameters()).device
    was_training = model.training
    model.eval()
    gen = torch.Generator().manual_seed(int(seed))
    out = np.empty((k, len(batch), model.cfg.n_pred, 2))
    data = FrameTensors(batch, device)
    for idx in batch_indices(batch, batch_size=max(1, max_agents_per_chunk // k), rng=None):
        obs, _, nbr, _ = data.batch(idx)
        out[:, idx] = model.sample(obs, nbr, k=k, generator=gen).cpu().numpy()
    model.train(was_training)
    return out


def _atomic_save(obj: dict, path: Path) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)


def _unpack_data(data) -> tuple[WindowSet, WindowSet | None]:
    if hasattr(data, "train") and hasattr(data, "val"):
        return data.train, data.val
    if isinstance(data, (tuple, list)) and len(data) == 2:
        return data[0], data[1]
    if isinstance(data, WindowSet):
        return data, None
    raise InputError("data must be a Benchmark, a (train, val) pair of WindowSets or a WindowSet")


def make_optimizers(model: SocialWays) -> tuple[torch.optim.Adam, torch.optim.Adam]:
    """Adam for G (attention, embedding, encoder, decoder) and for D (with its Q head), as the
    reference's parameter groups; ``fused`` kernels (one op per step, not one per tensor)."""
    cfg = model.cfg
    return (torch.optim.Adam(model.generator.parameters(), lr=cfg.lr_g, betas=cfg.betas,
                             fused=True),
            torch.optim.Adam(model.discriminator.parameters(), lr=cfg.lr_d, betas=cfg.betas,
                             fused=True))


def _d_snapshot(model: SocialWays, opt_d: torch.optim.Optimizer) -> tuple[list, list]:
    """(live tensors, copies) of D's weights and Adam state (moments, step counts), to be copied
    back in place after the unrolled updates (the same values as a state_dict round trip)."""
    params = list(model.discriminator.parameters())
    adam = [v for q in params for v in opt_d.state[q].values() if torch.is_tensor(v)]
    live = [*params, *model.discriminator.buffers(), *adam]
    return live, [t.detach().clone() for t in live]


def train_step(model: SocialWays, opt_g, opt_d, obs, fut, nbr,
               gen: torch.Generator) -> dict[str, float]:
    """One iteration: 1 + ``unroll_steps`` D updates, then one G update (module docstring).

    The observation is encoded once; K = max(variety_k, 1) samples are decoded together; the
    first (detached) is the fake of the D step(s); the G loss (adversarial + info on that sample,
    variety = the best of the K per agent) is then backpropagated through that one pass.
    """
    cfg = model.cfg
    n, k = obs.shape[0], max(cfg.variety_k, 1, 2 * bool(cfg.anchors))
    z, c = model.sample_latent(k * n, generator=gen)
    z, c = z.reshape(k, n, -1), c.reshape(k, n, -1)
    enc = model.generator.encode(obs, nbr)
    a = a_k = target = None
    if cfg.anchors:
        # Sample 0 (the fake) on an anchor drawn from the model's distribution, sample 1 on the
        # anchor closest to the truth (MultiPath's regression target) or, with the variety
        # loss, on the best of the model's own K samples (anchors allocated as at test time).
        target = model.generator.closest_anchor(enc, fut)
        a = torch.stack([model.generator.draw_anchors(enc, gen), target])
        a_k = model.generator.allocate_anchors(enc, k) if cfg.variety_k else None
    if cfg.variety_k:
        # min_k of the variety loss: its gradient is the best sample's, so the K rollouts run
        # without a graph and only sample 0 (adversarial/info) and each agent's best are redone.
        with torch.no_grad():
            err = ((model.generator.decode(enc, z, c, a_k if cfg.anchors else None)
                    - fut[None]) ** 2).sum(-1).mean(-1)
        best = err.argmin(dim=0)
        rows = torch.arange(n, device=obs.device)
        z, c = torch.stack([z[0], z[best, rows]]), torch.stack([c[0], c[best, rows]])
        if cfg.anchors:
            a = torch.stack([a[0], a_k[best, rows]])
    samples = model.generator.decode(enc, z, c, a)  # (1 or 2, N, T, 2), with gradients
    fake = samples[0].detach()
    logs: dict[str, float] = {}
    backup = None
    for u in range(1 + cfg.unroll_steps):
        opt_d.zero_grad(set_to_none=True)
        ld = discriminator_loss(model, obs, fut, fake, c[0], generator=gen)
        ld["loss_d"].backward()
        opt_d.step()
        if u == 0:
            logs.update({key: v.detach() for key, v in ld.items()})
            if cfg.unroll_steps:
                backup = _d_snapshot(model, opt_d)
    opt_g.zero_grad(set_to_none=True)
    d_params = list(model.discriminator.parameters())
    for q in d_params:  # G's step needs no D gradients (and skips D's observation branch)
        q.requires_grad_(False)
    try:
        lg = generator_loss(model, obs, fut, samples[0], c[0], generator=gen,
                            samples=samples[1:] if cfg.variety_k else None)
        if cfg.anchors:  # with the variety loss the regression is its term already
            la = anchor_loss(enc.anchor_logits, target, None if cfg.variety_k else samples[1], fut,
                             cfg)
            lg = {**lg, **la, "loss_g": lg["loss_g"] + la["loss_anchor"]}
        lg["loss_g"].backward()
    finally:
        for q in d_params:
            q.requires_grad_(True)
    opt_g.step()
    if backup is not None:
        with torch.no_grad():
            for live, saved in zip(*backup):
                live.copy_(saved)
    logs.update({key: v.detach() for key, v in lg.items()})
    return {key: float(v) for key, v in logs.items()}


@contextlib.contextmanager
def deterministic(device: torch.device) -> Iterator[None]:
    """torch's deterministic algorithms (an op without one warns), cuDNN without autotuning and,
    on CUDA, cuBLAS's fixed workspace; the previous settings are restored afterwards."""
    if device.type == "cuda":
        os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")
    before = (torch.are_deterministic_algorithms_enabled(),
              torch.is_deterministic_algorithms_warn_only_enabled(),
              torch.backends.cudnn.deterministic, torch.backends.cudnn.benchmark)
    torch.use_deterministic_algorithms(True, warn_only=True)
    torch.backends.cudnn.deterministic, torch.backends.cudnn.benchmark = True, False
    try:
        yield
    finally:
        torch.use_deterministic_algorithms(before[0], warn_only=before[1])
        torch.backends.cudnn.deterministic, torch.backends.cudnn.benchmark = before[2], before[3]


PREFIT_BATCH = 512  # agents per pre-fit batch (whole windows, as the GAN's batches)


def prefit_anchor_head(model: SocialWays, train_ws: WindowSet, frames: FrameTensors, *,
                       seed: int, gen: torch.Generator, augment_windows: bool) -> dict:
    """Before the GAN's epochs: ``anchor_prefit_epochs`` passes of the anchor cross-entropy alone
    (the closest anchor as target) over the anchor head and what feeds it (with the "encoder"
    head also LSTM-E and the pooling), Adam at lr_g, batches of ``PREFIT_BATCH`` agents in the
    order ``default_rng([seed, 10**6 + e])``, augmented as the GAN's. One GAN epoch in batches of
    64 is too few updates for the head to learn what the observation tells about the anchor
    (docs/prediction.md); nothing is decoded here, so a pass costs a fraction of a GAN epoch.
    Returns the mean cross-entropy of each pass."""
    cfg = model.cfg
    g = model.generator
    opt = torch.optim.Adam(g.parameters(), lr=cfg.lr_g, betas=cfg.betas)  # only those with a grad
    losses = {}
    for e in range(cfg.anchor_prefit_epochs):
        total, n = 0.0, 0
        for idx in batch_indices(train_ws, batch_size=PREFIT_BATCH,
                                 rng=np.random.default_rng([seed, 10**6 + e])):
            obs, fut, nbr, window = frames.batch(idx)
            if augment_windows:
                obs, fut = augment(obs, fut, window, gen)
            enc = g.encode(obs, nbr, anchors_only=True)
            loss = torch.nn.functional.cross_entropy(enc.anchor_logits, g.closest_anchor(enc, fut))
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            total, n = total + float(loss.detach()) * len(idx), n + len(idx)
        losses[f"prefit_ce_{e}"] = total / max(n, 1)
    return losses


def train(model_cfg: SocialWaysConfig, data, *, device: str = "cpu", **kwargs) -> TrainResult:
    """Train Social Ways on ``data`` (a Benchmark or (train, val) WindowSets) on ``device``.

    Keyword arguments (``_train``): stops after ``epochs`` passes or ``iterations`` generator
    updates, whichever comes first; ``seed``; each epoch ends with best-of-``val_k`` ADE/FDE (m)
    on the validation set (fixed ``val_seed`` noise, so epochs are comparable), then
    ``on_epoch(epoch, metrics)``; with ``checkpoint_dir`` an existing ``last.pt`` of the same
    config is resumed; ``augment_windows`` turns and mirrors every training window (``augment``).
    """
    dev = resolve_device(device)
    with deterministic(dev):
        return _train(model_cfg, data, dev=dev, **kwargs)


def _train(
    model_cfg: SocialWaysConfig,
    data,
    *,
    epochs: int | None = None,
    iterations: int | None = None,
    seed: int = 0,
    checkpoint_dir: str | Path | None = None,
    dev: torch.device,
    on_epoch: Callable[[int, dict], None] | None = None,
    progress: bool = True,
    val_k: int = 20,
    val_seed: int = 12345,
    augment_windows: bool = False,
) -> TrainResult:
    """The body of ``train``, under deterministic settings."""
    if epochs is None and iterations is None:
        raise InputError("give epochs= or iterations=")
    if (epochs is not None and epochs < 1) or (iterations is not None and iterations < 1):
        raise InputError("epochs and iterations must be >= 1")
    from tqdm.auto import tqdm  # only the training loop needs it

    train_ws, val_ws = _unpack_data(data)
    _check_data(model_cfg, train_ws, "training")
    if val_ws is not None and len(val_ws):
        _check_data(model_cfg, val_ws, "validation")
    torch.manual_seed(seed)  # weight initialisation
    model = SocialWays(model_cfg).to(dev)
    if model_cfg.anchors:  # the anchors the generator refines, from the training split only
        from crowdkit.prediction.baselines import fit_anchors

        fitted = fit_anchors(train_ws.obs, train_ws.fut, k=model_cfg.anchors,
                             n_bins=model_cfg.anchor_bins, seed=seed)
        model.generator.set_anchors(fitted.edges, fitted.anchors, fitted.counts)
        if model_cfg.anchor_head == "history":
            nbr = (torch.as_tensor(neighbour_index(train_ws.group), device=dev)
                   if model_cfg.anchor_neighbours else None)
            model.generator.set_history_scale(
                torch.as_tensor(train_ws.obs, dtype=torch.float32, device=dev), nbr)
    opt_g, opt_d = make_optimizers(model)
    gen = torch.Generator().manual_seed(int(seed))
    n_batches = len(batch_indices(train_ws, batch_size=model_cfg.batch_size, rng=None))
    if epochs is None:
        epochs = math.ceil(iterations / n_batches)
    # Batches pack whole windows, so a shuffled epoch may hold a few more batches than the
    # unshuffled count: with ``epochs`` only, epochs bound the loop, not a batch count.
    max_iter = iterations if iterations is not None else math.inf

    epoch, batch_pos, step = 0, 0, 0
    history: list[dict] = []
    prefit: dict | None = None  # the pre-fit's record (anchor_prefit_epochs), once it has run
    best_ade, best_epoch, best_state = math.inf, -1, None
    ckpt = Path(checkpoint_dir) if checkpoint_dir is not None else None
    if ckpt is not None:
        ckpt.mkdir(parents=True, exist_ok=True)
        if (ckpt / LAST).exists():
            # On the CPU: RNG states must stay CPU byte tensors;
            # load_state_dict moves weights to dev.
            st = torch.load(ckpt / LAST, map_location="cpu", weights_only=True)
            # compared as configs: a field added since, at its default, is the same config
            if (SocialWaysConfig.from_dict(st["config"]) != model_cfg or st["seed"] != seed
                    or bool(st.get("augment", False)) != augment_windows):
                raise InputError(f"{ckpt / LAST} was written with another config or seed",
                                 argument="checkpoint_dir")
            model.load_state_dict(st["model"])
            opt_g.load_state_dict(st["opt_g"])
            opt_d.load_state_dict(st["opt_d"])
            gen.set_state(st["noise_rng"])
            torch.set_rng_state(st["torch_rng"])
            epoch, batch_pos, step = int(st["epoch"]), int(st["batch_pos"]), int(st["step"])
            history = list(st["history"])
            prefit = st.get("prefit")
            best_ade, best_epoch = float(st["best_val_ade"]), int(st["best_epoch"])
            if (ckpt / BEST).exists():
                best_state = torch.load(ckpt / BEST, map_location=dev, weights_only=True)["model"]

    def save_last() -> None:
        if ckpt is None:
            return
        _atomic_save({
            "config": model_cfg.to_dict(), "seed": seed, "model": model.state_dict(),
            "opt_g": opt_g.state_dict(), "opt_d": opt_d.state_dict(), "noise_rng": gen.get_state(),
            "torch_rng": torch.get_rng_state(), "augment": augment_windows, "epoch": epoch,
            "batch_pos": batch_pos, "step": step,
            "history": history, "best_val_ade": best_ade, "best_epoch": best_epoch,
            "prefit": prefit,
        }, ckpt / LAST)

    frames = FrameTensors(train_ws, dev)
    model.train()
    if prefit is None and model_cfg.anchor_prefit_epochs:
        t0 = time.perf_counter()
        prefit = prefit_anchor_head(model, train_ws, frames, seed=seed, gen=gen,
                                    augment_windows=augment_windows)
        prefit["prefit_seconds"] = time.perf_counter() - t0
        save_last()
    while epoch < epochs and step < max_iter:
        batches = batch_indices(train_ws, batch_size=model_cfg.batch_size,
                                rng=np.random.default_rng([seed, epoch]))
        sums: dict[str, float] = {}
        n_done, n_agents, t0 = 0, 0, time.perf_counter()
        bar = tqdm(total=len(batches), initial=batch_pos, desc=f"epoch {epoch}",
                   disable=not progress, leave=False)
        for b in range(batch_pos, len(batches)):
            if step >= max_iter:
                break
            obs, fut, nbr, window = frames.batch(batches[b])
            if augment_windows:
                obs, fut = augment(obs, fut, window, gen)
            logs = train_step(model, opt_g, opt_d, obs, fut, nbr, gen)
            for key, v in logs.items():
                sums[key] = sums.get(key, 0.0) + v
            n_done += 1
            n_agents += len(batches[b])
            step += 1
            batch_pos = b + 1
            bar.update(1)
            bar.set_postfix(loss_g=f"{logs['loss_g']:.3f}", loss_d=f"{logs['loss_d']:.3f}")
        bar.close()
        if batch_pos < len(batches):  # stopped mid-epoch by the iteration budget
            save_last()
            break
        metrics = {key: v / max(n_done, 1) for key, v in sums.items()}
        metrics.update(epoch=epoch, iterations=step, train_samples_per_s=n_agents
                       / max(time.perf_counter() - t0, 1e-9))
        if val_ws is not None and len(val_ws):
            err = ade_fde(predict(model, val_ws, k=val_k, seed=val_seed), val_ws.fut)
            metrics.update(val_ade=err.ade, val_fde=err.fde)
            if err.ade < best_ade:
                best_ade, best_epoch = err.ade, epoch
                best_state = copy.deepcopy(model.state_dict())
                if ckpt is not None:
                    _atomic_save({"config": model_cfg.to_dict(), "model": best_state,
                                  "epoch": epoch}, ckpt / BEST)
        metrics["seconds"] = time.perf_counter() - t0
        if epoch == 0 and prefit is not None:  # the pre-fit counts in the first epoch's time
            metrics.update(prefit)
            metrics["seconds"] += prefit["prefit_seconds"]
        history.append(metrics)
        epoch, batch_pos = epoch + 1, 0
        save_last()
        if on_epoch is not None:
            on_epoch(metrics["epoch"], metrics)
    if best_state is not None:
        model.load_state_dict(best_state)
    model.eval()
    return TrainResult(model=model, history=history, best_epoch=best_epoch, best_val_ade=best_ade,
                       iterations=step)


def load_model(path: str | Path, *, device: str = "cpu") -> SocialWays:
    """A model from a ``best.pt``/``last.pt`` file (read with weights_only=True)."""
    st = torch.load(Path(path), map_location=resolve_device(device), weights_only=True)
    model = SocialWays(SocialWaysConfig.from_dict(st["config"])).to(resolve_device(device))
    model.load_state_dict(st["model"])
    return model.eval()
