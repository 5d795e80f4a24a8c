import numpy as np
import pytest
import torch

from crowdkit.errors import InputError
from crowdkit.prediction.socialways import SocialWaysConfig
from crowdkit.prediction.train import LAST, batch_indices, load_model, predict, train

# A small real slice: the first windows of the hotel benchmark's training and validation sets.
SMALL = SocialWaysConfig(embed_size=32, encoder_size=32, decoder_size=32, decoder_fc=(16, 8), feature_hidden=8,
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
    straight = train(cfg, data, epochs=3, seed=1, checkpoint_dir=tmp_path / "a", progress=False, val_k=2)
    seen = []
    train(cfg, data, epochs=1, seed=1, checkpoint_dir=tmp_path / "b", progress=False, val_k=2,
          on_epoch=lambda e, m: seen.append(e))
    resumed = train(cfg, data, epochs=3, seed=1, checkpoint_dir=tmp_path / "b", progress=False, val_k=2,
                    on_epoch=lambda e, m: seen.append(e))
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
    straight = train(SMALL, data, iterations=5, seed=2, checkpoint_dir=tmp_path / "a", progress=False, val_k=2)
    train(SMALL, data, iterations=2, seed=2, checkpoint_dir=tmp_path / "b", progress=False, val_k=2)
    resumed = train(SMALL, data, iterations=5, seed=2, checkpoint_dir=tmp_path / "b", progress=False, val_k=2)
    assert resumed.iterations == straight.iterations == 5
    a = torch.load(tmp_path / "a" / LAST, weights_only=True)["model"]
    b = torch.load(tmp_path / "b" / LAST, weights_only=True)["model"]
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_checkpoint_of_another_config_is_refused(data, tmp_path):
    train(SMALL, data, iterations=1, seed=0, checkpoint_dir=tmp_path, progress=False, val_k=2)
    with pytest.raises(InputError, match="another config or seed"):
        train(SMALL.with_(lr_g=5e-4), data, iterations=2, seed=0, checkpoint_dir=tmp_path, progress=False)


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
