"""A generated challenge episode goes unchanged through ties, sensing and imputation."""

import numpy as np

from crowdkit.challenge import EpisodeSpec, StraightToGoal, run_episode
from crowdkit.imputation.sampling import ImputationParams, impute_crowd
from crowdkit.sensing.blindspot import blind_spot_grid, window_grid
from crowdkit.sensing.lidar import lidar_scan
from crowdkit.ties.communities import find_communities, strong_pairs
from crowdkit.ties.histogram import learn_histograms
from crowdkit.ties.ties import compute_ties


def test_ties_and_imputation_on_a_generated_episode():
    spec = EpisodeSpec(layout="open", flow="same", density_ppm2=1.0, time_limit_s=8.0)
    df = run_episode(spec, StraightToGoal()).trajectories
    ties = compute_ties(df)
    assert {"strong", "absent"} <= set(ties["tie"].astype(str))  # walkers side by side and not
    hist = learn_histograms(df, train_fraction=0.7)
    f = int(df["frame"].max()) - 5
    fr = df[df["frame"] == f]
    rob = fr[fr["is_robot"]].iloc[0]
    ppl = fr[~fr["is_robot"]]
    xy, v = ppl[["x", "y"]].to_numpy(), np.nan_to_num(ppl[["vx", "vy"]].to_numpy())
    r_xy, r_v = rob[["x", "y"]].to_numpy(float), rob[["vx", "vy"]].to_numpy(float)
    scan = lidar_scan(origin=r_xy, heading=float(np.arctan2(r_v[1], r_v[0])), centers=xy)
    seen = np.bincount(scan.hit_kind[scan.hit_kind >= 0], minlength=len(xy)) > 0
    assert seen.any() and not seen.all()  # the crowd occludes itself
    grid = window_grid(origin=r_xy)
    blind = blind_spot_grid(scan=scan, grid=grid)
    ids = np.r_[int(rob["agent_id"]), ppl["agent_id"].to_numpy()]
    com = find_communities(agent_ids=ids, strong_pairs=strong_pairs(compute_ties(
        df[df["frame"].between(f - 10, f)], frames=[f]), frame=f))
    det = np.flatnonzero(seen)
    hyps = impute_crowd(grid=grid, blind=blind, robot_xy=r_xy, robot_v=r_v, agents_xy=xy[det],
                        agents_v=v[det], community=com[1:][det], histograms=hist,
                        params=ImputationParams(), seed=0, robot_community=int(com[0]))
    assert len(hyps) == ImputationParams().n_hypotheses
    for h in hyps:
        iy, ix, inside = grid.cell_of(h.positions)
        assert inside.all() and blind[iy, ix].all()
