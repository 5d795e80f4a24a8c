"""Imputation on a real HERMES bi-directional frame, end to end with the real ties and sensing."""

from pathlib import Path

import numpy as np
import pytest

from crowdkit.imputation.baselines import impute_pcf, learn_pcf_prior
from crowdkit.imputation.evaluation import occupancy_map, occupancy_mse
from crowdkit.imputation.sampling import ImputationParams, impute_crowd
from crowdkit.metrics.density import local_density

DATA = Path(__file__).resolve().parents[2] / "datasets" / "hermes" / "corridor_bidirectional"


@pytest.fixture(scope="module")
def scene():
    from crowdkit.io import read_trajectories
    from crowdkit.sensing.blindspot import blind_spot_grid, window_grid
    from crowdkit.sensing.lidar import lidar_scan
    from crowdkit.ties.communities import find_communities, strong_pairs
    from crowdkit.ties.histogram import learn_histograms
    from crowdkit.ties.ties import compute_ties

    df = read_trajectories(DATA / "bo-360-050-050.txt", format="hermes_txt")
    frames = np.sort(df["frame"].unique())
    n_train = int(round(0.7 * frames.size))
    train = df[df["frame"].isin(frames[:n_train])]
    hist = learn_histograms(train, train_fraction=1.0)
    test = df[df["frame"].isin(frames[n_train:])]
    f = int(test.groupby("frame").size().idxmax())          # the densest test frame
    fr = df[df["frame"] == f]
    ids, xy = fr["agent_id"].to_numpy(), fr[["x", "y"]].to_numpy()
    v = np.nan_to_num(fr[["vx", "vy"]].to_numpy())
    robot = int(np.argmax(ids))                              # a test agent becomes the robot
    others = np.delete(np.arange(len(ids)), robot)
    scan = lidar_scan(origin=xy[robot], heading=float(np.arctan2(v[robot, 1], v[robot, 0])),
                      centers=xy[others])
    seen = np.bincount(scan.hit_kind[scan.hit_kind >= 0], minlength=others.size) > 0
    grid = window_grid(origin=xy[robot])
    ties = compute_ties(df[df["frame"].between(f - 32, f)], frames=[f])
    com = find_communities(agent_ids=ids, strong_pairs=strong_pairs(ties, frame=f))
    train_frames = [g[["x", "y"]].to_numpy() for _, g in train.groupby("frame")]
    return dict(grid=grid, blind=blind_spot_grid(scan=scan, grid=grid), hist=hist, xy=xy, v=v,
                robot=robot, det=others[seen], hidden=others[~seen], com=com,
                pcf=learn_pcf_prior(frames=train_frames[::8]))


def test_real_frame_imputation_keeps_its_guarantees(scene):
    s = scene
    assert s["hidden"].size > 0 and s["blind"].any() and not s["blind"].all()
    det, r = s["det"], s["robot"]
    for params in (ImputationParams(), ImputationParams(stop_rule="n_tries", n_hypotheses=1,
                                                        rejection="distance", draw_region="grid")):
        hyps = impute_crowd(grid=s["grid"], blind=s["blind"], robot_xy=s["xy"][r],
                            robot_v=s["v"][r], agents_xy=s["xy"][det], agents_v=s["v"][det],
                            community=s["com"][det], histograms=s["hist"], params=params,
                            seed=0, robot_community=int(s["com"][r]))
        assert len(hyps) == params.n_hypotheses
        assert np.all(hyps[0].q[~s["blind"]] == 0)
        for h in hyps:
            assert len(h.positions) > 0
            iy, ix, inside = s["grid"].cell_of(h.positions)
            assert inside.all() and s["blind"][iy, ix].all()
            pts = np.vstack([s["xy"][r], s["xy"][det], h.positions])
            d = np.hypot(*(pts[:, None] - pts[None]).transpose(2, 0, 1))
            np.fill_diagonal(d, np.inf)
            assert d.min() >= 0.5
            truth = occupancy_map(grid=s["grid"], agents_xy=s["xy"])
            pred = occupancy_map(grid=s["grid"], agents_xy=pts)
            assert np.isfinite(occupancy_mse(truth=truth, predicted=pred))


def test_real_frame_pcf_and_density(scene):
    s = scene
    known = np.vstack([s["xy"][s["robot"]], s["xy"][s["det"]]])
    v = impute_pcf(grid=s["grid"], blind=s["blind"], known_xy=known, prior=s["pcf"], seed=1)
    iy, ix, inside = s["grid"].cell_of(v)
    assert inside.all() and s["blind"][iy, ix].all()
    assert len(known) + len(v) <= s["pcf"].counts.max()
    rho = local_density(at_xy=s["xy"][s["robot"]], agents_xy=np.delete(s["xy"], s["robot"], 0))
    assert rho > 0
