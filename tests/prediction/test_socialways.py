import itertools
import math

import numpy as np
import pytest
import torch

from crowdkit.errors import InputError
from crowdkit.prediction.socialways import (
    Encoded,
    SocialWays,
    SocialWaysConfig,
    agent_frame,
    neighbour_features,
    social_features,
    states_from_positions,
)
from crowdkit.prediction.windows import neighbour_index, observed_states

SMALL = SocialWaysConfig(embed_size=16, encoder_size=16, decoder_size=16, decoder_fc=(8, 4),
                         feature_hidden=8, pool_size=8, noise_size=6, disc_size=16, disc_fc=8)


def test_dca_of_two_crossing_agents():
    # A at the origin walking +x at 1 m/s; B at (5, -5) walking +y: both reach (5, 0) at t = 5 s.
    p = torch.tensor([[0.0, 0.0], [5.0, -5.0]])
    v = torch.tensor([[1.0, 0.0], [0.0, 1.0]])
    nbr = torch.tensor([[1], [0]])
    f = social_features(p, v, nbr)
    assert f[0, 0, 0].item() == pytest.approx(math.hypot(5, 5))
    assert f[0, 0, 2].item() == pytest.approx(0.0, abs=1e-5)
    # B seen from A: direction (5, -5), 45 deg to the right of A's heading +x (negative angle).
    assert f[0, 0, 1].item() == pytest.approx(-math.pi / 4)
    # A seen from B: direction (-5, 5) at 135 deg, B heads at 90 deg: 45 deg to its left.
    assert f[1, 0, 1].item() == pytest.approx(math.pi / 4)


def test_dca_near_miss_and_past_approach():
    # dp = (4, -3), dv = (-1, 1): t_ca = 3.5 s, closest offset (0.5, 0.5) -> DCA = sqrt(0.5).
    p = torch.tensor([[0.0, 0.0], [4.0, -3.0]])
    v = torch.tensor([[1.0, 0.0], [0.0, 1.0]])
    f = social_features(p, v, torch.tensor([[1], [0]]))
    assert f[0, 0, 2].item() == pytest.approx(math.sqrt(0.5), rel=1e-5)
    # Moving apart: the closest approach lies in the past. Future-only DCA = current distance.
    v_away = torch.tensor([[-1.0, 0.0], [1.0, 0.0]])
    p2 = torch.tensor([[0.0, 0.0], [2.0, 1.0]])
    fut_only = social_features(p2, v_away, torch.tensor([[1], [0]]))
    unclamped = social_features(p2, v_away, torch.tensor([[1], [0]]), dca_future_only=False)
    assert fut_only[0, 0, 2].item() == pytest.approx(math.hypot(2, 1), rel=1e-5)
    assert unclamped[0, 0, 2].item() == pytest.approx(1.0, rel=1e-5)


def test_reference_bearing_is_cosine_towards_j_to_i():
    p = torch.tensor([[0.0, 0.0], [3.0, 0.0]])
    v = torch.tensor([[1.0, 0.0], [1.0, 0.0]])
    f = social_features(p, v, torch.tensor([[1], [0]]), bearing="cos_reference")
    # j ahead of i: the vector j->i points backwards, cos = -1 (the reference code's sign).
    assert f[0, 0, 1].item() == pytest.approx(-1.0, abs=1e-5)
    assert f[1, 0, 1].item() == pytest.approx(1.0, abs=1e-5)


def test_padding_gives_zero_features():
    p = torch.zeros(2, 2)
    v = torch.ones(2, 2)
    f = social_features(p, v, torch.tensor([[1, -1], [-1, -1]]))
    assert torch.all(f[0, 1] == 0) and torch.all(f[1] == 0)


def _batch(group, seed=0):
    rng = np.random.default_rng(seed)
    n = len(group)
    start = rng.uniform(-5, 5, (n, 1, 2))
    steps = rng.normal(0.4, 0.1, (n, 8, 2)).cumsum(1)
    obs = torch.tensor(start + steps, dtype=torch.float32)
    return obs, torch.as_tensor(neighbour_index(np.asarray(group)))


def test_generator_shapes_and_window_isolation():
    torch.manual_seed(0)
    model = SocialWays(SMALL)
    group = [0, 1, 1, 1, 2, 2]  # windows of 1, 3 and 2 agents
    obs, nbr = _batch(group)
    gen = torch.Generator().manual_seed(0)
    samples = model.sample(obs, nbr, k=4, generator=gen)
    assert samples.shape == (4, 6, 12, 2) and torch.isfinite(samples).all()
    # Agents of window 1 predicted alone in their batch give the same numbers: other windows and
    # the padding width (2 here, 1 with only window 2 present) do not leak in.
    z, c = model.sample_latent(6, generator=torch.Generator().manual_seed(1))
    full = model.generator(obs, nbr, z, c)
    sub = model.generator(obs[1:4], torch.as_tensor(neighbour_index(np.array([1, 1, 1]))), z[1:4],
                          c[1:4])
    torch.testing.assert_close(full[1:4], sub, rtol=1e-5, atol=1e-5)
    lone = model.generator(obs[4:6], torch.as_tensor(neighbour_index(np.array([2, 2]))), z[4:6],
                           c[4:6])
    torch.testing.assert_close(full[4:6], lone, rtol=1e-5, atol=1e-5)


def test_neighbours_matter_only_with_attention():
    torch.manual_seed(0)
    obs, nbr = _batch([0, 0, 0])
    none = torch.full_like(nbr, -1)
    z, c = SocialWays(SMALL).sample_latent(3, generator=torch.Generator().manual_seed(2))
    for use_social, differs in ((True, True), (False, False)):
        torch.manual_seed(0)
        m = SocialWays(SMALL.with_(use_social=use_social))
        a, b = m.generator(obs, nbr, z, c), m.generator(obs, none, z, c)
        assert (not torch.allclose(a, b)) is differs


def test_discriminator_outputs_logit_and_code():
    torch.manual_seed(0)
    model = SocialWays(SMALL)
    obs, _ = _batch([0, 0, 1])
    logit, q = model.discriminator(obs, obs[:, -1:].repeat(1, 12, 1))
    assert logit.shape == (3,) and q.shape == (3, 2)


def test_states_match_numpy_backward_differences():
    obs = np.random.default_rng(0).normal(size=(3, 8, 2))
    t = states_from_positions(torch.tensor(obs), dt_s=0.4).numpy()
    np.testing.assert_allclose(t, observed_states(obs, dt_s=0.4))


def test_d43_sizes_and_reference_preset():
    cfg = SocialWaysConfig()
    m = SocialWays(cfg)
    assert m.generator.decoder.input_size == 256  # 128 + 64 + 62 + 2, as D4.3 counts
    assert m.generator.encoder.hidden_size == 128 and m.generator.decoder.hidden_size == 128
    assert [layer.out_features for layer in m.generator.head
            if isinstance(layer, torch.nn.Linear)] == [64, 32, 2]
    assert m.generator.head[1].negative_slope == 0.1
    ref = SocialWaysConfig.reference()
    assert ref.adversarial_loss == "lsgan" and not ref.use_social and ref.noise_size == 32
    assert SocialWays(ref).generator.pool is None
    # The reference repository's HEAD (argparse defaults): G 1e-4, D 1e-3, one unrolled D step.
    assert (ref.lr_g, ref.lr_d, ref.unroll_steps) == (1e-4, 1e-3, 1)
    assert SocialWaysConfig.from_dict(cfg.to_dict()) == cfg


def test_generator_matches_a_plain_lstm_cell_rollout():
    """The engine's folded embedding and precomputed decoder input give the D4.3 rollout:
    h <- LSTM-E(mu(state)), then per step LSTM-D([h, s, z, c]), dp = FC(h_d), state fed back."""
    torch.manual_seed(0)
    g = SocialWays(SMALL).generator
    obs, nbr = _batch([0, 0, 1])
    z, c = SocialWays(SMALL).sample_latent(3, generator=torch.Generator().manual_seed(4))
    rel = obs - obs[:, -1:]
    st = states_from_positions(rel, dt_s=0.4)
    h = cell = torch.zeros(3, 16)
    for t in range(8):
        h, cell = g.encoder(g.embed(st[:, t]), (h, cell))
    s = g.pool(h, obs[:, -1], st[:, -1, 2:], nbr)
    hd = cd = torch.zeros(3, 16)
    p, out = rel[:, -1], []
    for _ in range(12):
        hd, cd = g.decoder(torch.cat([h, s, z, c], -1), (hd, cd))
        dp = g.head(hd)
        p = p + dp
        out.append(p)
        h, cell = g.encoder(g.embed(torch.cat([p, dp / 0.4], -1)), (h, cell))
    torch.testing.assert_close(g(obs, nbr, z, c), torch.stack(out, 1) + obs[:, -1:], rtol=1e-4,
                               atol=1e-5)


def test_heading_frame_predictions_turn_with_the_scene():
    """frame="heading": a turned scene gives the turned predictions (same noise), in the world
    frame not. A mirror image is not an invariance of either (hence the mirror augmentation)."""
    obs, nbr = _batch([0, 0, 0, 1])
    z, c = SocialWays(SMALL).sample_latent(4, generator=torch.Generator().manual_seed(3))
    a = 0.7
    rot = torch.tensor([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]])  # row-vector turn
    mirror = torch.tensor([[1.0, 0.0], [0.0, -1.0]])
    for frame, invariant in (("heading", True), ("world", False)):
        torch.manual_seed(0)
        g = SocialWays(SMALL.with_(frame=frame, residual=True)).generator
        base = g(obs, nbr, z, c)
        assert torch.allclose(g(obs @ rot, nbr, z, c), base @ rot, atol=1e-4) is invariant
        assert not torch.allclose(g(obs @ mirror, nbr, z, c), base @ mirror, atol=1e-4)


def test_residual_on_constant_velocity_with_a_zero_head():
    torch.manual_seed(0)
    g = SocialWays(SMALL.with_(frame="heading", residual=True)).generator
    for q in g.head[-1].parameters():
        torch.nn.init.zeros_(q)
    obs, nbr = _batch([0, 1])
    z, c = SocialWays(SMALL).sample_latent(2, generator=torch.Generator().manual_seed(0))
    step = obs[:, -1] - obs[:, -2]
    cv = obs[:, -1:] + step[:, None] * torch.arange(1, 13)[None, :, None]
    torch.testing.assert_close(g(obs, nbr, z, c), cv, rtol=1e-5, atol=1e-5)


def test_discriminator_scores_several_futures_at_once():
    torch.manual_seed(0)
    d = SocialWays(SMALL.with_(frame="heading")).discriminator
    obs, _ = _batch([0, 0, 1])
    futs = torch.randn(2, 3, 12, 2)
    logit, q = d(obs, futs)
    assert logit.shape == (2, 3) and q.shape == (2, 3, 2)
    one, q1 = d(obs, futs[1])
    torch.testing.assert_close(logit[1], one)
    torch.testing.assert_close(q[1], q1)


@pytest.mark.parametrize("bad", [dict(adversarial_loss="hinge"), dict(variety_k=1),
                                 dict(noise="cauchy"), dict(frame="polar"),
                                 dict(anchor_mix_to="data"),
                                 dict(code_size=40, code_from_noise=True, noise_size=32)])
def test_bad_config_is_config_error(bad):
    with pytest.raises(InputError) as err:  # names the field; pipelines maps it to its config key
        SocialWaysConfig(**bad)
    assert err.value.argument in bad


def _anchored(n_agents=40, seed=0):
    """A small anchors model with anchors fitted on real-looking random walks, and a batch."""
    from crowdkit.prediction.baselines import fit_anchors

    rng = np.random.default_rng(seed)
    heading = rng.uniform(0, 2 * np.pi, (400, 1))
    speed = rng.uniform(0.1, 0.6, (400, 1))
    turn = rng.normal(0, 0.05, (400, 1)) * np.arange(20)[None]
    ang = heading + np.cumsum(turn, axis=1)
    traj = np.cumsum(speed[..., None] * np.stack([np.cos(ang), np.sin(ang)], -1), axis=1)
    fitted = fit_anchors(traj[:, :8], traj[:, 8:], k=4, n_bins=2, seed=0)
    torch.manual_seed(0)
    model = SocialWays(SMALL.with_(frame="heading", residual=True, anchors=4, anchor_bins=2))
    model.generator.set_anchors(fitted.edges, fitted.anchors, fitted.counts)
    obs = torch.tensor(traj[:n_agents, :8], dtype=torch.float32)
    fut = torch.tensor(traj[:n_agents, 8:], dtype=torch.float32)
    return model, fitted, obs, fut, torch.as_tensor(neighbour_index(np.arange(n_agents) // 4))


def test_an_untrained_anchors_model_is_the_anchors_baseline():
    """Generator output = constant velocity + anchor + learned residual, the residual head starting
    at zero: before training, sample a of every agent is exactly anchor a of anchors_k."""
    model, fitted, obs, _, nbr = _anchored()
    g = model.generator
    z, c = model.sample_latent(4 * 40, generator=torch.Generator().manual_seed(0))
    a = torch.arange(4)[:, None].expand(4, 40)
    out = g.decode(g.encode(obs, nbr), z.reshape(4, 40, -1), c.reshape(4, 40, -1), a)
    np.testing.assert_allclose(out.detach().numpy(), fitted.predict(obs.double().numpy()),
                               atol=1e-4)


def test_slow_residual_false_gives_the_slowest_bin_its_anchors_alone():
    """slow_residual=False: the agents of the slowest speed bin get constant velocity plus their
    anchors (anchors_k's prediction) even with a non-zero residual head; the others keep it.
    anchors_alone=True: every agent does."""
    model, fitted, obs, _, nbr = _anchored()
    with torch.no_grad():
        for q in model.generator.head[-1].parameters():
            q.add_(0.05)  # a learned residual that moves every sample
    plain = SocialWays(model.cfg.with_(slow_residual=False))
    plain.load_state_dict(model.state_dict())
    enc = plain.generator.encode(obs, nbr)
    slow, a = enc.anchor_bin == 0, plain.generator.allocate_anchors(enc, 4).numpy()
    assert 0 < slow.sum() < len(slow)
    with torch.no_grad():
        out = plain.sample(obs, nbr, k=4, generator=torch.Generator().manual_seed(0)).numpy()
        ref = model.sample(obs, nbr, k=4, generator=torch.Generator().manual_seed(0)).numpy()
    # anchors_k's prediction (K_a, N, 12, 2) at each sample's allocated anchor
    anchors = fitted.predict(obs.double().numpy())[a, np.arange(len(slow))]
    np.testing.assert_allclose(out[:, slow], anchors[:, slow.numpy()], atol=1e-4)
    np.testing.assert_array_equal(out[:, ~slow], ref[:, ~slow.numpy()])
    assert np.abs(ref[:, slow.numpy()] - anchors[:, slow.numpy()]).max() > 0.01
    with pytest.raises(InputError) as err:
        SocialWaysConfig(slow_residual=False)
    assert err.value.argument == "slow_residual"
    # anchors_alone: every agent, on the same allocated anchors
    alone = SocialWays(model.cfg.with_(anchors_alone=True))
    alone.load_state_dict(model.state_dict())
    with torch.no_grad():
        out = alone.sample(obs, nbr, k=4, generator=torch.Generator().manual_seed(0)).numpy()
    np.testing.assert_allclose(out, anchors, atol=1e-4)
    with pytest.raises(InputError) as err:
        SocialWaysConfig(anchors_alone=True)
    assert err.value.argument == "anchors_alone"


def test_anchor_allocation_is_systematic_and_ranked():
    model, fitted, obs, fut, nbr = _anchored()
    g = model.generator
    enc = g.encode(obs, nbr)
    p = g.anchor_probabilities(enc)
    torch.testing.assert_close(p.sum(-1), torch.ones(40))
    a = g.allocate_anchors(enc, 200)  # (k, N)
    counts = torch.stack([(a == j).sum(0) for j in range(4)], -1).double() / 200
    assert (counts - p).abs().max() < 1.0 / 200 + 1e-6  # each anchor gets its share of the samples
    assert torch.equal(a[0], p.argmax(-1))  # sample 0: every agent's likeliest anchor
    mixed = SocialWays(model.cfg.with_(anchor_mix=1.0))
    mixed.load_state_dict(model.state_dict())
    assert torch.allclose(mixed.generator.anchor_probabilities(enc), torch.full((40, 4), 0.25))
    # slow_anchor_mix: the agents of the slowest speed bin keep their learned probabilities.
    slow = SocialWays(model.cfg.with_(anchor_mix=1.0, slow_anchor_mix=0.0))
    slow.load_state_dict(model.state_dict())
    p_slow, first = slow.generator.anchor_probabilities(enc), enc.anchor_bin == 0
    assert 0 < first.sum() < 40
    torch.testing.assert_close(p_slow[first], torch.softmax(enc.anchor_logits[first], -1))
    torch.testing.assert_close(p_slow[~first], torch.full((int((~first).sum()), 4), 0.25))
    # anchor_mix_to="prior": towards the anchors' training frequencies in the agent's speed bin
    prior = SocialWays(model.cfg.with_(anchor_mix=0.5, anchor_mix_to="prior"))
    prior.load_state_dict(model.state_dict())
    freq = torch.as_tensor(fitted.counts / fitted.counts.sum(1, keepdims=True), dtype=p.dtype)
    assert fitted.counts.sum() == 2 * 400  # the 400 training walks and their mirror images
    assert (np.diff(fitted.counts, axis=1) <= 0).all()  # the anchors are sorted by cluster size
    torch.testing.assert_close(prior.generator.anchor_probabilities(enc),
                               0.5 * torch.softmax(enc.anchor_logits, -1)
                               + 0.5 * freq[enc.anchor_bin])
    # The target of the regression: the anchor nearest to the residual future.
    target = g.closest_anchor(enc, fut)
    res = ((fut - enc.origin[:, None]) @ enc.rot
           - torch.arange(1, 13)[None, :, None] * enc.cv_step[:, None])
    d = ((g.anchor_set[enc.anchor_bin] - res[:, None]) ** 2).sum(-1).mean(-1)
    assert torch.equal(target, d.argmin(-1)) and len(torch.unique(target)) > 1


def test_anchor_cover_picks_distinct_anchors_that_minimise_the_expected_best_of_k():
    """anchor_select="cover": k distinct anchors in the anchors' order, among them the anchor
    nearest to all in expectation under p; on this case the greedy cover is the exhaustive
    optimum of sum_a p_a min_{s in S} d(a, s); k > K_a falls back to the quantile allocation."""
    torch.manual_seed(0)
    model = SocialWays(SMALL.with_(frame="heading", residual=True, anchors=7, anchor_bins=2,
                                   anchor_select="cover"))
    g = model.generator
    g.set_anchors(torch.tensor([0.1]), torch.randn(2, 7, 12, 2))
    bins = torch.tensor([0, 1, 0, 1, 1, 0])
    enc = Encoded(*(None,) * 6, bins, 3.0 * torch.randn(6, 7))
    p = g.anchor_probabilities(enc)
    dist = (g.anchor_set[:, :, None] - g.anchor_set[:, None]).norm(dim=-1).mean(-1)
    cost = lambda i, s: float((p[i] * dist[bins[i]][:, list(s)].min(1).values).sum())  # noqa: E731
    a = g.allocate_anchors(enc, 3)
    for i in range(6):
        assert a[:, i].tolist() == sorted(set(a[:, i].tolist())) and len(a[:, i]) == 3
        assert min(range(7), key=lambda j: cost(i, [j])) in a[:, i].tolist()
        optimum = min(itertools.combinations(range(7), 3), key=lambda s: cost(i, s))
        assert cost(i, a[:, i].tolist()) == pytest.approx(cost(i, optimum))
    assert sorted(g.allocate_anchors(enc, 7)[:, 0].tolist()) == list(range(7))
    quantile = SocialWays(model.cfg.with_(anchor_select="quantile"))
    quantile.load_state_dict(model.state_dict())
    assert torch.equal(g.allocate_anchors(enc, 20), quantile.generator.allocate_anchors(enc, 20))
    with pytest.raises(InputError) as err:
        model.cfg.with_(anchor_select="nearest")
    assert err.value.argument == "anchor_select"


def test_history_anchor_head_reads_the_own_observation_with_logits_per_speed_bin():
    """anchor_head="history": the logits come from the agent's standardised heading-frame
    positions and displacements alone (neighbours change nothing, nor does a turn or shift of
    the world), one set of K_a logits per speed bin; anchors_only skips LSTM-E and pooling."""
    model, fitted, obs, _, nbr = _anchored()
    hist = SocialWays(model.cfg.with_(anchor_head="history"))
    g = hist.generator
    g.set_anchors(fitted.edges, fitted.anchors, fitted.counts)
    g.set_history_scale(obs)
    origin, rot = agent_frame(obs, heading=True)
    x = g.history_features((obs - origin[:, None]) @ rot)
    assert x.shape == (40, 4 * 8 - 2)
    torch.testing.assert_close(((x - g.history_mean) / g.history_std).mean(0), torch.zeros(30),
                               atol=1e-5, rtol=0)
    enc = g.encode(obs, nbr)
    alone = g.encode(obs, torch.full_like(nbr, -1))
    torch.testing.assert_close(enc.anchor_logits, alone.anchor_logits)
    turn = torch.tensor([[0.6, 0.8], [-0.8, 0.6]])
    moved = g.encode(obs @ turn + torch.tensor([3.0, -2.0]), nbr)
    torch.testing.assert_close(enc.anchor_logits, moved.anchor_logits, atol=1e-3, rtol=0)
    full = g.anchor_head((x - g.history_mean) / g.history_std).reshape(40, 2, 4)
    torch.testing.assert_close(enc.anchor_logits, full[torch.arange(40), enc.anchor_bin])
    assert 0 < int((enc.anchor_bin == 0).sum()) < 40
    light = g.encode(obs, nbr, anchors_only=True)
    assert light.h is None and torch.equal(light.anchor_logits, enc.anchor_logits)


def test_neighbour_features_of_a_hand_made_pair():
    """Agent 0 walks +x at 0.4 m per step, agent 1 stands 3 m to its left (+y), agent 2 walks
    -x 1 m ahead, agent 3 stands 30 m to its right: in agent 0's heading frame, nearest first,
    each [dp (2), dv (2), 1], agent 3's position clamped at 10 m; the fourth slot, with no
    neighbour, is zeros."""
    t = torch.arange(8, dtype=torch.float32)[:, None]
    obs = torch.stack([torch.cat([0.4 * t, 0 * t], 1),
                       torch.cat([2.8 + 0 * t, 3.0 + 0 * t], 1),
                       torch.cat([6.6 - 0.4 * t, 0 * t], 1),
                       torch.cat([2.8 + 0 * t, -30.0 + 0 * t], 1)])
    nbr = torch.as_tensor(neighbour_index(np.array([0, 0, 0, 0])))
    _, rot = agent_frame(obs, heading=True)
    f = neighbour_features(obs, rot, nbr, 4).reshape(4, 4, 5)
    torch.testing.assert_close(f[0, 0], torch.tensor([1.0, 0.0, -0.8, 0.0, 1.0]), atol=1e-5,
                               rtol=0)  # agent 2: 1 m ahead, coming towards it
    torch.testing.assert_close(f[0, 1], torch.tensor([0.0, 3.0, -0.4, 0.0, 1.0]), atol=1e-5,
                               rtol=0)  # agent 1: 3 m left, standing
    torch.testing.assert_close(f[0, 2], torch.tensor([0.0, -10.0, -0.4, 0.0, 1.0]), atol=1e-5,
                               rtol=0)  # agent 3: 30 m right, clamped
    assert torch.equal(f[0, 3], torch.zeros(5))  # only three neighbours
    alone = neighbour_features(obs, rot, torch.full_like(nbr, -1), 2)
    assert torch.equal(alone, torch.zeros(4, 10))


def test_history_head_with_neighbours_reads_them_and_is_frame_invariant():
    """anchor_neighbours=2: the neighbours change the logits, a turn and shift of the world does
    not; the scale needs the neighbour index; the field needs the "history" head."""
    model, fitted, obs, _, nbr = _anchored()
    hist = SocialWays(model.cfg.with_(anchor_head="history", anchor_neighbours=2))
    g = hist.generator
    g.set_anchors(fitted.edges, fitted.anchors, fitted.counts)
    with pytest.raises(InputError) as err:
        g.set_history_scale(obs)
    assert err.value.argument == "nbr"
    g.set_history_scale(obs, nbr)
    assert g.history_mean.shape == (4 * 8 - 2 + 2 * 5,)
    enc = g.encode(obs, nbr)
    alone = g.encode(obs, torch.full_like(nbr, -1))
    assert (enc.anchor_logits - alone.anchor_logits).abs().max() > 1e-3
    turn = torch.tensor([[0.6, 0.8], [-0.8, 0.6]])
    moved = g.encode(obs @ turn + torch.tensor([3.0, -2.0]), nbr, anchors_only=True)
    torch.testing.assert_close(enc.anchor_logits, moved.anchor_logits, atol=1e-3, rtol=0)
    with pytest.raises(InputError) as err:
        model.cfg.with_(anchor_neighbours=2)
    assert err.value.argument == "anchor_neighbours"


def test_anchor_config_needs_the_heading_frame_and_residuals():
    with pytest.raises(InputError) as err:
        SocialWaysConfig(anchors=20)
    assert err.value.argument == "anchors"
    with pytest.raises(InputError) as err:
        SocialWaysConfig(anchors=20, frame="heading", residual=True, anchor_mix=1.5)
    assert err.value.argument == "anchor_mix"
    with pytest.raises(InputError) as err:
        SocialWaysConfig(anchors=20, frame="heading", residual=True, slow_anchor_mix=-0.1)
    assert err.value.argument == "slow_anchor_mix"
