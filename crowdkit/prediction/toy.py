"""The multi-modal toy benchmark of D4.3 section 2.1.4.4 (Figures 9, 12, 13).

Toy set (Figure 9, ``generate_toy``): C = 6 conditions start on a circle at the angles
theta_c = start + c * 360/C deg and walk radially towards the centre; after the n_obs = 2 observed
points each splits into M = 3 modes, turning by (m - 1) * 16 deg. Point k of a sample lies at
radius r_k (1.0, 0.75 | 0.5, 0.25: the reference's 4, 3 | 2, 1 divided by 4) and angle
theta_c + turn_m + sum_{j <= k} e_j for predicted points, with e_j ~ U(-w_j, w_j), w = (2, 3) deg,
so the noise accumulates along a track. These are the reference ``create_toy.py`` defaults (HEAD);
its earlier version (turn 20 deg, e_j ~ N(0, sigma_j), sigma = (1.5, 2.5) deg, 576 samples) is
``ToyParams(turn_deg=20, noise="normal", noise_deg=(1.5, 2.5), n_per_mode=32)``. Samples are
ordered as the reference's loop index ii: condition c = ii // (M * n_per_mode), mode m = ii mod M
and frame = ii mod (M * n_per_mode); all observations of a condition are identical.
Coordinates are normalised units, called metres here; ``dt_s`` = 1 makes velocities per-step
displacements, as the reference's.

Evaluation (``evaluate_toy``, notes section 5): per condition, S_r = the first |S_r| = 20 real
futures of the condition (frames 0..19: the reference's ``real_samples[:20]``, modes split 7/7/6)
and S_g = |S_g| = 20 samples of G for the condition's observation; the 1-NN leave-one-out
accuracy and the EMD (POT, ground metric = mean Euclidean distance over the predicted points, the
reference's) per condition and their means over conditions (crowdkit.metrics). Evaluation noise
comes from a fixed seed, so the curves over iterations compare like with like.

GAN variants (``variant_config``): one architecture, the D4.3 generator and discriminator without
attention pooling ("the prediction architecture is the one we proposed without the
attention-pooling"), toy-sized; only the training objective changes:

================  ===============================================================
vanilla_gan       adversarial loss only (the code c is fed to G but not rewarded)
l2_gan            + 0.5 * MSE(y_hat, y)   (reference ``loss_l2_w``)
sgan_v20          + variety loss, V = 20 samples each with its own noise
unrolled_10       vanilla + 10 unrolled D steps
info_unrolled_5   + info term (0.5) + 5 unrolled D steps
unrolled_10_l2    10 unrolled steps + 0.5 * L2
infogan           + info term 0.5 * MSE(Q(x, y_hat), c)  (ours, Social Ways)
================  ===============================================================

Choices (D4.3 is the default where it and the reference code differ):

- base ``"d43"``: BCE, z ~ N(0, 1) and a separate code c ~ U(-1, 1), LeakyReLU 0.1;
  ``base="reference"`` gives ``SocialWaysConfig.reference()`` (least squares on soft
  labels, c = z[:, :2] uniform, slope 0.2). Sizes are the toy's (``TOY_SIZES``, a quarter of the
  D4.3 widths) in both, so that seven variants times several seeds train in minutes on a CPU.
- training (``TOY_TRAINING``, a documented deviation from D4.3's lr G 1e-3 / D 1e-4 and
  momentum 0.9, made for a budget of ~1000 iterations instead of the reference's 1e5 epochs):
  lr G = lr D = 1e-3, Adam betas (0.5, 0.999); with D4.3's values neither Vanilla-GAN nor InfoGAN
  moved towards the data within 1000 iterations (D stayed at chance while G drifted). The network
  sees coordinates x ``TOY_SCALE`` = 4 (the reference's radii 4, 3, 2, 1 before its /4): with
  radii <= 1, D trained alone against a fixed G still had a BCE of 0.30 after 300 steps, at
  scale 4 one of 0.0005 (measured).
  Samples and metrics are always in the toy's (normalised) units.
- S-GAN-V20 uses a correct variety loss; the reference's (one noise for all 20 samples) is not
  reproduced (notes section 8).
- one iteration = one generator update on a batch of ``batch_size`` samples (default: the whole
  set of 216, the reference's "keep it for toy dataset" one batch); unrolling as in
  ``crowdkit.prediction.train`` (D and its Adam state reset after the unrolled steps).
- EMD on the plain cost matrix d(real_i, fake_j); the reference's symmetrised matrix is a bug
  (crowdkit.metrics).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from crowdkit.errors import InputError
from crowdkit.metrics import by_condition, emd, nn_two_sample_accuracy
from crowdkit.prediction.windows import WindowSet, windows_from_arrays

NOISE_KINDS = ("uniform", "normal")
TOY_VARIANTS = ("vanilla_gan", "l2_gan", "sgan_v20", "unrolled_10", "info_unrolled_5",
                "unrolled_10_l2", "infogan")
VARIANT_LABELS = {
    "vanilla_gan": "Vanilla-GAN", "l2_gan": "L2-GAN", "sgan_v20": "S-GAN-V20",
    "unrolled_10": "Unrolled-10", "info_unrolled_5": "Info+Unrolled-5",
    "unrolled_10_l2": "Unrolled-10+L2", "infogan": "InfoGAN (ours)",
}
# The objective of each variant, as SocialWaysConfig fields (everything else is shared).
_OBJECTIVES: dict[str, dict] = {
    "vanilla_gan": dict(info_weight=0.0, l2_weight=0.0, variety_k=0, unroll_steps=0),
    "l2_gan": dict(info_weight=0.0, l2_weight=0.5, variety_k=0, unroll_steps=0),
    "sgan_v20": dict(info_weight=0.0, l2_weight=0.0, variety_k=20, variety_weight=1.0, unroll_steps=0),
    "unrolled_10": dict(info_weight=0.0, l2_weight=0.0, variety_k=0, unroll_steps=10),
    "info_unrolled_5": dict(info_weight=0.5, l2_weight=0.0, variety_k=0, unroll_steps=5),
    "unrolled_10_l2": dict(info_weight=0.0, l2_weight=0.5, variety_k=0, unroll_steps=10),
    "infogan": dict(info_weight=0.5, l2_weight=0.0, variety_k=0, unroll_steps=0),
}
# A quarter of the D4.3 widths (128 -> 32; z 62 + c 2 -> z 14 + c 2), no attention pooling.
TOY_SIZES = dict(embed_size=32, encoder_size=32, decoder_size=32, decoder_fc=(16, 8), noise_size=14,
                 code_size=2, disc_size=32, disc_fc=16, feature_hidden=8, pool_size=16, use_social=False,
                 batch_size=216)
# The toy budget (about 1000 iterations, not the reference's 1e5): D4.3's lr_D = 1e-4 and Adam
# beta1 = 0.9 leave D at chance (loss 2 ln 2) for ~1000 iterations while G drifts (measured).
TOY_TRAINING = dict(lr_g=1e-3, lr_d=1e-3, betas=(0.5, 0.999))
BASES = ("d43", "reference")
# Training coordinates = toy coordinates x 4: the reference's radii before its /4 normalisation.
TOY_SCALE = 4.0


# --------------------------------------------------------------------------- the toy set

@dataclass(frozen=True)
class ToyParams:
    """Geometry and noise of the toy set (reference ``create_toy.py`` defaults; angles in deg).

    ``radii`` are the n_obs observed then the predicted points' distances to the centre;
    ``noise_deg`` the half-width (uniform) or sigma (normal) of the angular noise added at each
    predicted point (one per predicted point, accumulated along the track).
    """

    n_conditions: int = 6
    n_modes: int = 3
    n_per_mode: int = 12
    n_obs: int = 2
    radii: tuple[float, ...] = (1.0, 0.75, 0.5, 0.25)
    turn_deg: float = 16.0
    noise: str = "uniform"
    noise_deg: tuple[float, ...] = (2.0, 3.0)
    start_angle_deg: float = 0.0
    dt_s: float = 1.0
    seed: int = 30

    def __post_init__(self) -> None:
        object.__setattr__(self, "radii", tuple(float(r) for r in self.radii))
        object.__setattr__(self, "noise_deg", tuple(float(w) for w in self.noise_deg))
        checks = {
            "n_conditions": self.n_conditions >= 1, "n_modes": self.n_modes >= 1,
            "n_per_mode": self.n_per_mode >= 1, "n_obs": 2 <= self.n_obs < len(self.radii),
            "radii": all(r >= 0 for r in self.radii), "noise": self.noise in NOISE_KINDS,
            "noise_deg": len(self.noise_deg) == len(self.radii) - self.n_obs
            and all(w >= 0 for w in self.noise_deg),
            "dt_s": self.dt_s > 0,
        }
        for key, ok in checks.items():
            if not ok:
                raise InputError(f"invalid value {getattr(self, key)!r}", argument=key)

    @property
    def n_pred(self) -> int:
        return len(self.radii) - self.n_obs

    @property
    def n_samples(self) -> int:
        return self.n_conditions * self.n_modes * self.n_per_mode


@dataclass(frozen=True, eq=False)
class ToySet:
    """Toy samples: obs (N, n_obs, 2), fut (N, n_pred, 2), condition, mode and frame (N,)."""

    obs: np.ndarray
    fut: np.ndarray
    condition: np.ndarray
    mode: np.ndarray
    frame: np.ndarray
    params: ToyParams

    def __len__(self) -> int:
        return int(self.obs.shape[0])

    def windows(self) -> WindowSet:
        """All samples as a WindowSet, each agent alone (the toy has no interactions)."""
        return windows_from_arrays(self.obs, self.fut, dt_s=self.params.dt_s, scene="toy")

    def condition_obs(self) -> np.ndarray:
        """(C, n_obs, 2): the observation x_{-tau:0} of each condition."""
        first = np.array([np.flatnonzero(self.condition == c)[0] for c in range(self.params.n_conditions)])
        return self.obs[first]

    def real_set(self, *, n_per_condition: int = 20) -> tuple[np.ndarray, np.ndarray]:
        """S_r: the first ``n_per_condition`` futures of each condition (frame order), and labels."""
        per = self.params.n_modes * self.params.n_per_mode
        if not 1 <= n_per_condition <= per:
            raise InputError(f"n_per_condition={n_per_condition} must be in [1, {per}] "
                             f"(samples per condition of this toy set)")
        keep = self.frame < n_per_condition
        return self.fut[keep], self.condition[keep]

    def to_arrays(self) -> dict[str, np.ndarray]:
        return {"obs": self.obs, "fut": self.fut, "condition": self.condition, "mode": self.mode,
                "frame": self.frame}


def _polar(r: np.ndarray, angle_rad: np.ndarray) -> np.ndarray:
    return np.stack([r * np.cos(angle_rad), r * np.sin(angle_rad)], axis=-1)


def generate_toy(*, params: ToyParams = ToyParams()) -> ToySet:
    """The Figure 9 toy set of ``params``, reproducible by ``params.seed`` (see module docstring)."""
    p = params
    ii = np.arange(p.n_samples)
    per = p.n_modes * p.n_per_mode
    condition = ii // per
    mode = ii % p.n_modes
    frame = ii % per
    base = np.deg2rad(p.start_angle_deg + condition * 360.0 / p.n_conditions)  # (N,)
    radii = np.asarray(p.radii)
    obs = _polar(radii[None, : p.n_obs], np.broadcast_to(base[:, None], (p.n_samples, p.n_obs)))
    rng = np.random.default_rng(p.seed)
    w = np.asarray(p.noise_deg)
    if p.noise == "uniform":
        e = rng.uniform(-1.0, 1.0, size=(p.n_samples, p.n_pred)) * w
    else:
        e = rng.normal(0.0, 1.0, size=(p.n_samples, p.n_pred)) * w
    turn = (mode - (p.n_modes - 1) / 2.0) * p.turn_deg  # (-16, 0, 16) deg for M = 3
    ang = base[:, None] + np.deg2rad(turn[:, None] + np.cumsum(e, axis=1))
    fut = _polar(radii[None, p.n_obs:], ang)
    return ToySet(obs=obs, fut=fut, condition=condition.astype(np.int64), mode=mode.astype(np.int64),
                  frame=frame.astype(np.int64), params=p)


def toy_params_from_dict(d: Mapping) -> ToyParams:
    """ToyParams from a plain mapping (config), refusing unknown keys."""
    known = set(ToyParams.__dataclass_fields__)
    unknown = set(d) - known
    if unknown:
        raise InputError(f"unknown keys {sorted(unknown)}; known: {sorted(known)}", argument=sorted(unknown)[0])
    return ToyParams(**dict(d))


# --------------------------------------------------------------------------- variants

def variant_config(name: str, *, base: str = "d43", n_obs: int = 2, n_pred: int = 2, dt_s: float = 1.0,
                   **overrides):
    """The SocialWaysConfig of GAN variant ``name`` (``TOY_VARIANTS``), toy-sized.

    ``base``: "d43" (D4.3 losses and noise) or "reference" (the reference code's); ``overrides``
    change shared fields (sizes, learning rates); they may not change the variant's objective.
    """
    from crowdkit.prediction.socialways import SocialWaysConfig

    if name not in _OBJECTIVES:
        raise InputError(f"unknown toy variant {name!r}; known: {list(TOY_VARIANTS)}", argument="name")
    if base not in BASES:
        raise InputError(f"base {base!r} is not one of {BASES}", argument="base")
    objective = _OBJECTIVES[name]
    clash = sorted(set(overrides) & set(objective))
    if clash:
        raise InputError(f"{clash} define the variants and cannot be overridden", argument=clash[0])
    fields = {**TOY_SIZES, **TOY_TRAINING, "n_obs": n_obs, "n_pred": n_pred, "dt_s": dt_s, **overrides, **objective}
    unknown = sorted(set(overrides) - set(SocialWaysConfig.__dataclass_fields__))
    if unknown:
        raise InputError(f"unknown SocialWaysConfig fields {unknown}", argument=unknown[0])
    if base == "reference":
        return SocialWaysConfig.reference(**fields)
    return SocialWaysConfig(**fields)


# --------------------------------------------------------------------------- evaluation

@dataclass(frozen=True)
class ToyEval:
    """1-NN accuracies (fractions; 0.5 ideal) and EMD (m) at one iteration, per condition and mean."""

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


def score_samples(*, fake: np.ndarray, real: np.ndarray, real_condition: np.ndarray, iteration: int = 0,
                  metric: str = "euclidean") -> ToyEval:
    """Score fake samples (C, |S_g|, n_pred, 2), row c for condition c, against S_r (with labels)."""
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


def sample_conditions(model, toy: ToySet, *, k: int = 20, seed: int = 0, scale: float = 1.0) -> np.ndarray:
    """|S_g| = k samples of G for each condition's observation: (C, k, n_pred, 2), in toy units.

    ``scale``: the factor by which the model's training coordinates exceed the toy's.
    """
    from crowdkit.prediction.train import predict

    obs = toy.condition_obs() * scale
    ws = windows_from_arrays(obs, np.zeros((len(obs), toy.params.n_pred, 2)), dt_s=toy.params.dt_s, scene="toy")
    return np.swapaxes(predict(model, ws, k=k, seed=seed), 0, 1) / scale


def evaluate_toy(model, toy: ToySet, *, real: tuple[np.ndarray, np.ndarray] | None = None, n_real: int = 20,
                 n_fake: int = 20, seed: int = 0, iteration: int = 0, metric: str = "euclidean",
                 scale: float = 1.0) -> tuple[ToyEval, np.ndarray]:
    """(scores, samples (C, n_fake, n_pred, 2)) of ``model``; S_r is ``real`` or ``toy.real_set``."""
    real_fut, real_cond = real if real is not None else toy.real_set(n_per_condition=n_real)
    fake = sample_conditions(model, toy, k=n_fake, seed=seed, scale=scale)
    return score_samples(fake=fake, real=real_fut, real_condition=real_cond, iteration=iteration,
                         metric=metric), fake


# --------------------------------------------------------------------------- training

@dataclass(frozen=True, eq=False)
class ToyRun:
    """A trained model, its evaluations over training and the samples of each evaluation."""

    model: object
    evals: list[ToyEval]
    samples: dict[int, np.ndarray] = field(default_factory=dict)
    losses: list[dict] = field(default_factory=list)
    seconds: float = 0.0


def eval_iterations(iterations: int, eval_every: int) -> list[int]:
    """0 (the initialisation), every ``eval_every`` iterations and the last iteration."""
    if iterations < 1 or eval_every < 1:
        raise InputError(f"iterations={iterations} and eval_every={eval_every} must be >= 1")
    its = list(range(0, iterations + 1, eval_every))
    return its if its[-1] == iterations else [*its, iterations]


def snapshot_iterations(iterations: int, eval_every: int, *, n: int = 4) -> list[int]:
    """``n`` evaluation iterations evenly spread over training (the last included, 0 excluded),
    for Figure 12."""
    its = eval_iterations(iterations, eval_every)[1:]
    if n < 1:
        raise InputError(f"n={n} snapshots must be >= 1")
    pick = np.unique(np.round(np.linspace(len(its) - 1, 0, min(n, len(its)))[::-1]).astype(int))
    return [its[i] for i in pick]


def train_toy(model_cfg, toy: ToySet, *, iterations: int, eval_every: int, seed: int = 0,
              real: tuple[np.ndarray, np.ndarray] | None = None, n_real: int = 20, n_fake: int = 20,
              eval_seed: int = 12345, metric: str = "euclidean", scale: float = TOY_SCALE,
              device: str = "cpu", on_eval: Callable[[ToyEval], None] | None = None) -> ToyRun:
    """Train ``model_cfg`` on the toy set for ``iterations`` generator updates, seeded by ``seed``.

    At iteration 0 and every ``eval_every`` iterations, |S_g| = ``n_fake`` samples per condition
    (fixed ``eval_seed`` noise) are scored against S_r (``real``, default the first ``n_real``
    of each condition); ``on_eval`` sees each result. The network sees positions times ``scale``
    (samples are scaled back: samples and metrics are in toy units). The step is the one of
    ``crowdkit.prediction.train`` (1 + unroll D updates, one G update); unlike ``train`` this
    loop keeps no checkpoints (a run takes seconds) and scores mid-training.
    """
    import torch

    from crowdkit.prediction.socialways import SocialWays
    from crowdkit.prediction.train import FrameTensors, batch_indices, make_optimizers, resolve_device, train_step

    if not (math.isfinite(scale) and scale > 0):
        raise InputError(f"scale={scale} must be a positive number")
    ws = windows_from_arrays(toy.obs * scale, toy.fut * scale, dt_s=toy.params.dt_s, scene="toy")
    if model_cfg.n_obs != toy.params.n_obs or model_cfg.n_pred != toy.params.n_pred:
        raise InputError(f"model expects {model_cfg.n_obs}+{model_cfg.n_pred} steps, the toy set has "
                         f"{toy.params.n_obs}+{toy.params.n_pred}")
    if abs(model_cfg.dt_s - toy.params.dt_s) > 1e-12:
        raise InputError(f"model dt_s={model_cfg.dt_s} differs from the toy set's {toy.params.dt_s}")
    real = real if real is not None else toy.real_set(n_per_condition=n_real)
    checkpoints = set(eval_iterations(iterations, eval_every))
    dev = resolve_device(device)
    t0 = time.perf_counter()
    torch.manual_seed(seed)  # weight initialisation, as train()
    model = SocialWays(model_cfg).to(dev)
    opt_g, opt_d = make_optimizers(model)
    gen = torch.Generator().manual_seed(int(seed))
    evals, samples, losses = [], {}, []

    def evaluate(step: int) -> None:
        ev, fake = evaluate_toy(model, toy, real=real, n_fake=n_fake, seed=eval_seed, iteration=step,
                                metric=metric, scale=scale)
        evals.append(ev)
        samples[step] = fake
        if on_eval is not None:
            on_eval(ev)

    frames = FrameTensors(ws, dev)
    step, epoch = 0, 0
    evaluate(0)
    model.train()
    while step < iterations:
        for idx in batch_indices(ws, batch_size=model_cfg.batch_size, rng=np.random.default_rng([seed, epoch])):
            obs, fut, nbr, _ = frames.batch(idx)
            logs = train_step(model, opt_g, opt_d, obs, fut, nbr, gen)
            step += 1
            if not all(math.isfinite(v) for v in logs.values()):
                raise InputError(f"non-finite loss at iteration {step}: {logs}")
            if step in checkpoints:
                losses.append({"iteration": step, **logs})
                evaluate(step)
                model.train()
            if step >= iterations:
                break
        epoch += 1
    model.eval()
    return ToyRun(model=model, evals=evals, samples=samples, losses=losses, seconds=time.perf_counter() - t0)


# --------------------------------------------------------------------------- figures

def _new_figure(figsize_in):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize_in)
    FigureCanvasAgg(fig)
    return fig


def _draw_toy(ax, toy: ToySet, *, futures: bool = True, lw: float = 0.8) -> None:
    obs = toy.condition_obs()
    for o in obs:
        ax.plot(o[:, 0], o[:, 1], "-", color="tab:blue", lw=1.5)
    ax.scatter(obs[:, 0, 0], obs[:, 0, 1], s=25, color="tab:blue", zorder=3)
    if futures:
        for o, f in zip(toy.obs, toy.fut):
            track = np.concatenate([o[-1:], f])
            ax.plot(track[:, 0], track[:, 1], "-", color="tab:red", lw=lw, alpha=0.5)
        ax.scatter(toy.fut[:, -1, 0], toy.fut[:, -1, 1], s=6, color="tab:green", zorder=3)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def plot_toy(toy: ToySet, *, figsize_in: tuple[float, float] = (5.0, 5.0)):
    """Figure 9: observed parts (blue, starts as dots), predicted parts (red), endpoints (green)."""
    fig = _new_figure(figsize_in)
    ax = fig.add_subplot(1, 1, 1)
    _draw_toy(ax, toy)
    p = toy.params
    ax.set_title(f"toy set: {p.n_conditions} conditions x {p.n_modes} modes, N = {len(toy)}")
    fig.tight_layout()
    return fig


def plot_toy_samples(toy: ToySet, samples: Mapping[str, Mapping[int, np.ndarray]], *,
                     panel_in: float = 1.9):
    """Figure 12: rows = variants, columns = iterations; generated samples (C, K, n_pred, 2) in
    magenta over the observed conditions (blue) and the real endpoints (green)."""
    variants = list(samples)
    if not variants:
        raise InputError("no samples to plot")
    its = sorted({it for v in variants for it in samples[v]})
    fig = _new_figure((panel_in * len(its) + 1.2, panel_in * len(variants)))
    for r, v in enumerate(variants):
        for c, it in enumerate(its):
            ax = fig.add_subplot(len(variants), len(its), r * len(its) + c + 1)
            _draw_toy(ax, toy, futures=False)
            ax.scatter(toy.fut[:, -1, 0], toy.fut[:, -1, 1], s=3, color="tab:green", zorder=2)
            if it in samples[v]:
                s = np.asarray(samples[v][it])
                last = toy.condition_obs()[:, -1][:, None, None]  # (C, 1, 1, 2)
                tracks = np.concatenate([np.broadcast_to(last, (*s.shape[:2], 1, 2)), s], axis=2)
                for tr in tracks.reshape(-1, tracks.shape[2], 2):
                    ax.plot(tr[:, 0], tr[:, 1], "-", color="magenta", lw=0.4, alpha=0.5)
                ax.scatter(s[:, :, -1, 0].ravel(), s[:, :, -1, 1].ravel(), s=2, color="magenta", zorder=4)
            if r == 0:
                ax.set_title(f"iteration {it}", fontsize="small")
            if c == 0:
                ax.set_ylabel(VARIANT_LABELS.get(v, v), fontsize="small")
            ax.set_xlim(-1.1, 1.1)
            ax.set_ylim(-1.1, 1.1)
    fig.tight_layout()
    return fig


def plot_toy_curves(curves, *, spread: str = "minmax", figsize_in: tuple[float, float] = (7.5, 7.0)):
    """Figure 13: 1-NN accuracy (%, 50 ideal) and EMD (m) over iterations, per variant.

    ``curves``: a DataFrame with columns variant, seed, iteration, nn_acc (fraction), emd. The
    line is the mean over seeds, the band its ``spread``: "minmax" or "std" (+- 1 sd).
    """
    if spread not in ("minmax", "std"):
        raise InputError(f"spread={spread!r} is not 'minmax' or 'std'")
    missing = {"variant", "seed", "iteration", "nn_acc", "emd"} - set(curves.columns)
    if missing:
        raise InputError(f"curves lack columns {sorted(missing)}")
    fig = _new_figure(figsize_in)
    axes = [fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2)]
    for v, g in curves.groupby("variant", sort=False):
        for ax, col, scale in ((axes[0], "nn_acc", 100.0), (axes[1], "emd", 1.0)):
            st = g.groupby("iteration")[col].agg(["mean", "min", "max", "std"]).sort_index()
            x = st.index.to_numpy()
            (line,) = ax.plot(x, st["mean"] * scale, "-", lw=1.4, label=VARIANT_LABELS.get(v, v))
            if spread == "minmax":
                lo, hi = st["min"], st["max"]
            else:
                sd = st["std"].fillna(0.0)
                lo, hi = st["mean"] - sd, st["mean"] + sd
            ax.fill_between(x, lo * scale, hi * scale, color=line.get_color(), alpha=0.15, lw=0)
    axes[0].axhline(50.0, color="k", lw=0.8, ls=":")
    axes[0].set_ylabel("1-NN accuracy (%)")
    axes[1].set_ylabel("EMD (m, mean Euclidean ground metric)")
    axes[1].set_xlabel("iteration")
    axes[0].legend(fontsize="x-small", ncol=2)
    n_seeds = curves.groupby("variant")["seed"].nunique().max()
    axes[0].set_title(f"mean over {n_seeds} seed(s), band: {'min-max' if spread == 'minmax' else '1 sd'}",
                      fontsize="small")
    fig.tight_layout()
    return fig


def summary_table(curves):
    """Final 1-NN and EMD per variant: mean and sd over seeds of each seed's last evaluation."""
    last = curves.loc[curves.groupby(["variant", "seed"])["iteration"].idxmax()]
    agg = last.groupby("variant", sort=False).agg(
        nn_acc_mean=("nn_acc", "mean"), nn_acc_std=("nn_acc", "std"), emd_mean=("emd", "mean"),
        emd_std=("emd", "std"), seeds=("seed", "nunique"), iteration=("iteration", "max"))
    return agg.reset_index()


__all__ = [
    "NOISE_KINDS", "TOY_VARIANTS", "VARIANT_LABELS", "TOY_SIZES", "BASES", "ToyParams", "ToySet",
    "generate_toy", "toy_params_from_dict", "variant_config", "ToyEval", "score_samples",
    "sample_conditions", "evaluate_toy", "ToyRun", "eval_iterations", "snapshot_iterations", "train_toy", "plot_toy",
    "plot_toy_samples", "plot_toy_curves", "summary_table",
]
