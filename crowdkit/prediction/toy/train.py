"""The toy study's GAN variants and their training loop (D4.3 2.1.4.4, Figures 12 and 13).

One architecture (the D4.3 generator and discriminator without attention pooling, toy-sized:
``TOY_SIZES``) and seven objectives (``TOY_VARIANTS``, as SocialWaysConfig fields); ``train_toy``
runs the step of ``crowdkit.prediction.train`` (1 + unroll D updates, one G update) on the whole
toy set and scores |S_g| samples against S_r every ``eval_every`` iterations. Why the toy uses its
own learning rates and a coordinate scale of 4: docs/prediction.md.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from crowdkit.errors import InputError
from crowdkit.prediction.toy.data import ToySet
from crowdkit.prediction.toy.evaluation import ToyEval, evaluate_toy
from crowdkit.prediction.windows import windows_from_arrays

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
    "sgan_v20": dict(info_weight=0.0, l2_weight=0.0, variety_k=20, variety_weight=1.0,
                     unroll_steps=0),
    "unrolled_10": dict(info_weight=0.0, l2_weight=0.0, variety_k=0, unroll_steps=10),
    "info_unrolled_5": dict(info_weight=0.5, l2_weight=0.0, variety_k=0, unroll_steps=5),
    "unrolled_10_l2": dict(info_weight=0.0, l2_weight=0.5, variety_k=0, unroll_steps=10),
    "infogan": dict(info_weight=0.5, l2_weight=0.0, variety_k=0, unroll_steps=0),
}
# A quarter of the D4.3 widths (128 -> 32; z 62 + c 2 -> z 14 + c 2), no attention pooling.
TOY_SIZES = dict(embed_size=32, encoder_size=32, decoder_size=32, decoder_fc=(16, 8), noise_size=14,
                 code_size=2, disc_size=32, disc_fc=16, feature_hidden=8, pool_size=16,
                 use_social=False, batch_size=216)
# The toy budget (about 1000 iterations, not the reference's 1e5): D4.3's lr_D = 1e-4 and Adam
# beta1 = 0.9 leave D at chance (loss 2 ln 2) for ~1000 iterations while G drifts (measured).
TOY_TRAINING = dict(lr_g=1e-3, lr_d=1e-3, betas=(0.5, 0.999))
BASES = ("d43", "reference")
# Training coordinates = toy coordinates x 4: the reference's radii before its /4 normalisation.
TOY_SCALE = 4.0


def variant_config(name: str, *, base: str = "d43", n_obs: int = 2, n_pred: int = 2,
                   dt_s: float = 1.0, **overrides):
    """The SocialWaysConfig of GAN variant ``name`` (``TOY_VARIANTS``), toy-sized.

    ``base``: "d43" (D4.3 losses and noise) or "reference" (the reference code's); ``overrides``
    change shared fields (sizes, learning rates); they may not change the variant's objective.
    """
    from crowdkit.prediction.socialways import SocialWaysConfig

    if name not in _OBJECTIVES:
        raise InputError(f"unknown toy variant {name!r}; known: {list(TOY_VARIANTS)}",
                         argument="name")
    if base not in BASES:
        raise InputError(f"base {base!r} is not one of {BASES}", argument="base")
    objective = _OBJECTIVES[name]
    clash = sorted(set(overrides) & set(objective))
    if clash:
        raise InputError(f"{clash} define the variants and cannot be overridden", argument=clash[0])
    fields = {**TOY_SIZES, **TOY_TRAINING, "n_obs": n_obs, "n_pred": n_pred, "dt_s": dt_s,
              **overrides, **objective}
    unknown = sorted(set(overrides) - set(SocialWaysConfig.__dataclass_fields__))
    if unknown:
        raise InputError(f"unknown SocialWaysConfig fields {unknown}", argument=unknown[0])
    if base == "reference":
        return SocialWaysConfig.reference(**fields)
    return SocialWaysConfig(**fields)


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
    from crowdkit.prediction.train import FrameTensors, make_optimizers, resolve_device, train_step
    from crowdkit.prediction.windows import batch_indices

    if not (math.isfinite(scale) and scale > 0):
        raise InputError(f"scale={scale} must be a positive number")
    ws = windows_from_arrays(toy.obs * scale, toy.fut * scale, dt_s=toy.params.dt_s, scene="toy")
    if model_cfg.n_obs != toy.params.n_obs or model_cfg.n_pred != toy.params.n_pred:
        raise InputError(f"model expects {model_cfg.n_obs}+{model_cfg.n_pred} steps, the toy set "
                         f"has {toy.params.n_obs}+{toy.params.n_pred}")
    if abs(model_cfg.dt_s - toy.params.dt_s) > 1e-12:
        raise InputError(f"model dt_s={model_cfg.dt_s} differs from the toy set's "
                         f"{toy.params.dt_s}")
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
        ev, fake = evaluate_toy(model, toy, real=real, n_fake=n_fake, seed=eval_seed,
                                iteration=step, metric=metric, scale=scale)
        evals.append(ev)
        samples[step] = fake
        if on_eval is not None:
            on_eval(ev)

    frames = FrameTensors(ws, dev)
    step, epoch = 0, 0
    evaluate(0)
    model.train()
    while step < iterations:
        for idx in batch_indices(ws, batch_size=model_cfg.batch_size,
                                 rng=np.random.default_rng([seed, epoch])):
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
    return ToyRun(model=model, evals=evals, samples=samples, losses=losses,
                  seconds=time.perf_counter() - t0)
