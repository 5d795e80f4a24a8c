import math

import numpy as np
import pandas as pd
import pytest

from crowdkit.errors import InputError
from crowdkit.prediction.plot import plot_toy, plot_toy_curves, plot_toy_samples
from crowdkit.prediction.toy import (
    TOY_VARIANTS,
    ToyParams,
    eval_iterations,
    generate_toy,
    score_samples,
    snapshot_iterations,
    summary_table,
    toy_params_from_dict,
    train_toy,
    variant_config,
)


def _polar(a):
    return np.hypot(a[..., 0], a[..., 1]), np.degrees(np.arctan2(a[..., 1], a[..., 0]))


def _wrap(deg):
    return (deg + 180.0) % 360.0 - 180.0


@pytest.fixture(autouse=True)
def one_thread():
    # Tiny models: one thread is faster, and on a busy machine far faster than several.
    import torch

    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


@pytest.fixture(scope="module")
def toy():
    return generate_toy()


def test_toy_geometry_conditions_and_modes(toy):
    assert toy.obs.shape == (216, 2, 2) and toy.fut.shape == (216, 2, 2)
    r_obs, a_obs = _polar(toy.obs)
    r_fut, a_fut = _polar(toy.fut)
    np.testing.assert_allclose(r_obs, np.broadcast_to([1.0, 0.75], (216, 2)))
    np.testing.assert_allclose(r_fut, np.broadcast_to([0.5, 0.25], (216, 2)))
    # Condition c starts at c * 60 deg on the circle; both observed points on that radius.
    theta = toy.condition * 60.0
    np.testing.assert_allclose(_wrap(a_obs - theta[:, None]), 0.0, atol=1e-9)
    assert np.bincount(toy.condition).tolist() == [36] * 6
    assert np.bincount(toy.mode).tolist() == [72] * 3
    # Mode m turns by (m - 1) * 16 deg; noise U(-2, 2) at the first predicted
    # point, +U(-3, 3) at the second.
    dev = _wrap(a_fut - theta[:, None] - ((toy.mode - 1) * 16.0)[:, None])
    assert np.abs(dev[:, 0]).max() <= 2.0 and np.abs(dev[:, 1] - dev[:, 0]).max() <= 3.0
    assert np.abs(dev[:, 0]).max() > 1.5  # the noise is really there, not zero
    # So the three modes of a condition are separated: nearest other-mode endpoint > 2 * noise.
    end = toy.fut[:, -1]
    c0 = toy.condition == 0
    d = np.linalg.norm(end[c0][:, None] - end[c0][None], axis=-1)
    other = toy.mode[c0][:, None] != toy.mode[c0][None]
    same = ~other
    assert d[other].min() > d[same].max()


def test_real_set_is_first_twenty_frames_split_7_7_6(toy):
    fut, cond = toy.real_set(n_per_condition=20)
    assert fut.shape == (120, 2, 2) and np.bincount(cond).tolist() == [20] * 6
    modes = toy.mode[toy.frame < 20][cond == 3]
    assert np.bincount(modes).tolist() == [7, 7, 6]
    with pytest.raises(InputError, match="n_per_condition"):
        toy.real_set(n_per_condition=37)


def test_same_seed_same_toy_other_seed_other_noise():
    a, b = generate_toy(), generate_toy()
    c = generate_toy(params=ToyParams(seed=31))
    np.testing.assert_array_equal(a.fut, b.fut)
    np.testing.assert_array_equal(a.obs, c.obs)
    assert not np.array_equal(a.fut, c.fut)


def test_toy_params_are_configurable_and_checked():
    t = generate_toy(params=ToyParams(n_conditions=8, n_modes=2, n_per_mode=5, noise="normal",
                                      noise_deg=(0.0, 0.0), turn_deg=20.0, radii=(4, 3, 2, 1)))
    assert len(t) == 80
    _, a = _polar(t.fut)
    theta = t.condition * 45.0
    np.testing.assert_allclose(_wrap(a[:, 1] - theta), np.where(t.mode == 0, -10.0, 10.0),
                               atol=1e-9)
    with pytest.raises(InputError, match="invalid value") as bad:
        ToyParams(noise_deg=(2.0,))
    assert bad.value.argument == "noise_deg"
    with pytest.raises(InputError, match="unknown keys") as unknown:
        toy_params_from_dict({"n_condition": 6})
    assert unknown.value.argument == "n_condition"


def test_variant_configs_differ_as_named():
    cfgs = {v: variant_config(v) for v in TOY_VARIANTS}
    assert len(set(cfgs.values())) == 7
    objective = {v: (c.info_weight > 0, c.l2_weight, c.variety_k, c.unroll_steps) for v,
                 c in cfgs.items()}
    assert objective == {
        "vanilla_gan": (False, 0.0, 0, 0), "l2_gan": (False, 0.5, 0, 0),
        "sgan_v20": (False, 0.0, 20, 0),
        "unrolled_10": (False, 0.0, 0, 10), "info_unrolled_5": (True, 0.0, 0, 5),
        "unrolled_10_l2": (False, 0.5, 0, 10), "infogan": (True, 0.0, 0, 0),
    }
    # One architecture: everything but the objective is shared; no attention pooling.
    shared = {tuple(sorted((k, v) for k, v in c.to_dict().items()
                           if k not in ("info_weight", "l2_weight", "variety_k", "unroll_steps")
                           ).__repr__()) for c in cfgs.values()}
    assert len(shared) == 1
    assert not any(c.use_social for c in cfgs.values())
    assert variant_config("infogan", base="reference").adversarial_loss == "lsgan"
    assert variant_config("infogan", encoder_size=16).encoder_size == 16
    with pytest.raises(InputError, match="cannot be overridden") as clash:
        variant_config("vanilla_gan", unroll_steps=3)
    assert clash.value.argument == "unroll_steps"
    with pytest.raises(InputError, match="unknown toy variant") as unknown:
        variant_config("wgan")
    assert unknown.value.argument == "name"
    with pytest.raises(InputError, match="unknown SocialWaysConfig fields") as field:
        variant_config("infogan", encoder_sise=16)
    assert field.value.argument == "encoder_sise"


def test_scores_of_copies_and_of_a_wrong_condition(toy):
    real, cond = toy.real_set(n_per_condition=20)
    copies = np.stack([real[cond == c] for c in range(6)])  # S_g = S_r
    ev = score_samples(fake=copies, real=real, real_condition=cond)
    # Every sample's nearest neighbour is its exact copy in the other set: 0 % accuracy, EMD 0.
    assert ev.nn_acc == 0.0 and ev.emd == pytest.approx(0.0, abs=1e-12)
    assert ev.metric == "mean_euclidean_m"
    # The futures of condition c + 1 as samples for c: far from every real one.
    shifted = np.roll(copies, 1, axis=0)
    ev = score_samples(fake=shifted, real=real, real_condition=cond)
    assert ev.nn_acc == 1.0 and ev.nn_acc_real == 1.0 and ev.nn_acc_fake == 1.0
    # Consecutive conditions are 60 deg apart: endpoints at radii 0.5 and
    # 0.25 are >= 2 r sin(22 deg) apart.
    assert min(ev.emd_per_condition) > 0.25 * 2 * math.sin(math.radians(22))
    assert len(ev.nn_acc_per_condition) == 6


def test_eval_and_snapshot_iterations():
    assert eval_iterations(10, 4) == [0, 4, 8, 10]
    assert snapshot_iterations(100, 10, n=4) == [10, 40, 70, 100]
    assert snapshot_iterations(4, 2, n=4) == [2, 4]
    with pytest.raises(InputError):
        eval_iterations(0, 2)


def test_l2_gan_training_improves_emd_and_is_seeded(toy):
    cfg = variant_config("l2_gan")
    seen = []
    run = train_toy(cfg, toy, iterations=200, eval_every=100, seed=0, on_eval=seen.append)
    assert [e.iteration for e in run.evals] == [0, 100, 200] and seen == run.evals
    first, last = run.evals[0], run.evals[-1]
    assert all(np.isfinite([e.nn_acc, e.emd]).all() for e in run.evals)
    # From a generator that ignores the data to one near the modes' mean: EMD at least halves.
    assert last.emd < 0.5 * first.emd
    assert run.samples[200].shape == (6, 20, 2, 2)
    again = train_toy(cfg, toy, iterations=20, eval_every=10, seed=0)
    twice = train_toy(cfg, toy, iterations=20, eval_every=10, seed=0)
    other = train_toy(cfg, toy, iterations=20, eval_every=10, seed=1)
    assert again.evals == twice.evals
    np.testing.assert_array_equal(again.samples[20], twice.samples[20])
    assert again.evals[-1].emd != other.evals[-1].emd


def test_every_variant_trains_to_finite_metrics(toy):
    for v in TOY_VARIANTS:
        run = train_toy(variant_config(v), toy, iterations=2, eval_every=2, seed=0)
        assert all(math.isfinite(x)
                   for e in run.evals for x in (e.nn_acc, e.emd, *e.emd_per_condition))
        assert run.losses and all(math.isfinite(x) for x in run.losses[-1].values())


def test_model_and_toy_must_agree(toy):
    with pytest.raises(InputError, match="steps"):
        train_toy(variant_config("infogan", n_pred=3), toy, iterations=1, eval_every=1)


def test_figures_and_summary_table(toy):
    fig = plot_toy(toy)
    assert len(fig.axes) == 1
    s = np.zeros((6, 20, 2, 2))
    fig = plot_toy_samples(toy, {"vanilla_gan": {10: s, 20: s}, "infogan": {10: s, 20: s}})
    assert len(fig.axes) == 4
    curves = pd.DataFrame({"variant": ["a"] * 4 + ["b"] * 4, "seed": [0, 0, 1, 1] * 2,
                           "iteration": [0, 10] * 4, "nn_acc": [1, .9, 1, .7, 1, 1, 1, .8],
                           "emd": [.4, .2, .4, .1, .4, .3, .4, .3]})
    fig = plot_toy_curves(curves)
    assert len(fig.axes) == 2 and len(fig.axes[0].lines) == 3  # two variants + the 50 % line
    table = summary_table(curves).set_index("variant")
    assert table.at["a", "nn_acc_mean"] == pytest.approx(0.8)
    assert table.at["b", "emd_mean"] == pytest.approx(0.3)
    assert table.at["a", "iteration"] == 10
