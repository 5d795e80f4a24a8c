import numpy as np
import pytest
import torch

from crowdkit.errors import InputError
from crowdkit.prediction.socialways import SocialWaysConfig
from crowdkit.prediction.train import LAST, load_model, predict, train
from crowdkit.prediction.windows import batch_indices

# A small real slice: the first windows of the hotel benchmark's training and validation sets.
SMALL = SocialWaysConfig(embed_size=32, encoder_size=32, decoder_size=32, decoder_fc=(16, 8),
                         feature_hidden=8,
                         pool_size=16, noise_size=14, disc_size=32, disc_fc=16, batch_size=64)


@pytest.fixture(scope="module")
def data(hotel):
    return hotel.train.subset(hotel.train.group < 120), hotel.val.subset(hotel.val.group < 20)


def _params(model):
    return torch.cat([p.detach().flatten() for p in model.parameters()])


def test_batches_keep_windows_whole(data):
    train_ws, _ = data
    batches = batch_indices(train_ws, batch_size=16, rng=np.random.default_rng(0))
    assert sorted(np.concatenate(batches).tolist()) == list(range(len(train_ws)))
    for b in batches:
        g = train_ws.group[b]
        for w in np.unique(g):
            assert (g == w).sum() == (train_ws.group == w).sum()


def test_l2_loss_and_validation_ade_decrease(data):
    # A larger generator step than D4.3's 1e-3 so that 18 iterations are enough to see progress.
    cfg = SMALL.with_(l2_weight=1.0, lr_g=5e-3)
    r = train(cfg, data, epochs=6, seed=0, progress=False, val_k=3)
    first, last = r.history[0], r.history[-1]
    assert last["loss_g_l2"] < 0.7 * first["loss_g_l2"]
    assert min(h["val_ade"] for h in r.history[1:]) < 0.9 * first["val_ade"]
    assert r.best_val_ade == min(h["val_ade"] for h in r.history)


def test_same_seed_same_numbers(data):
    cfg = SMALL.with_(variety_k=3, unroll_steps=1)
    a = train(cfg, data, iterations=4, seed=3, progress=False, val_k=2)
    b = train(cfg, data, iterations=4, seed=3, progress=False, val_k=2)
    c = train(cfg, data, iterations=4, seed=4, progress=False, val_k=2)
    assert torch.equal(_params(a.model), _params(b.model))
    assert not torch.equal(_params(a.model), _params(c.model))
    pa = predict(a.model, data[1], k=5, seed=1)
    assert pa.shape == (5, len(data[1]), 12, 2)
    np.testing.assert_array_equal(pa, predict(a.model, data[1], k=5, seed=1))
    assert not np.array_equal(pa, predict(a.model, data[1], k=5, seed=2))


def test_resume_continues_identically(data, tmp_path):
    cfg = SMALL.with_(unroll_steps=2)
    straight = train(cfg, data, epochs=3, seed=1, checkpoint_dir=tmp_path / "a", progress=False,
                     val_k=2)
    seen = []
    train(cfg, data, epochs=1, seed=1, checkpoint_dir=tmp_path / "b", progress=False, val_k=2,
          on_epoch=lambda e, m: seen.append(e))
    resumed = train(cfg, data, epochs=3, seed=1, checkpoint_dir=tmp_path / "b", progress=False,
                    val_k=2, on_epoch=lambda e, m: seen.append(e))
    assert seen == [0, 1, 2]
    assert [h["loss_g"] for h in resumed.history] == [h["loss_g"] for h in straight.history]
    last_a = torch.load(tmp_path / "a" / LAST, weights_only=True)
    last_b = torch.load(tmp_path / "b" / LAST, weights_only=True)
    for key in last_a["model"]:
        assert torch.equal(last_a["model"][key], last_b["model"][key])
    # The returned model is the best-on-validation one, also on disk.
    best = load_model(tmp_path / "b" / "best.pt")
    assert torch.equal(_params(best), _params(resumed.model))


def test_resume_mid_epoch_by_iterations(data, tmp_path):
    straight = train(SMALL, data, iterations=5, seed=2, checkpoint_dir=tmp_path / "a",
                     progress=False, val_k=2)
    train(SMALL, data, iterations=2, seed=2, checkpoint_dir=tmp_path / "b", progress=False, val_k=2)
    resumed = train(SMALL, data, iterations=5, seed=2, checkpoint_dir=tmp_path / "b",
                    progress=False, val_k=2)
    assert resumed.iterations == straight.iterations == 5
    a = torch.load(tmp_path / "a" / LAST, weights_only=True)["model"]
    b = torch.load(tmp_path / "b" / LAST, weights_only=True)["model"]
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_checkpoint_of_another_config_is_refused(data, tmp_path):
    train(SMALL, data, iterations=1, seed=0, checkpoint_dir=tmp_path, progress=False, val_k=2)
    with pytest.raises(InputError, match="another config or seed"):
        train(SMALL.with_(lr_g=5e-4), data, iterations=2, seed=0, checkpoint_dir=tmp_path,
              progress=False)
    # A checkpoint from before a field was added (at its default) is the same config: it resumes.
    st = torch.load(tmp_path / LAST, weights_only=True)
    del st["config"]["slow_residual"]
    torch.save(st, tmp_path / LAST)
    train(SMALL, data, iterations=1, seed=0, checkpoint_dir=tmp_path, progress=False, val_k=2)


def test_bad_arguments(data):
    with pytest.raises(InputError):
        train(SMALL, data, seed=0, progress=False)
    with pytest.raises(InputError):
        train(SMALL.with_(n_pred=8), data, iterations=1, progress=False)
    with pytest.raises(InputError) as err:
        train(SMALL, data, iterations=1, device="tpu", progress=False)
    assert err.value.argument == "device"


def test_toy_usage_without_neighbours():
    # The multi-modal toy set: 2 observed + 2 predicted points, no social neighbours, attention off.
    from crowdkit.prediction.windows import windows_from_arrays

    rng = np.random.default_rng(0)
    ang = np.repeat(np.deg2rad(60.0 * np.arange(6)), 6)
    radii = np.array([1.0, 0.75, 0.5, 0.25])
    traj = radii[None, :, None] * np.stack([np.cos(ang), np.sin(ang)], -1)[:, None, :]
    traj += rng.normal(0, 0.01, traj.shape)
    ws = windows_from_arrays(traj[:, :2], traj[:, 2:], dt_s=1.0)
    cfg = SMALL.with_(n_obs=2, n_pred=2, dt_s=1.0, use_social=False, batch_size=36)
    r = train(cfg, (ws, ws), iterations=3, seed=0, progress=False, val_k=4)
    assert r.iterations == 3 and len(r.history) == 3
    assert predict(r.model, ws, k=20, seed=0).shape == (20, 36, 2, 2)


def test_engine_step_equals_the_plain_step(data):
    """train_step (one generator pass, K rollouts without a graph, the best redone) updates the
    weights exactly as the plain step: K samples with gradients, min over K, sample 0 as fake."""
    import copy

    from crowdkit.prediction.socialways import SocialWays, discriminator_loss, generator_loss
    from crowdkit.prediction.train import FrameTensors, make_optimizers, train_step

    cfg = SMALL.with_(variety_k=4, frame="heading", residual=True)
    obs, fut, nbr, _ = FrameTensors(data[0], torch.device("cpu")).batch(np.arange(40))
    torch.manual_seed(0)
    a = SocialWays(cfg)
    b = copy.deepcopy(a)
    opt_a, opt_b = make_optimizers(a), make_optimizers(b)
    train_step(a, *opt_a, obs, fut, nbr, torch.Generator().manual_seed(5))
    gen = torch.Generator().manual_seed(5)
    z, c = b.sample_latent(4 * 40, generator=gen)
    z, c = z.reshape(4, 40, -1), c.reshape(4, 40, -1)
    samples = b.generator(obs, nbr, z, c)
    opt_b[1].zero_grad()
    discriminator_loss(b, obs, fut, samples[0].detach(), c[0], generator=gen)["loss_d"].backward()
    opt_b[1].step()
    opt_b[0].zero_grad()
    generator_loss(b, obs, fut, samples[0], c[0], generator=gen,
                   samples=samples)["loss_g"].backward()
    opt_b[0].step()
    torch.testing.assert_close(_params(a), _params(b), rtol=1e-5, atol=1e-6)


def test_augmentation_turns_and_mirrors_whole_windows(data):
    from crowdkit.prediction.train import FrameTensors, augment

    obs, fut, _, window = FrameTensors(data[0], torch.device("cpu")).batch(np.arange(60))
    a_obs, a_fut = augment(obs, fut, window, torch.Generator().manual_seed(0))
    b_obs, _ = augment(obs, fut, window, torch.Generator().manual_seed(0))
    assert torch.equal(a_obs, b_obs)
    # Distances within a window (and speeds) are kept; the windows turn differently.
    for w in torch.unique(window)[:5]:
        m = window == w
        before = torch.cdist(obs[m, -1], obs[m, -1])
        torch.testing.assert_close(torch.cdist(a_obs[m, -1], a_obs[m, -1]), before, rtol=1e-4,
                                   atol=1e-4)
    torch.testing.assert_close((a_fut - a_obs[:, -1:]).norm(dim=-1),
                               (fut - obs[:, -1:]).norm(dim=-1), rtol=1e-4, atol=1e-4)
    heading = lambda o: torch.atan2(*(o[:, -1] - o[:, -2]).T.flip(0))  # noqa: E731
    turn = torch.remainder(heading(a_obs) - heading(obs), 2 * np.pi)
    assert turn.std() > 0.5  # not one common rotation


def test_unrolled_discriminator_steps_are_undone_exactly(data):
    """After train_step, D (weights and Adam state) is the one after its first update, as in a
    run without unrolling, while G's update saw the unrolled D."""
    from crowdkit.prediction.socialways import SocialWays
    from crowdkit.prediction.train import FrameTensors, make_optimizers, train_step

    obs, fut, nbr, _ = FrameTensors(data[0], torch.device("cpu")).batch(np.arange(40))
    torch.manual_seed(0)
    a = SocialWays(SMALL.with_(unroll_steps=3))
    b = SocialWays(SMALL)
    b.load_state_dict(a.state_dict())
    opt_a, opt_b = make_optimizers(a), make_optimizers(b)
    for it in range(2):  # the second D update starts from the restored weights and Adam state
        train_step(a, *opt_a, obs, fut, nbr, torch.Generator().manual_seed(5))
        train_step(b, *opt_b, obs, fut, nbr, torch.Generator().manual_seed(5))
        assert not torch.equal(_params(a.generator), _params(b.generator))
        for (name, pa), pb in zip(a.discriminator.named_parameters(), b.discriminator.parameters()):
            assert torch.equal(pa, pb), (it, name)
            sa, sb = opt_a[1].state[pa], opt_b[1].state[pb]
            assert all(torch.equal(sa[k], sb[k])
                       for k in ("step", "exp_avg", "exp_avg_sq")), (it, name)
        b.generator.load_state_dict(a.generator.state_dict())  # the same fake for the next D update


REPRO_SCRIPT = """
import hashlib, sys, torch
from crowdkit.prediction.socialways import SocialWaysConfig
from crowdkit.prediction.train import train
from crowdkit.prediction.windows import build_benchmark
b = build_benchmark("hotel", data_dir=sys.argv[1])
data = b.train.subset(b.train.group < 200), b.val.subset(b.val.group < 10)
cfg = SocialWaysConfig(embed_size=32, encoder_size=32, decoder_size=32, decoder_fc=(16, 8), feature_hidden=8,
                       pool_size=16, noise_size=14, disc_size=32, disc_fc=16, frame="heading", residual=True,
                       anchors=4, anchor_bins=2)
r = train(cfg, data, iterations=6, seed=5, progress=False, val_k=2, augment_windows=True)
h = hashlib.sha256(b"".join(v.numpy().tobytes() for v in r.model.state_dict().values()))
print(h.hexdigest())
"""  # noqa: E501 (the script run in a fresh process)


def test_two_processes_train_the_same_weights_bit_for_bit(tmp_path):
    """Same seed and config in two fresh processes (the anchors recipe: k-means, augmentation,
    anchor draws, fused Adam): the same weights to the last bit."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    from tests.prediction.conftest import DATA

    root = Path(__file__).resolve().parents[2]
    env = {**os.environ, "PYTHONPATH": str(root)}
    runs = [subprocess.run([sys.executable, "-c", REPRO_SCRIPT, str(DATA)], capture_output=True,
                           text=True, env=env, check=True).stdout.strip() for _ in range(2)]
    assert len(runs[0]) == 64 and runs[0] == runs[1]


@pytest.mark.parametrize("variety_k", [0, 4])
def test_anchor_recipe_learns_the_closest_anchor(data, variety_k):
    """The anchors recipe (closest-anchor regression, or the variety loss over the model's own
    allocated samples): the anchors are fitted on the training split and saved with the weights,
    and the cross-entropy of the closest anchor falls below its uniform value ln K_a."""
    cfg = SMALL.with_(frame="heading", residual=True, anchors=5, anchor_bins=2, variety_k=variety_k,
                      lr_g=5e-3)
    r = train(cfg, data, epochs=3, seed=0, progress=False, val_k=3)
    assert r.model.generator.anchor_set.abs().sum() > 0
    assert r.history[-1]["loss_anchor_ce"] < 0.95 * np.log(5)
    assert (r.history[-1]["loss_anchor_reg"] == 0.0) is bool(variety_k)
    assert (r.history[-1]["loss_g_variety"] > 0.0) is bool(variety_k)


def test_anchor_prefit_learns_the_closest_anchor_and_resumes_after_it(data, tmp_path):
    """anchor_prefit_epochs: passes of the anchor cross-entropy alone before the GAN's epochs; its
    record is in the first epoch's metrics, and a run resumed after it (mid first epoch) does not
    redo it and ends with the same weights as an uninterrupted one."""
    cfg = SMALL.with_(frame="heading", residual=True, anchors=5, anchor_bins=2,
                      anchor_prefit_epochs=10, lr_g=5e-3)
    straight = train(cfg, data, iterations=3, seed=0, checkpoint_dir=tmp_path / "a",
                     progress=False, val_k=2)
    ce = [straight.history[0][f"prefit_ce_{e}"] for e in range(10)]
    assert ce[-1] < 0.9 * ce[0] and ce[-1] < 0.9 * np.log(5)
    assert straight.history[0]["prefit_seconds"] > 0
    train(cfg, data, iterations=1, seed=0, checkpoint_dir=tmp_path / "b", progress=False, val_k=2)
    resumed = train(cfg, data, iterations=3, seed=0, checkpoint_dir=tmp_path / "b",
                    progress=False, val_k=2)
    assert resumed.history[0]["prefit_ce_9"] == ce[-1]
    assert torch.equal(_params(resumed.model), _params(straight.model))
    with pytest.raises(InputError) as err:
        SocialWaysConfig(anchor_prefit_epochs=2)  # no anchors to pre-fit
    assert err.value.argument == "anchor_prefit_epochs"
