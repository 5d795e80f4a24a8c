"""Social Ways: a GAN trajectory predictor, social attention, InfoGAN code (D4.3 2.1.2-2.1.3).

Generator (D4.3 sizes, ``SocialWaysConfig()``): states [x, y, vx, vy] of the observed steps,
relative to the last observed position (m; backward-difference velocities, m/s), optionally in the
agent's heading frame (``frame="heading"``); mu: FC 4 -> 128 and LSTM-E (128) over the n_obs states;
social features delta_ij = [distance, bearing, DCA] to each neighbour j of the window, attention
pooling s_i = sum_j softmax_j(f(delta_ij) . W h_j / sqrt(64)) W h_j (64-d); noise z (62) and code c
(2); LSTM-D (128) over [h_t, s, z, c] (256-d, as D4.3 counts) and FC 64 -> 32 -> 2 giving dp,
p_{t+1} = p_t + dp, the new state fed back through the same mu and LSTM-E. ``residual`` adds the
last observed displacement to dp (constant velocity plus a learned residual); ``anchors`` (K_a per
speed bin, ``set_anchors``) adds anchor a's increment too and feeds the anchor to LSTM-D, with
sampling probabilities over anchors from [h, s] or (``anchor_head="history"``) from the agent's
own observed positions (with ``anchor_neighbours`` also its nearest neighbours' relative state),
and K samples on K anchors allocated by quantiles of those probabilities
or (``anchor_select="cover"``) chosen to cover them (MultiPath-style learned residuals on anchors;
the residual head starts at zero, i.e. as the anchors baseline); ``slow_residual=False`` samples
the agents of the slowest speed bin as their anchors alone, ``anchors_alone=True`` every agent
(the ablation of the learned residual).

Discriminator: LSTM-OE and LSTM-PE (128) over the observed and future states, FC 64 layers, a
real/fake logit and a code head Q (2); LeakyReLU(0.1). Losses: BCE (or least squares); InfoGAN
``info_weight * MSE(Q(x, y_hat), c)``; optional L2, variety (``min_k mean_t ||y_hat_k - y||^2``,
K samples each with its own noise; with anchors, on the anchors allocated as at test time) and
anchor terms (``anchor_loss``).

Where D4.3 and the reference code (``crowdbotp/socialways``) differ, D4.3 is the default and
``SocialWaysConfig.reference()`` the code's values; the list, the parts not reproduced and the
computation shortcuts (same function): docs/prediction.md.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace

import torch
from torch import nn

from crowdkit.errors import InputError

ADVERSARIAL_LOSSES = ("bce", "lsgan")
NOISE_KINDS = ("normal", "uniform01")
BEARINGS = ("angle", "cos_reference")
FRAMES = ("world", "heading")
ANCHOR_SELECTS = ("quantile", "cover")
ANCHOR_HEADS = ("encoder", "history")
ANCHOR_MIX_TO = ("uniform", "prior")
HISTORY_HEAD = (256, 256)  # hidden widths of the "history" anchor head
NEIGHBOUR_FEATURES = 5  # per neighbour of the "history" head: dp (2), dv (2), present (1)
_EPS = 1e-6


@dataclass(frozen=True)
class SocialWaysConfig:
    """Architecture and training hyper-parameters of Social Ways (see the module docstring)."""

    n_obs: int = 8
    n_pred: int = 12
    dt_s: float = 0.4
    embed_size: int = 128
    encoder_size: int = 128
    decoder_size: int = 128
    decoder_fc: tuple[int, ...] = (64, 32)
    feature_hidden: int = 32
    pool_size: int = 64
    noise_size: int = 62
    code_size: int = 2
    code_from_noise: bool = False
    noise: str = "normal"
    disc_size: int = 128
    disc_fc: int = 64
    leaky_slope: float = 0.1
    use_social: bool = True
    frame: str = "world"
    residual: bool = False
    bearing: str = "angle"
    dca_future_only: bool = True
    adversarial_loss: str = "bce"
    soft_labels: bool = False
    info_weight: float = 0.5
    l2_weight: float = 0.0
    variety_k: int = 0
    variety_weight: float = 1.0
    anchors: int = 0
    anchor_bins: int = 6
    anchor_weight: float = 1.0
    anchor_mix: float = 0.0
    anchor_mix_to: str = "uniform"
    slow_anchor_mix: float | None = None
    slow_residual: bool = True
    anchors_alone: bool = False
    anchor_select: str = "quantile"
    anchor_head: str = "encoder"
    anchor_neighbours: int = 0
    anchor_prefit_epochs: int = 0
    unroll_steps: int = 0
    batch_size: int = 64
    lr_g: float = 1e-3
    lr_d: float = 1e-4
    betas: tuple[float, float] = (0.9, 0.999)

    def __post_init__(self) -> None:
        checks = {
            "adversarial_loss": self.adversarial_loss in ADVERSARIAL_LOSSES,
            "noise": self.noise in NOISE_KINDS,
            "bearing": self.bearing in BEARINGS, "frame": self.frame in FRAMES,
            "n_obs": self.n_obs >= 2, "n_pred": self.n_pred >= 1, "dt_s": self.dt_s > 0,
            "code_size": self.code_size >= 0 and (not self.code_from_noise
                                                  or self.code_size <= self.noise_size),
            "variety_k": self.variety_k == 0 or self.variety_k >= 2,
            "unroll_steps": self.unroll_steps >= 0, "batch_size": self.batch_size >= 1,
            "info_weight": self.info_weight >= 0 and (self.info_weight == 0 or self.code_size > 0),
            "anchors": self.anchors >= 0 and (self.anchors == 0
                                              or (self.frame == "heading" and self.residual)),
            "anchor_bins": self.anchor_bins >= 1, "anchor_weight": self.anchor_weight >= 0,
            "anchor_mix": 0.0 <= self.anchor_mix <= 1.0,
            "anchor_mix_to": self.anchor_mix_to in ANCHOR_MIX_TO,
            "slow_anchor_mix": self.slow_anchor_mix is None or 0.0 <= self.slow_anchor_mix <= 1.0,
            "slow_residual": self.slow_residual or self.anchors > 0,
            "anchors_alone": not self.anchors_alone or self.anchors > 0,
            "anchor_select": self.anchor_select in ANCHOR_SELECTS,
            "anchor_head": self.anchor_head in ANCHOR_HEADS,
            "anchor_neighbours": self.anchor_neighbours >= 0 and (
                self.anchor_neighbours == 0 or self.anchor_head == "history"),
            "anchor_prefit_epochs": self.anchor_prefit_epochs >= 0 and (
                self.anchor_prefit_epochs == 0 or self.anchors > 0),
        }
        for key, ok in checks.items():
            if not ok:
                raise InputError(f"invalid value {getattr(self, key)!r}", argument=key)
        # Hydra/JSON give lists; keep the dataclass hashable and comparable.
        object.__setattr__(self, "decoder_fc", tuple(int(x) for x in self.decoder_fc))
        object.__setattr__(self, "betas", tuple(float(x) for x in self.betas))

    @classmethod
    def reference(cls, **overrides) -> SocialWaysConfig:
        """The ``crowdbotp/socialways`` HEAD values (least squares, sizes 64, no attention; its
        argparse defaults lr G 1e-4, lr D 1e-3, one unrolled D step)."""
        base = dict(
            embed_size=64, encoder_size=64, decoder_size=64, decoder_fc=(80, 40), noise_size=32,
            code_from_noise=True, noise="uniform01", disc_size=64, disc_fc=32, leaky_slope=0.2,
            use_social=False, bearing="cos_reference", dca_future_only=False,
            adversarial_loss="lsgan", soft_labels=True, info_weight=0.5, batch_size=256,
            lr_g=1e-4, lr_d=1e-3, unroll_steps=1,
        )
        base.update(overrides)
        return cls(**base)

    def to_dict(self) -> dict:
        """Plain types (tuples as lists), for checkpoints and logging."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict) -> SocialWaysConfig:
        known = {f.name for f in fields(cls)}
        unknown = set(d) - known
        if unknown:
            raise InputError(f"unknown keys {sorted(unknown)}", argument=sorted(unknown)[0])
        return cls(**d)

    def with_(self, **changes) -> SocialWaysConfig:
        return replace(self, **changes)


# --------------------------------------------------------------------------- features

def states_from_positions(pos: torch.Tensor, *, dt_s: float, prev: torch.Tensor
                          | None = None) -> torch.Tensor:
    """[x, y, vx, vy] of positions (N, T, 2) by backward differences.

    With ``prev`` (N, 2), the sample before the first, v_0 = (p_0 - prev) / dt; else v_0 := v_1.
    """
    v = torch.diff(pos, dim=1) / dt_s
    if prev is None:
        v0 = v[:, :1]
    else:
        v0 = ((pos[:, 0] - prev) / dt_s)[:, None]
    return torch.cat([pos, torch.cat([v0, v], dim=1)], dim=-1)


def social_features(p: torch.Tensor, v: torch.Tensor, nbr: torch.Tensor, *, bearing: str = "angle",
                    dca_future_only: bool = True) -> torch.Tensor:
    """delta_ij (N, M, 3) = [distance (m), bearing, DCA (m)] of agent i to each neighbour nbr[i, m].

    p, v (N, 2): positions and velocities; nbr (N, M) neighbour indices, -1 = padding (its
    features are 0). DCA: with dp = p_j - p_i and dv = v_j - v_i, t_ca = -(dp.dv)/(|dv|^2 + eps)
    (clamped at 0 when ``dca_future_only``) and DCA = |dp + t_ca dv|.
    ``bearing="angle"``: the signed angle (rad, in (-pi, pi]) from i's velocity to dp;
    ``"cos_reference"``: cos of the angle between v_i and p_i - p_j (the reference code).
    """
    valid = nbr >= 0
    j = nbr.clamp(min=0)
    dp = p[j] - p[:, None]
    dv = v[j] - v[:, None]
    dist = dp.norm(dim=-1)
    vi = v[:, None].expand_as(dp)
    if bearing == "angle":
        cross = vi[..., 0] * dp[..., 1] - vi[..., 1] * dp[..., 0]
        dot = (vi * dp).sum(-1)
        brg = torch.atan2(cross, dot)
    else:
        brg = (-dp * vi).sum(-1) / (dist * vi.norm(dim=-1) + _EPS)
    ttca = -(dp * dv).sum(-1) / ((dv * dv).sum(-1) + _EPS)
    if dca_future_only:
        ttca = ttca.clamp(min=0.0)
    dca = (dp + ttca[..., None] * dv).norm(dim=-1)
    feat = torch.stack([dist, brg, dca], dim=-1)
    return feat * valid[..., None]


def neighbour_features(obs: torch.Tensor, rot: torch.Tensor, nbr: torch.Tensor,
                       k: int) -> torch.Tensor:
    """(N, 5 k) the k nearest neighbours of each agent at its last observed step, nearest first:
    their position p_j - p_i and last displacement dp_j - dp_i (m, over one step) in the agent's
    frame ``rot`` (N, 2, 2), positions clamped at +-10 m, then 1; a missing neighbour is all 0.
    obs (N, n_obs, 2) world m; nbr (N, M) neighbour indices, -1 = padding."""
    n = obs.shape[0]
    out = obs.new_zeros(n, k, NEIGHBOUR_FEATURES)
    m = min(k, nbr.shape[1])
    if m:
        p, v = obs[:, -1], obs[:, -1] - obs[:, -2]
        valid = nbr >= 0
        j = nbr.clamp(min=0)
        dp, dv = (p[j] - p[:, None]) @ rot, (v[j] - v[:, None]) @ rot  # (N, M, 2)
        dist = dp.norm(dim=-1).masked_fill(~valid, torch.inf)
        order = torch.argsort(dist, dim=1, stable=True)[:, :m]
        ok = torch.gather(valid, 1, order)[..., None].to(obs.dtype)
        idx = order[..., None].expand(-1, -1, 2)
        out[:, :m] = torch.cat([torch.gather(dp, 1, idx).clamp(-10.0, 10.0) * ok,
                                torch.gather(dv, 1, idx) * ok, ok], -1)
    return out.flatten(1)


def _mlp(sizes: list[int], slope: float, *, last_act: bool) -> nn.Sequential:
    layers: list[nn.Module] = []
    for k, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
        layers.append(nn.Linear(a, b))
        if k < len(sizes) - 2 or last_act:
            layers.append(nn.LeakyReLU(slope))
    return nn.Sequential(*layers)


class AttentionPooling(nn.Module):
    """s_i = sum_j softmax_j(f(delta_ij) . W h_j / sqrt(d)) W h_j over real neighbours j."""

    def __init__(self, cfg: SocialWaysConfig):
        super().__init__()
        self.cfg = cfg
        self.feature_mlp = _mlp([3, cfg.feature_hidden, cfg.pool_size], cfg.leaky_slope,
                                last_act=False)
        self.w_h = nn.Linear(cfg.encoder_size, cfg.pool_size)

    def forward(self, h: torch.Tensor, p: torch.Tensor, v: torch.Tensor,
                nbr: torch.Tensor) -> torch.Tensor:
        if nbr.shape[1] == 0:
            return h.new_zeros(h.shape[0], self.cfg.pool_size)
        valid = nbr >= 0
        delta = social_features(p, v, nbr, bearing=self.cfg.bearing,
                                dca_future_only=self.cfg.dca_future_only)
        f = self.feature_mlp(delta)  # (N, M, d)
        wh = self.w_h(h)  # (N, d)
        wh_j = wh[nbr.clamp(min=0)]  # (N, M, d)
        score = (f * wh_j).sum(-1) / math.sqrt(self.cfg.pool_size)
        score = score.masked_fill(~valid, float("-inf"))
        # Agents without neighbours: all -inf -> NaN softmax; zero their weights instead.
        alpha = torch.softmax(score, dim=1)
        alpha = torch.where(valid, alpha, torch.zeros_like(alpha))
        return (alpha[..., None] * wh_j).sum(1)


def agent_frame(obs: torch.Tensor, *, heading: bool) -> tuple[torch.Tensor, torch.Tensor]:
    """(origin (N, 2), rot (N, 2, 2)) of each agent's input frame: local = (p - origin) @ rot.

    The origin is the last observed position; with ``heading`` the axes are turned so that the
    last observed displacement p_0 - p_{-1} points along +x (identity for a standing agent).
    """
    origin = obs[:, -1]
    if not heading:
        return origin, torch.eye(2, dtype=obs.dtype, device=obs.device).expand(obs.shape[0], 2, 2)
    d = obs[:, -1] - obs[:, -2]
    theta = torch.atan2(d[:, 1], d[:, 0])
    cos, sin = torch.cos(theta), torch.sin(theta)
    rot = torch.stack([torch.stack([cos, -sin], -1), torch.stack([sin, cos], -1)], -2)
    return origin, rot


@dataclass(frozen=True, eq=False)
class Encoded:
    """What the generator computes once per agent, before any noise: the LSTM-E state after the
    observation, the pooled vector s, the agent frame, the constant-velocity step (local, m) and,
    with anchors, the agent's speed bin and its anchor logits."""

    h: torch.Tensor
    cell: torch.Tensor
    s: torch.Tensor
    origin: torch.Tensor
    rot: torch.Tensor
    cv_step: torch.Tensor
    anchor_bin: torch.Tensor | None = None
    anchor_logits: torch.Tensor | None = None


class Generator(nn.Module):
    """G(x_obs, neighbours, z, c) -> predicted world positions (N, n_pred, 2) or (K, N, n_pred, 2).

    ``encode`` runs once per agent (the observation does not depend on the noise), ``decode``
    rolls out K samples at once; with ``residual`` the decoded dp is added to the agent's last
    observed displacement (a residual on constant velocity), in the ``frame`` of the inputs.
    """

    def __init__(self, cfg: SocialWaysConfig):
        super().__init__()
        self.cfg = cfg
        self.embed = nn.Linear(4, cfg.embed_size)
        self.encoder = nn.LSTMCell(cfg.embed_size, cfg.encoder_size)
        self.pool = AttentionPooling(cfg) if cfg.use_social else None
        latent = cfg.noise_size + (0 if cfg.code_from_noise else cfg.code_size)
        anchor_in = 2 * cfg.n_pred if cfg.anchors else 0
        self.decoder = nn.LSTMCell(cfg.encoder_size + cfg.pool_size + latent + anchor_in,
                                   cfg.decoder_size)
        self.head = _mlp([cfg.decoder_size, *cfg.decoder_fc, 2], cfg.leaky_slope, last_act=False)
        if cfg.anchors:
            # Filled by set_anchors (fitted on the training split); saved with the weights.
            self.register_buffer("anchor_edges", torch.zeros(cfg.anchor_bins - 1))
            self.register_buffer("anchor_set",
                                 torch.zeros(cfg.anchor_bins, cfg.anchors, cfg.n_pred, 2))
            self.register_buffer("anchor_prior",
                                 torch.full((cfg.anchor_bins, cfg.anchors), 1.0 / cfg.anchors))
            if cfg.anchor_head == "encoder":
                self.anchor_head = _mlp([cfg.encoder_size + cfg.pool_size, cfg.decoder_fc[0],
                                         cfg.anchors], cfg.leaky_slope, last_act=False)
            else:  # "history": the observation's own features, standardised (set_history_scale)
                n_in = 4 * cfg.n_obs - 2 + NEIGHBOUR_FEATURES * cfg.anchor_neighbours
                self.register_buffer("history_mean", torch.zeros(n_in))
                self.register_buffer("history_std", torch.ones(n_in))
                self.anchor_head = _mlp([n_in, *HISTORY_HEAD, cfg.anchor_bins * cfg.anchors],
                                        cfg.leaky_slope, last_act=False)  # logits per speed bin
            for q in self.head[-1].parameters():  # start as the anchors baseline: zero residual
                nn.init.zeros_(q)

    def set_anchors(self, edges, anchors, counts=None) -> None:
        """The residual anchors (``crowdkit.prediction.fit_anchors``: edges (bins - 1,) in m per
        step, anchors (bins, K_a, n_pred, 2) in m, heading frame) this generator refines, and
        their training cluster sizes ``counts`` (bins, K_a), normalised per bin into the anchor
        prior (None: uniform)."""
        edges = torch.as_tensor(edges, dtype=self.anchor_edges.dtype)
        anchors = torch.as_tensor(anchors, dtype=self.anchor_set.dtype)
        if edges.shape != self.anchor_edges.shape or anchors.shape != self.anchor_set.shape:
            raise InputError(f"anchors of shape {tuple(anchors.shape)} (edges "
                             f"{tuple(edges.shape)}) do not fit {tuple(self.anchor_set.shape)}",
                             argument="anchors")
        prior = torch.ones_like(self.anchor_prior) if counts is None else torch.as_tensor(
            counts, dtype=self.anchor_prior.dtype)
        if prior.shape != self.anchor_prior.shape or not (prior.sum(-1) > 0).all():
            raise InputError(f"anchor counts of shape {tuple(prior.shape)} must be "
                             f"{tuple(self.anchor_prior.shape)}, with a positive sum per bin",
                             argument="counts")
        self.anchor_edges.copy_(edges)
        self.anchor_set.copy_(anchors)
        self.anchor_prior.copy_(prior / prior.sum(-1, keepdim=True))

    @staticmethod
    def history_features(rel: torch.Tensor) -> torch.Tensor:
        """(N, 4 n_obs - 2) input of the "history" anchor head: the observed positions relative to
        p_0 in the agent's heading frame (``rel``, N x n_obs x 2, m) and their displacements."""
        return torch.cat([rel.flatten(1), torch.diff(rel, dim=1).flatten(1)], dim=1)

    def head_input(self, rel: torch.Tensor, obs: torch.Tensor, rot: torch.Tensor,
                   nbr: torch.Tensor | None) -> torch.Tensor:
        """The "history" head's input before standardising: ``history_features(rel)`` and, with
        ``anchor_neighbours`` K_n, ``neighbour_features`` of the K_n nearest (``nbr`` needed)."""
        x = self.history_features(rel)
        if not self.cfg.anchor_neighbours:
            return x
        if nbr is None:
            raise InputError("anchor_neighbours needs the neighbour index", argument="nbr")
        return torch.cat([x, neighbour_features(obs, rot, nbr, self.cfg.anchor_neighbours)], 1)

    def set_history_scale(self, obs: torch.Tensor, nbr: torch.Tensor | None = None) -> None:
        """Standardise the "history" head's input by its mean and standard deviation over the
        observations ``obs`` (N, n_obs, 2, world m) of the training split (``nbr`` (N, M): their
        neighbour index, for ``anchor_neighbours``)."""
        origin, rot = agent_frame(obs, heading=True)
        x = self.head_input((obs - origin[:, None]) @ rot, obs, rot, nbr)
        self.history_mean.copy_(x.mean(0))
        # floor 1 cm: the last displacement's lateral component is 0 by construction, and
        # float32 noise divided by its ~0 spread would swamp the feature
        self.history_std.copy_(x.std(0).clamp_min(0.01))

    def anchor_probabilities(self, enc: Encoded) -> torch.Tensor:
        """(N, K_a) sampling probabilities: softmax of the logits mixed by ``anchor_mix`` with
        the uniform or (``anchor_mix_to="prior"``) with the anchors' training frequencies of the
        agent's speed bin (the prior a head that has learned nothing predicts), by
        ``slow_anchor_mix`` for the agents of the slowest speed bin (None: ``anchor_mix`` too)."""
        p = torch.softmax(enc.anchor_logits, dim=-1)
        mix = torch.full_like(p[:, :1], self.cfg.anchor_mix)
        if self.cfg.slow_anchor_mix is not None:
            mix[enc.anchor_bin == 0] = self.cfg.slow_anchor_mix
        to = (self.anchor_prior[enc.anchor_bin] if self.cfg.anchor_mix_to == "prior"
              else torch.full_like(p, 1.0 / self.cfg.anchors))
        return (1.0 - mix) * p + mix * to

    def allocate_anchors(self, enc: Encoded, k: int) -> torch.Tensor:
        """(k, N) anchor of each sample.

        ``anchor_select="quantile"``, and whenever k > K_a: systematic sampling of the agent's
        anchor distribution p: sample j takes the anchor at the (j + 1/2)/k quantile of its anchors
        sorted by probability, so sample j has the same rank for every agent (sample 0 is each
        agent's likeliest anchor). ``"cover"`` (k <= K_a): k distinct anchors S chosen greedily to
        minimise sum_a p_a min_{s in S} d(a, s), d the mean distance (m) between two anchors'
        futures: the expected best-of-k error if the future were an anchor drawn from p (the
        first pick is the anchor nearest to all in expectation, the next ones cover what it
        misses), in the anchors' order.
        """
        p = self.anchor_probabilities(enc)
        if self.cfg.anchor_select == "cover" and k <= p.shape[1]:
            return self._cover(p, enc.anchor_bin, k)
        order = torch.argsort(p, dim=-1, descending=True, stable=True)
        cum = torch.cumsum(torch.gather(p, -1, order), dim=-1)
        u = ((torch.arange(k, dtype=p.dtype, device=p.device) + 0.5) / k).expand(p.shape[0], k)
        rank = torch.searchsorted(cum.contiguous(), u.contiguous()).clamp(max=p.shape[1] - 1)
        return torch.gather(order, -1, rank).T

    def _cover(self, p: torch.Tensor, anchor_bin: torch.Tensor, k: int) -> torch.Tensor:
        """(k, N) the greedy cover of ``allocate_anchors``, p (N, K_a)."""
        a = self.anchor_set
        dist = (a[:, :, None] - a[:, None]).norm(dim=-1).mean(-1)  # (bins, K_a, K_a), m
        out = []
        for start in range(0, p.shape[0], 4096):  # chunks bound the (chunk, K_a, K_a) tensor
            d, pc = dist[anchor_bin[start:start + 4096]], p[start:start + 4096]
            rows = torch.arange(pc.shape[0], device=p.device)
            gap = torch.full_like(pc, torch.inf)  # distance of each anchor to the chosen set
            taken = torch.zeros_like(pc, dtype=torch.bool)
            picks = []
            for _ in range(k):
                cost = (pc[:, :, None] * torch.minimum(gap[:, :, None], d)).sum(1)
                c = cost.masked_fill(taken, torch.inf).argmin(-1)
                picks.append(c)
                taken[rows, c] = True
                gap = torch.minimum(gap, d[rows, :, c])
            out.append(torch.stack(picks))
        # in the anchors' order (by cluster size), so that sample j of a window's agents tends to
        # be the same kind of future: Social-GAN's per-window counting pairs them
        return torch.sort(torch.cat(out, dim=1), dim=0).values

    def draw_anchors(self, enc: Encoded, generator: torch.Generator) -> torch.Tensor:
        """(N,) one anchor per agent drawn from its learned probabilities (``generator`` on the CPU;
        not mixed with the uniform: the adversarial sample meets anchors as often as they occur)."""
        p = torch.softmax(enc.anchor_logits, dim=-1).detach()
        u = torch.rand(p.shape[0], 1, generator=generator).to(p.device, p.dtype)
        return torch.searchsorted(torch.cumsum(p, -1), u).clamp(max=p.shape[1] - 1)[:, 0]

    def anchor_futures(self, enc: Encoded, a: torch.Tensor) -> torch.Tensor:
        """(K, N, n_pred, 2) world positions of the anchors a (K, N) alone: constant velocity
        plus the anchor, without the learned residual (as ``anchors_k<K>`` predicts)."""
        steps = torch.arange(1, self.cfg.n_pred + 1, dtype=enc.cv_step.dtype,
                             device=enc.cv_step.device)
        local = (steps[None, None, :, None] * enc.cv_step[None, :, None]
                 + self.anchor_set[enc.anchor_bin[None].expand_as(a), a])
        return local @ enc.rot.transpose(-1, -2)[None] + enc.origin[None, :, None]

    def closest_anchor(self, enc: Encoded, fut: torch.Tensor) -> torch.Tensor:
        """(N,) the anchor of each agent's speed bin closest to its future (N, n_pred, 2), by the
        mean squared distance of the residual futures (MultiPath's assignment)."""
        local = (fut - enc.origin[:, None]) @ enc.rot
        steps = torch.arange(1, fut.shape[1] + 1, dtype=fut.dtype, device=fut.device)
        res = local - steps[None, :, None] * enc.cv_step[:, None]
        d = ((self.anchor_set[enc.anchor_bin] - res[:, None]) ** 2).sum(-1).mean(-1)
        return d.argmin(dim=-1)

    def _folded_encoder(self) -> tuple[torch.Tensor, torch.Tensor]:
        """LSTM-E's input weights with the embedding mu folded in: W_ih (W_e x + b_e) + b_ih =
        W x + b, one (4H x 4) product per step instead of two (same function, fewer operations)."""
        e, enc = self.embed, self.encoder
        return enc.weight_ih @ e.weight, enc.weight_ih @ e.bias + enc.bias_ih

    def encode(self, obs: torch.Tensor, nbr: torch.Tensor, *, anchors_only: bool = False
               ) -> Encoded:
        """The agent's encoding; ``anchors_only`` (with the "history" anchor head) computes only
        its frame, speed bin and anchor logits (h, cell and s None), as the pre-fit needs."""
        cfg = self.cfg
        origin, rot = agent_frame(obs, heading=cfg.frame == "heading")
        rel = (obs - origin[:, None]) @ rot
        cv_step = rel[:, -1] - rel[:, -2]
        if anchors_only and cfg.anchors and cfg.anchor_head == "history":
            return Encoded(None, None, None, origin, rot, cv_step,
                           *self._anchor(rel, cv_step, obs, rot, nbr))
        states = states_from_positions(rel, dt_s=cfg.dt_s)
        n = obs.shape[0]
        zero = obs.new_zeros(1, n, cfg.encoder_size)
        w, b = self._folded_encoder()
        # The whole observation in one call (LSTM-E's weights, mu folded in).
        _, h, cell = torch.lstm(states, (zero, zero),
                                [w, self.encoder.weight_hh, b, self.encoder.bias_hh],
                                True, 1, 0.0, self.training, False, True)
        h, cell = h[0], cell[0]
        if self.pool is not None:
            s = self.pool(h, obs[:, -1], (obs[:, -1] - obs[:, -2]) / cfg.dt_s, nbr)
        else:
            s = obs.new_zeros(n, cfg.pool_size)
        if not cfg.anchors:
            return Encoded(h, cell, s, origin, rot, cv_step)
        return Encoded(h, cell, s, origin, rot, cv_step,
                       *self._anchor(rel, cv_step, obs, rot, nbr, torch.cat([h, s], -1)))

    def _anchor(self, rel: torch.Tensor, cv_step: torch.Tensor, obs: torch.Tensor,
                rot: torch.Tensor, nbr: torch.Tensor, hs: torch.Tensor | None = None
                ) -> tuple[torch.Tensor, torch.Tensor]:
        """(speed bin (N,), anchor logits (N, K_a)) from the heading-frame observation ``rel``
        (frame ``rot`` of the world observation ``obs``), its last step ``cv_step``, with
        ``anchor_neighbours`` the neighbours ``nbr`` and, for the "encoder" head, [h, s]."""
        anchor_bin = torch.bucketize(cv_step.norm(dim=-1), self.anchor_edges)
        if self.cfg.anchor_head == "history":
            x = (self.head_input(rel, obs, rot, nbr) - self.history_mean) / self.history_std
            logits = self.anchor_head(x).unflatten(-1, (self.cfg.anchor_bins, self.cfg.anchors))
            return anchor_bin, logits[torch.arange(len(x), device=x.device), anchor_bin]
        return anchor_bin, self.anchor_head(hs)

    def decode(self, enc: Encoded, z: torch.Tensor, c: torch.Tensor, a: torch.Tensor
               | None = None) -> torch.Tensor:
        """K samples (K, N, n_pred, 2) in world coordinates from z (K, N, dz) and c (K, N, dc).

        LSTM-D's input is [h_t, s, z, c] (with anchors also the anchor a (K, N), as its n_pred x 2
        residual); the part of its gates from the constant [s, z, c] is computed once per sample,
        not at every step. With anchors each step adds the anchor's increment to dp.
        """
        cfg = self.cfg
        k, n = z.shape[:2]
        hs = cfg.encoder_size
        h, cell = enc.h.repeat(k, 1), enc.cell.repeat(k, 1)
        latent = (z.reshape(k * n, -1) if cfg.code_from_noise
                  else torch.cat([z, c], -1).reshape(k * n, -1))
        const_in = [enc.s.repeat(k, 1), latent]
        anchor_steps = None
        if cfg.anchors:
            if a is None or a.shape != (k, n):
                raise InputError(f"anchor indices of shape ({k}, {n}) are needed", argument="a")
            anchor = self.anchor_set[enc.anchor_bin[None].expand(k, n), a].reshape(k * n,
                                                                                   cfg.n_pred, 2)
            anchor_steps = torch.diff(anchor, dim=1, prepend=anchor.new_zeros(k * n, 1, 2))
            const_in.append(anchor.reshape(k * n, -1))
        dec = self.decoder
        const = torch.addmm(dec.bias_ih + dec.bias_hh, torch.cat(const_in, dim=-1),
                            dec.weight_ih[:, hs:].T)
        w_h, w_hh = dec.weight_ih[:, :hs].T, dec.weight_hh.T
        w_e, b_e = self._folded_encoder()
        cv = enc.cv_step.repeat(k, 1) if cfg.residual else None
        hd = h.new_zeros(k * n, cfg.decoder_size)
        cd = h.new_zeros(k * n, cfg.decoder_size)
        p = h.new_zeros(k * n, 2)  # the last observed position is the local origin
        d = cfg.decoder_size
        out = []
        for t in range(cfg.n_pred):
            # LSTM-D, gate order i, f, g, o
            gates = torch.addmm(torch.addmm(const, h, w_h), hd, w_hh)
            i_f = torch.sigmoid(gates[:, : 2 * d])
            cd = i_f[:, d:] * cd + i_f[:, :d] * torch.tanh(gates[:, 2 * d: 3 * d])
            hd = torch.sigmoid(gates[:, 3 * d:]) * torch.tanh(cd)
            dp = self.head(hd) if cv is None else self.head(hd) + cv
            if anchor_steps is not None:
                dp = dp + anchor_steps[:, t]
            p = p + dp
            out.append(p)
            if t + 1 < cfg.n_pred:  # the state after the last step feeds nothing
                h, cell = torch.lstm_cell(torch.cat([p, dp / cfg.dt_s], dim=-1), (h, cell), w_e,
                                          self.encoder.weight_hh, b_e, self.encoder.bias_hh)
        local = torch.stack(out, dim=1).reshape(k, n, cfg.n_pred, 2)
        return local @ enc.rot.transpose(-1, -2) + enc.origin[:, None]

    def forward(self, obs: torch.Tensor, nbr: torch.Tensor, z: torch.Tensor, c: torch.Tensor,
                a: torch.Tensor | None = None) -> torch.Tensor:
        one = z.ndim == 2
        out = self.decode(self.encode(obs, nbr), z[None] if one else z, c[None] if one else c,
                          None if a is None else (a[None] if one else a))
        return out[0] if one else out


def _last_hidden(lstm: nn.LSTM, x: torch.Tensor) -> torch.Tensor:
    """The last hidden state of a one-layer ``lstm`` over x (N, T, d): for short sequences
    (T <= 4, the toy's) step by step with the fused cell, on the CPU about twice as fast as the
    sequence kernel with its backward (measured); else the sequence kernel."""
    if x.shape[1] > 4:
        return lstm(x)[1][0][-1]
    h = c = x.new_zeros(x.shape[0], lstm.hidden_size)
    w = (lstm.weight_ih_l0, lstm.weight_hh_l0, lstm.bias_ih_l0, lstm.bias_hh_l0)
    for t in range(x.shape[1]):
        h, c = torch.lstm_cell(x[:, t], (h, c), *w)
    return h


class Discriminator(nn.Module):
    """D(x_obs, y) -> (real/fake logit, latent-code estimate Q), in the generator's input frame.

    ``fut`` is (N, T, 2) -> logit (N,), Q (N, code_size); or R futures per agent (R, N, T, 2) ->
    (R, N), (R, N, code_size), the observation encoded once.
    """

    def __init__(self, cfg: SocialWaysConfig):
        super().__init__()
        self.cfg = cfg
        s = cfg.leaky_slope
        self.obs_lstm = nn.LSTM(4, cfg.disc_size, batch_first=True)
        self.fut_lstm = nn.LSTM(4, cfg.disc_size, batch_first=True)
        self.obs_fc = _mlp([cfg.disc_size, cfg.disc_fc, cfg.disc_fc], s, last_act=True)
        self.fut_fc = _mlp([cfg.disc_size, cfg.disc_fc, cfg.disc_fc], s, last_act=True)
        self.d_head = _mlp([2 * cfg.disc_fc, cfg.disc_fc, 1], s, last_act=False)
        self.q_head = _mlp([2 * cfg.disc_fc, cfg.disc_fc, max(cfg.code_size, 1)], s, last_act=False)

    def forward(self, obs: torch.Tensor, fut: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        one = fut.ndim == 3
        futs = fut[None] if one else fut
        r, n, t = futs.shape[:3]
        origin, rot = agent_frame(obs, heading=self.cfg.frame == "heading")
        rel_obs = (obs - origin[:, None]) @ rot
        rel_fut = ((futs - origin[:, None]) @ rot).reshape(r * n, t, 2)
        so = states_from_positions(rel_obs, dt_s=self.cfg.dt_s)
        sf = states_from_positions(rel_fut, dt_s=self.cfg.dt_s, prev=rel_obs[:, -1].repeat(r, 1))
        code = torch.cat([self.obs_fc(_last_hidden(self.obs_lstm, so)).repeat(r, 1),
                          self.fut_fc(_last_hidden(self.fut_lstm, sf))], dim=-1)
        logit, q = self.d_head(code)[:, 0].reshape(r, n), self.q_head(code).reshape(r, n, -1)
        return (logit[0], q[0]) if one else (logit, q)


class SocialWays(nn.Module):
    """Generator + discriminator of one configuration."""

    def __init__(self, cfg: SocialWaysConfig):
        super().__init__()
        self.cfg = cfg
        self.generator = Generator(cfg)
        self.discriminator = Discriminator(cfg)

    def sample_latent(self, n: int, *,
                      generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
        """(z, c) for n agents, drawn on the CPU from ``generator`` (same numbers on any device)."""
        cfg = self.cfg
        if cfg.noise == "normal":
            z = torch.randn(n, cfg.noise_size, generator=generator)
        else:
            z = torch.rand(n, cfg.noise_size, generator=generator)
        if cfg.code_from_noise:
            c = z[:, : cfg.code_size]
        else:
            c = 2.0 * torch.rand(n, cfg.code_size, generator=generator) - 1.0
        dev = next(self.parameters()).device
        return z.to(dev), c.to(dev)

    def sample(self, obs: torch.Tensor, nbr: torch.Tensor, *, k: int, generator: torch.Generator,
               return_codes: bool = False):
        """K samples (K, N, n_pred, 2), each with its own (z, c); the observation is encoded once.

        With ``return_codes`` also the codes c (K, N, code_size).
        """
        n = obs.shape[0]
        z, c = self.sample_latent(k * n, generator=generator)
        z, c = z.reshape(k, n, -1), c.reshape(k, n, -1)
        enc = self.generator.encode(obs, nbr)
        a = self.generator.allocate_anchors(enc, k) if self.cfg.anchors else None
        if self.cfg.anchors_alone:  # the same draws, the residual ablated
            out = self.generator.anchor_futures(enc, a)
        else:
            out = self.generator.decode(enc, z, c, a)
            if not self.cfg.slow_residual:
                slow = enc.anchor_bin == 0
                out[:, slow] = self.generator.anchor_futures(enc, a)[:, slow]
        return (out, c) if return_codes else out


# --------------------------------------------------------------------------- losses

def _labels(n: int, real: bool, cfg: SocialWaysConfig, generator: torch.Generator,
            device) -> torch.Tensor:
    if not cfg.soft_labels:
        return torch.full((n,), 1.0 if real else 0.0, device=device)
    # Reference: one scalar per batch, 1 ~ U(0.9, 1.0), 0 ~ U(0, 0.1).
    u = float(torch.rand(1, generator=generator)) * 0.1
    return torch.full((n,), 0.9 + u if real else u, device=device)


def adversarial_loss(logit: torch.Tensor, target: torch.Tensor,
                     cfg: SocialWaysConfig) -> torch.Tensor:
    """BCE on logits (D4.3) or least squares on the raw output (reference code)."""
    if cfg.adversarial_loss == "bce":
        return nn.functional.binary_cross_entropy_with_logits(logit, target)
    return nn.functional.mse_loss(logit, target)


def discriminator_loss(model: SocialWays, obs, fut, fake, c, *,
                       generator: torch.Generator) -> dict[str, torch.Tensor]:
    """L_D = adv(D(x, y), 1) + adv(D(x, y_hat), 0) + info_weight * MSE(Q(x, y_hat), c)."""
    cfg = model.cfg
    n = obs.shape[0]
    logits, q = model.discriminator(obs, torch.stack([fut, fake]))  # one call: x encoded once
    logit_r, logit_f, q_f = logits[0], logits[1], q[1]
    adv = (adversarial_loss(logit_r, _labels(n, True, cfg, generator, obs.device), cfg)
           + adversarial_loss(logit_f, _labels(n, False, cfg, generator, obs.device), cfg))
    info = (nn.functional.mse_loss(q_f[:, : cfg.code_size], c) if cfg.info_weight > 0
            else adv.new_zeros(()))
    return {"loss_d": adv + cfg.info_weight * info, "loss_d_adv": adv, "loss_d_info": info}


def generator_loss(model: SocialWays, obs, fut, fake, c, *, generator: torch.Generator,
                   samples: torch.Tensor | None = None) -> dict[str, torch.Tensor]:
    """L_G = adv(D(x, y_hat), 1) + info + l2 + variety (``samples``: (K, N,
    T, 2) for the variety term)."""
    cfg = model.cfg
    logit, q = model.discriminator(obs, fake)
    adv = adversarial_loss(logit, _labels(obs.shape[0], True, cfg, generator, obs.device), cfg)
    zero = adv.new_zeros(())
    info = nn.functional.mse_loss(q[:, : cfg.code_size], c) if cfg.info_weight > 0 else zero
    l2 = nn.functional.mse_loss(fake, fut) if cfg.l2_weight > 0 else zero
    variety = zero
    if samples is not None:
        per_k = ((samples - fut[None]) ** 2).sum(-1).mean(-1)  # (K, N): mean_t ||.||^2
        variety = per_k.min(dim=0).values.mean()
    total = adv + cfg.info_weight * info + cfg.l2_weight * l2 + cfg.variety_weight * variety
    return {"loss_g": total, "loss_g_adv": adv, "loss_g_info": info, "loss_g_l2": l2,
            "loss_g_variety": variety}


def anchor_loss(logits: torch.Tensor, target: torch.Tensor, refined: torch.Tensor | None,
                fut: torch.Tensor, cfg: SocialWaysConfig) -> dict[str, torch.Tensor]:
    """MultiPath's terms: ``anchor_weight`` x the cross-entropy of the closest anchor ``target``
    (N,) under ``logits`` (N, K_a), plus ``variety_weight`` x mean_t ||y_hat - y||^2 of the sample
    ``refined`` (N, T, 2) decoded on it (None: no such term, the variety loss trains the
    samples)."""
    ce = nn.functional.cross_entropy(logits, target)
    reg = ((refined - fut) ** 2).sum(-1).mean() if refined is not None else ce.new_zeros(())
    return {"loss_anchor": cfg.anchor_weight * ce + cfg.variety_weight * reg, "loss_anchor_ce": ce,
            "loss_anchor_reg": reg}
