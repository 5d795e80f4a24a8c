"""The imputation protocol (crowdkit.imputation.protocol): floor, density, prior, spacing, counts,
per-frame parameters and one real HERMES robot-frame scored end to end."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from crowdkit.errors import InputError
from crowdkit.grid import Grid
from crowdkit.imputation.knowledge import ground_truth_frames
from crowdkit.imputation.protocol import (
    Calibration,
    ProtocolParams,
    WalkableFloor,
    calibrate,
    evaluate_robot_frame,
    expected_count,
    frame_params,
    frame_seed,
    kernel_occupancy,
    mean_density,
    prior_occupancy,
    robot_schedule,
    rsa_separation_m,
    walkable_floor,
)
from crowdkit.imputation.sampling import ImputationParams
from crowdkit.sensing.robot import LidarSensor

HERMES = (Path(__file__).resolve().parents[2] / "datasets" / "hermes" / "corridor_bidirectional"
          / "bo-360-050-050.txt")


# ------------------------------------------------------------------ floor
def test_walkable_floor_is_the_disk_dilation_of_occupied_cells():
    grid = Grid(0.0, 0.0, 20, 20, cells_per_m=4.0)
    floor = walkable_floor(grid=grid, points_xy=[[2.6, 2.6]], margin_m=0.5)  # cell (10, 10)
    assert floor.mask.sum() == 13           # radius 2 cells: the 13 lattice points of the disk
    assert floor.mask[10, 10] and floor.mask[10, 12] and floor.mask[12, 10]
    assert not floor.mask[12, 12] and not floor.mask[10, 13]
    assert walkable_floor(grid=grid, points_xy=[[2.6, 2.6]], margin_m=0.0).mask.sum() == 1
    assert not walkable_floor(grid=grid, points_xy=[[-3.0, 1.0]], margin_m=1.0).mask.any()


def test_floor_on_a_window_slices_and_pads_with_not_walkable():
    grid = Grid(0.0, 0.0, 8, 6, cells_per_m=2.0)
    mask = np.arange(48).reshape(6, 8) % 3 == 0
    floor = WalkableFloor(grid, mask)
    inner = floor.on(Grid(1.0, 0.5, 3, 2, cells_per_m=2.0))   # offset 2 columns, 1 row
    np.testing.assert_array_equal(inner, mask[1:3, 2:5])
    half_out = floor.on(Grid(-1.0, 2.0, 4, 3, cells_per_m=2.0))
    assert not half_out[:, :2].any() and not half_out[2].any()   # left of and above the floor
    np.testing.assert_array_equal(half_out[:2, 2:], mask[4:6, 0:2])
    assert not floor.on(Grid(10.0, 10.0, 2, 2, cells_per_m=2.0)).any()
    with pytest.raises(InputError) as err:
        floor.on(Grid(0.0, 0.0, 2, 2, cells_per_m=8.0))
    assert err.value.argument == "window"


# ------------------------------------------------------------------ density, prior, spacing
def test_mean_density_counts_others_within_the_radius():
    # two pedestrians 1 m apart (each sees one other within 2 m), a third 10 m away (none)
    frames = [np.array([[0.0, 0.0], [1.0, 0.0], [10.0, 0.0]]), np.empty((0, 2))]
    rho = mean_density(frames, radius_m=2.0)
    assert rho == pytest.approx((2 / 3) / (np.pi * 4.0))
    assert mean_density([np.array([[0.0, 0.0]])]) == 0.0
    with pytest.raises(InputError):
        mean_density(frames, radius_m=0.0)


def test_prior_occupancy_is_density_times_body_area_capped_at_one():
    assert prior_occupancy(1.0, body_radius_m=0.25) == pytest.approx(np.pi / 16)
    assert prior_occupancy(100.0, body_radius_m=0.25) == 1.0
    assert prior_occupancy(0.0, body_radius_m=0.25) == 0.0
    with pytest.raises(InputError) as err:
        prior_occupancy(1.0, body_radius_m=0.0)
    assert err.value.argument == "body_radius_m"


def test_rsa_separation_jams_at_coverage_0547():
    for rho in (0.1, 0.5, 2.0):
        d = rsa_separation_m(rho)
        assert rho * np.pi * (d / 2) ** 2 == pytest.approx(0.547)
    assert np.isfinite(rsa_separation_m(0.0))


def test_expected_count_is_density_times_blind_area_within_r_nav():
    grid = Grid(-5.0, -5.0, 40, 40, cells_per_m=4.0)        # 10 m x 10 m, cells 0.25 m
    blind = np.ones(grid.shape, bool)
    n = expected_count(grid=grid, blind=blind, robot_xy=(0.0, 0.0), r_nav_m=2.0, rho_bar=1.0)
    assert abs(n - np.pi * 4.0) < 0.6                      # the disk's area in whole cells
    blind[:, :20] = False                                  # only the half x > 0 is blind
    half = expected_count(grid=grid, blind=blind, robot_xy=(0.0, 0.0), r_nav_m=2.0, rho_bar=1.0)
    assert abs(half - n / 2) <= 1
    assert expected_count(grid=grid, blind=blind, robot_xy=(0.0, 0.0), r_nav_m=2.0,
                          rho_bar=0.0) == 0


# ------------------------------------------------------------------ parameters
def test_protocol_params_name_the_bad_field():
    for field, value in (("every_s", 0.0), ("stop_rule", "sometimes"), ("min_separation_m", -1.0),
                         ("prior_occupancy", "maybe"), ("test_fraction", 0.0),
                         ("max_robots", -2), ("walkable_margin_m", -0.1)):
        with pytest.raises(InputError) as err:
            ProtocolParams(**{field: value})
        assert err.value.argument == field


def _calib(rho=0.5, p0=0.25, sep=1.2):
    grid = Grid(0.0, 0.0, 4, 4)
    return Calibration(grid, WalkableFloor(grid, np.ones(grid.shape, bool)), rho, p0, sep)


def test_frame_params_scale_eps_s_and_set_the_spacing_and_the_stop_rule():
    algo = ImputationParams(eps_s=0.5, min_separation_m=0.5, n_tries=12)
    out = frame_params(algo, protocol=ProtocolParams(), calibration=_calib())
    assert out.eps_s == pytest.approx(2.0) and out.min_separation_m == 1.2
    assert out.stop_rule == "eps_s"
    ref = frame_params(algo, protocol=ProtocolParams(stop_rule="n_tries"), calibration=_calib())
    assert ref.stop_rule == "n_tries" and ref.n_tries == 12
    grid = Grid(-5.0, -5.0, 80, 80)
    blind = np.ones(grid.shape, bool)
    cnt = frame_params(algo, protocol=ProtocolParams(stop_rule="expected_count"),
                       calibration=_calib(rho=1.0), grid=grid, blind=blind, robot_xy=(0.0, 0.0))
    assert cnt.stop_rule == "n_tries"
    assert cnt.n_tries == expected_count(grid=grid, blind=blind, robot_xy=(0.0, 0.0),
                                         r_nav_m=algo.r_nav_m, rho_bar=1.0) > 12
    with pytest.raises(InputError) as err:
        frame_params(algo, protocol=ProtocolParams(stop_rule="expected_count"),
                     calibration=_calib())
    assert err.value.argument == "stop_rule"


def test_frame_seed_is_deterministic_and_distinct():
    assert frame_seed(0, 7, 100) == frame_seed(0, 7, 100)
    assert len({frame_seed(0, 7, f) for f in range(50)} | {frame_seed(1, 7, 0)}) == 51


# ------------------------------------------------------------------ real HERMES robot-frame
@pytest.fixture(scope="module")
def hermes() -> pd.DataFrame:
    from crowdkit.io import read_trajectories

    return read_trajectories(HERMES, format="hermes_txt")


@pytest.fixture(scope="module")
def train(hermes):
    u = np.unique(hermes["frame"])
    return u[: int(round(0.7 * u.size))]


def test_calibration_on_hermes(hermes, train):
    protocol = ProtocolParams()
    cal = calibrate(hermes, train, protocol=protocol, body_radius_m=0.25)
    # the corridor: most of the bounding box is walkable, but not all of it
    assert 0.3 < cal.floor.mask.mean() < 1.0
    assert cal.scene.x_min_m <= hermes["x"].min() - 0.5
    assert cal.rho_bar_per_m2 > 0
    assert cal.prior_occupancy == pytest.approx(kernel_occupancy(cal.rho_bar_per_m2,
                                                                 kde_sigma_m=0.5))
    density = calibrate(hermes, train, protocol=ProtocolParams(prior_occupancy="density"),
                        body_radius_m=0.25)
    assert density.prior_occupancy == pytest.approx(prior_occupancy(cal.rho_bar_per_m2,
                                                                    body_radius_m=0.25))
    assert density.prior_occupancy < cal.prior_occupancy
    assert cal.min_separation_m == pytest.approx(rsa_separation_m(cal.rho_bar_per_m2))
    fixed = calibrate(hermes, train, protocol=ProtocolParams(min_separation_m=0.5,
                                                             prior_occupancy="none"),
                      body_radius_m=0.25)
    assert fixed.min_separation_m == 0.5 and fixed.prior_occupancy == 1.0
    assert fixed.rho_bar_per_m2 == cal.rho_bar_per_m2
    with pytest.raises(InputError):
        calibrate(hermes, [-1], protocol=protocol, body_radius_m=0.25)


def test_schedule_takes_test_robots_every_second(hermes):
    protocol = ProtocolParams(max_robots=2, max_frames_per_robot=3)
    sched = robot_schedule(hermes, protocol=protocol)
    first_seen = hermes.groupby("agent_id")["frame"].min().sort_values(kind="stable")
    test = first_seen.index.to_numpy()[int(np.floor(0.7 * first_seen.size)):]
    assert [rid for rid, _ in sched] == list(test[:2])
    for _, frames in sched:
        assert 1 <= len(frames) <= 3
        assert np.all(np.diff(frames) == 16)                # 1 s at the HERMES 16 fps


def test_one_hermes_robot_frame_scores_three_methods(hermes, train):
    from crowdkit.imputation.baselines import learn_pcf_prior
    from crowdkit.ties.communities import strong_pairs_by_frame
    from crowdkit.ties.histogram import learn_histograms
    from crowdkit.ties.ties import compute_ties

    protocol = ProtocolParams(max_robots=1, max_frames_per_robot=1)
    algo = ImputationParams(n_hypotheses=2)
    cal = calibrate(hermes, train, protocol=protocol, body_radius_m=0.25)
    part = hermes[hermes["frame"].isin(train)]
    hist = learn_histograms(part, train_fraction=1.0)
    prior = learn_pcf_prior(frames=[g[["x", "y"]].to_numpy() for _, g in part.groupby("frame")])
    (rid, frames), = robot_schedule(hermes, protocol=protocol)
    window = hermes[hermes["frame"].between(frames[0] - 32, frames[0])]
    strong = strong_pairs_by_frame(compute_ties(window, frames=[frames[0]]))
    rf, = ground_truth_frames(hermes, robot_id=rid, frames=frames, sensor=LidarSensor(),
                              strong_pairs=strong, complete={})
    assert rid not in rf.known_ids and rf.unknown.all()       # no complete window given
    res = evaluate_robot_frame(rf, calibration=cal, protocol=protocol, algorithm=algo,
                               histograms=hist, pcf_prior=prior, seed=0)
    table = pd.DataFrame(res.rows)
    assert sorted(table["method"].value_counts().items()) == [("ours", 2), ("pcf", 1),
                                                               ("vanilla_mot", 1)]
    assert table["mse"].ge(0).all() and table["n_true"].nunique() == 1
    assert res.n_occluded == table["n_true"][0] - 1 - table["n_detected"][0]
    # blind cells are only ever on the walkable floor
    assert not (res.example.blind & ~cal.floor.on(res.example.grid)).any()
    again = evaluate_robot_frame(rf, calibration=cal, protocol=protocol, algorithm=algo,
                                 histograms=hist, pcf_prior=prior, seed=0)
    assert again.rows == res.rows
    other = evaluate_robot_frame(rf, calibration=cal, protocol=protocol, algorithm=algo,
                                 histograms=hist, pcf_prior=prior, seed=1)
    assert other.rows != res.rows


def test_calibration_refuses_a_recording_whose_crowd_density_is_zero():
    from crowdkit import schema as S

    lone = pd.DataFrame({S.AGENT_ID: [1, 1, 2, 2], S.FRAME: [0, 1, 0, 1],
                         S.X: [0.0, 0.1, 20.0, 20.1], S.Y: [0.0, 0.0, 0.0, 0.0]})
    lone.attrs[S.META_SOURCE] = "two-lone-walkers.txt"
    with pytest.raises(InputError, match="two-lone-walkers.txt: no two agents"):
        calibrate(lone, [0, 1], protocol=ProtocolParams(), body_radius_m=0.25)
