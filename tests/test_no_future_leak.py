"""No input feature may depend on positions after the last observed step.

Each check perturbs everything *after* a cut (the future of a prediction window, or the frames
after a time t of a recording), recomputes the feature, and asserts that what is defined up to
the cut is bit-identical. The first test shows the checker fails on a deliberately leaking
feature (a central-difference velocity, the Trajectron++ bug), so a pass means something.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from crowdkit import io, schema as S
from crowdkit.prediction import (
    build_windows,
    constant_velocity,
    constant_velocity_samples,
    linear_fit,
    neighbour_index,
    observed_states,
)
from crowdkit.ties import compute_ties

RNG = np.random.default_rng(7)


def assert_past_only(feature, obs: np.ndarray, fut: np.ndarray) -> None:
    """feature(obs, fut) must not change when only fut changes."""
    before = feature(obs, fut)
    noisy = fut + RNG.normal(0.0, 1.0, fut.shape)
    after = feature(obs, noisy)
    for a, b in zip(np.atleast_1d(before), np.atleast_1d(after)) if isinstance(before, tuple) \
            else [(before, after)]:
        np.testing.assert_array_equal(a, b, err_msg="feature changed when only the future did")


@pytest.fixture(scope="module")
def windows(data_dir):
    table = io.read_trajectories(data_dir / "eth_ucy_sgan/all_data/crowds_zara01.txt",
                                 format="sgan_txt")
    ws = build_windows(table)
    return ws.subset(ws.group < ws.group[400])


def _central_difference(obs, fut):
    """A leaking velocity: (p_{k+1} - p_{k-1}) / 2dt at the last observed step."""
    traj = np.concatenate([obs, fut], axis=1)
    k = obs.shape[1] - 1
    return (traj[:, k + 1] - traj[:, k - 1]) / 0.8


def test_the_checker_catches_a_leaking_feature(windows):
    with pytest.raises(AssertionError, match="only the future"):
        assert_past_only(_central_difference, windows.obs, windows.fut)


def test_observed_states_use_the_past_only(windows):
    assert_past_only(lambda o, f: observed_states(o, dt_s=0.4), windows.obs, windows.fut)


@pytest.mark.parametrize("baseline", [
    lambda o, f: constant_velocity(o, n_pred=f.shape[1]),
    lambda o, f: constant_velocity_samples(o, n_pred=f.shape[1], k=5, seed=0),
    lambda o, f: linear_fit(o, n_pred=f.shape[1]),
])
def test_baselines_use_the_past_only(windows, baseline):
    assert_past_only(baseline, windows.obs, windows.fut)


@pytest.mark.parametrize("changes", [{}, {"frame": "heading", "residual": True, "variety_k": 8},
                                     {"frame": "heading", "residual": True, "anchors": 5,
                                      "anchor_bins": 2},
                                     {"frame": "heading", "residual": True, "anchors": 5,
                                      "anchor_bins": 2, "anchor_head": "history",
                                      "anchor_select": "cover"},
                                     {"frame": "heading", "residual": True, "anchors": 5,
                                      "anchor_bins": 2, "anchor_head": "history",
                                      "anchor_neighbours": 3, "anchor_select": "cover"}])
def test_social_ways_inputs_and_samples_use_the_past_only(windows, changes):
    """Every model input (states, heading frame, neighbours, social features, and with anchors the
    speed bin, the anchor probabilities and their allocation to samples) through the generator's
    output, for the D4.3 world-frame inputs, the variety recipe and the anchors recipe (its
    anchor head on [h, s] with the quantile allocation, and on the observation's own features with
    the cover, also with its nearest neighbours')."""
    import dataclasses

    import torch

    from crowdkit.prediction import fit_anchors
    from crowdkit.prediction.socialways import SocialWays, SocialWaysConfig
    from crowdkit.prediction.train import predict

    torch.manual_seed(0)
    model = SocialWays(SocialWaysConfig(**changes))
    if changes.get("anchors"):  # fitted once, on "training" windows
        fitted = fit_anchors(windows.obs, windows.fut, k=5, n_bins=2, seed=0)
        model.generator.set_anchors(fitted.edges, fitted.anchors, fitted.counts)
    if changes.get("anchor_head") == "history":
        model.generator.set_history_scale(torch.as_tensor(windows.obs, dtype=torch.float32),
                                          torch.as_tensor(neighbour_index(windows.group)))

    def samples(obs, fut):
        return predict(model, dataclasses.replace(windows, obs=obs, fut=fut), k=3, seed=1)

    assert_past_only(samples, windows.obs, windows.fut)


def test_anchor_predictions_use_the_past_only(windows):
    from crowdkit.prediction import fit_anchors

    # fitted once, on "training"
    anchors = fit_anchors(windows.obs, windows.fut, k=5, n_bins=2, seed=0)
    assert_past_only(lambda o, f: anchors.predict(o), windows.obs, windows.fut)


def _cut(table: pd.DataFrame, t_cut: float, *, perturb: bool) -> pd.DataFrame:
    out = table.copy()
    later = out[S.T] > t_cut
    if perturb:
        out.loc[later, S.X] += RNG.normal(0.0, 0.5, later.sum())
        out.loc[later, S.Y] += RNG.normal(0.0, 0.5, later.sum())
    out.attrs = dict(table.attrs)
    return out


@pytest.fixture(scope="module")
def hermes(data_dir):
    return io.read_trajectories(data_dir / "hermes/corridor_unidirectional/uo-050-180-180.txt",
                                format="hermes_txt")


def test_backward_velocities_use_the_past_only(hermes):
    t_cut = float(hermes[S.T].median())
    a = S.backward_velocities(_cut(hermes, t_cut, perturb=False))
    b = S.backward_velocities(_cut(hermes, t_cut, perturb=True))
    early = a[S.T] <= t_cut
    np.testing.assert_array_equal(a.loc[early, [S.VX, S.VY]], b.loc[early, [S.VX, S.VY]])


def test_reader_velocities_use_the_past_only(hermes, data_dir, tmp_path):
    """The reader's velocities at t <= t_cut are unchanged when later rows of the file change."""
    src = data_dir / "hermes/corridor_unidirectional/uo-050-180-180.txt"
    lines = src.read_bytes().splitlines(keepends=True)
    frames = np.array([int(ln.split()[1]) for ln in lines])
    f_cut = int(np.median(frames))
    changed = []
    for ln, f in zip(lines, frames):
        if f > f_cut:
            c = ln.split()
            c[2] = f"{float(c[2]) + 30.0:.3f}".encode()  # 30 cm to the side
            ln = b" ".join(c) + b"\r\n"
        changed.append(ln)
    path = tmp_path / "perturbed.txt"
    path.write_bytes(b"".join(changed))
    b = io.read_trajectories(path, format="hermes_txt")
    early = hermes[S.FRAME] <= f_cut
    np.testing.assert_array_equal(hermes.loc[early, [S.VX, S.VY]].to_numpy(),
                                  b.loc[b[S.FRAME] <= f_cut, [S.VX, S.VY]].to_numpy())


def test_eth_file_velocities_do_leak_and_backward_ones_do_not(data_dir):
    """The ETH obsmat's own velocities are central differences (documented in crowdkit.io);
    ``velocities="backward"`` is the past-only choice for prediction inputs."""
    path = data_dir / "eth/seq_eth/obsmat.txt"
    file_v = io.read_trajectories(path, format="eth_obsmat")
    back_v = io.read_trajectories(path, format="eth_obsmat", velocities="backward")
    g = back_v.groupby(S.AGENT_ID)
    central = (g[S.X].shift(-1) - g[S.X].shift(1)) / (g[S.T].shift(-1) - g[S.T].shift(1))
    matches = np.isclose(file_v[S.VX], central, atol=1e-3)
    assert matches.mean() > 0.5  # the file's velocities use the next position
    assert not np.isclose(back_v[S.VX], central, atol=1e-3)[np.isfinite(central)].all()


def test_ties_at_a_frame_use_the_past_only(hermes):
    frames = np.sort(hermes[S.FRAME].unique())
    f_cut = int(frames[len(frames) // 2])
    t_cut = float(hermes.loc[hermes[S.FRAME] == f_cut, S.T].iloc[0])
    a = compute_ties(S.backward_velocities(_cut(hermes, t_cut, perturb=False)), frames=[f_cut])
    b = compute_ties(S.backward_velocities(_cut(hermes, t_cut, perturb=True)), frames=[f_cut])
    assert len(a) > 0
    pd.testing.assert_frame_equal(a, b)
