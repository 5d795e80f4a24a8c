"""Scenarios, controllers and episodes run through the simulator."""

import dataclasses

import numpy as np
import pandas as pd
import pytest

from crowdkit import schema as S
from crowdkit.challenge import (
    ChallengeGrid,
    ChallengeScenario,
    DynamicWindow,
    EpisodeSpec,
    OptimalReciprocal,
    ReciprocalVelocityObstacle,
    RobotSpec,
    SocialForce,
    StraightToGoal,
    build_scenario,
    limit_velocity,
    make_controller,
    run_episode,
    run_grid,
    run_scenario,
)
from crowdkit.challenge.scenarios import crowd_policy
from crowdkit.errors import InputError
from crowdkit.io import read_parquet
from crowdkit.sim import AgentSpec, Scenario, World


def _empty_world(obstacles=(), people=(), reacts=True):
    crowd = Scenario(name="t", dt_s=0.1, end_time_s=30.0, world=World(),
                     policies={0: crowd_policy("SocialForces")},
                     agents=tuple(people), obstacles=tuple(obstacles))
    return ChallengeScenario(id="t", crowd=crowd, robot=RobotSpec(), start=(-4.0, 0.0),
                             waypoints=((4.0, 0.0),), crowd_reacts=reacts, time_limit_s=30.0)


@pytest.mark.parametrize("reacts", [True, False])
def test_straight_in_empty_world(reacts):
    spec = EpisodeSpec(layout="open", density_ppm2=0.0, crowd_reacts=reacts, time_limit_s=20.0)
    ep = run_episode(spec, StraightToGoal())
    m = ep.metrics
    assert m["success"] == 1.0
    assert m["path_ratio"] == pytest.approx(1.0, abs=1e-9)
    assert m["collisions"] == 0 and m["contact_time_s"] == 0 and m["obstacle_collisions"] == 0
    # accelerating from rest at 1 m/s² to 1 m/s costs 0.5 s over the ideal 9.5 s
    assert m["time_to_goal_s"] == pytest.approx(9.5 + 0.5, abs=0.11)
    r = ep.trajectories[ep.trajectories[S.IS_ROBOT]]
    assert np.allclose(r[S.Y], 0.0) and r[S.FRAME].iloc[0] == 0
    v = np.hypot(r[S.VX], r[S.VY]).to_numpy()
    assert v.max() <= 1.0 + 1e-12 and np.abs(np.diff(v)).max() <= 0.1 + 1e-12


@pytest.mark.parametrize("reacts", [True, False])
def test_dwa_avoids_a_pillar_that_straight_hits(reacts):
    pillar = np.array([[-0.3, -0.3], [0.3, -0.3], [0.3, 0.3], [-0.3, 0.3]])
    sc = _empty_world(obstacles=[pillar], reacts=reacts)
    hit = run_scenario(sc, StraightToGoal()).metrics
    assert hit["obstacle_collisions"] >= 1
    for c in (DynamicWindow(), ReciprocalVelocityObstacle()):
        ep = run_scenario(sc, c)
        m = ep.metrics
        assert m["success"] == 1.0 and m["obstacle_collisions"] == 0, c.name
        r = ep.trajectories[ep.trajectories[S.IS_ROBOT]]
        near = r[np.abs(r[S.X]) < 0.3]
        assert (np.abs(near[S.Y]) > 0.3 + 0.35).all()  # passed beside the pillar, not through
        assert 1.0 < m["path_ratio"] < 1.3


def test_metrics_have_the_same_columns_in_the_same_order_whatever_the_outcome():
    # a table of episodes takes its column order from its first row (workers finish in any order)
    spec = EpisodeSpec(layout="open", density_ppm2=0.0, time_limit_s=20.0)
    done = run_episode(spec, StraightToGoal()).metrics
    late = run_episode(dataclasses.replace(spec, time_limit_s=3.0), StraightToGoal()).metrics
    assert done["outcome"] == "success" and late["outcome"] == "timeout"
    assert list(done) == list(late)


def test_controllers_avoid_a_standing_person():
    person = AgentSpec(position=(0.0, 0.05), goal=None, id=1, radius_m=0.24)
    sc = _empty_world(people=[person])
    assert run_scenario(sc, StraightToGoal()).metrics["collisions"] >= 1  # pushes the person
    for c in (DynamicWindow(), ReciprocalVelocityObstacle()):
        m = run_scenario(sc, c).metrics
        assert m["success"] == 1.0 and m["collisions"] == 0 and m["min_distance_m"] > 0, c.name


def test_social_force_does_not_push_into_a_standing_person():
    # the goal term outweighs the person's repulsion at contact (τ = 0.25 s, A = 3 m/s²): the
    # braking bound on the speed towards a standing person lets the robot slide past instead
    sc = _empty_world(people=[AgentSpec(position=(0.0, 0.05), goal=None, id=1, radius_m=0.24)])
    m = run_scenario(sc, SocialForce()).metrics
    assert m["success"] == 1.0 and m["collisions"] == 0 and m["min_distance_m"] > 0.04
    assert run_scenario(sc, SocialForce(standing_mps=0.0)).metrics["outcome"] == "collision"


def test_limit_velocity():
    v = limit_velocity([3.0, 0.0], v_current=[0.0, 0.0], max_speed_mps=1.0, max_accel_mps2=1.0,
                       dt_s=0.1)
    assert np.allclose(v, [0.1, 0.0])
    v = limit_velocity([0.0, 3.0], v_current=[0.0, 0.95], max_speed_mps=1.0, max_accel_mps2=1.0,
                       dt_s=0.1)
    assert np.allclose(v, [0.0, 1.0])
    assert np.allclose(limit_velocity([np.nan, 0], v_current=[0.05, 0], max_speed_mps=1,
                                      max_accel_mps2=1, dt_s=0.1), 0.0)


def test_scenarios_density_flow_and_corridor():
    sc = build_scenario(EpisodeSpec(layout="open", flow="facing", density_ppm2=1.0))
    people = sc.crowd.agents
    assert len(people) == 96  # rho · 12 m · 8 m
    d = np.array([np.subtract(a.goal, a.position) for a in people])
    assert np.allclose(d[:, 1], 0) and (d[:, 0] < 0).all()  # towards the robot, which goes +x
    xy = np.array([a.position for a in people])
    gap = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) + np.eye(len(xy)) * 9
    assert gap.min() >= 2 * 0.24  # nobody starts overlapping
    assert (np.hypot(*(xy - sc.start).T) > 1.0).all()
    cr = build_scenario(EpisodeSpec(layout="open", flow="crossing", density_ppm2=0.5)).crowd.agents
    assert all(a.goal[1] > a.position[1] and abs(a.goal[0] - a.position[0]) < 1e-9 for a in cr)
    cor = build_scenario(EpisodeSpec(layout="s_corridor", flow="same", density_ppm2=0.5))
    assert cor.reference_length_m == pytest.approx(10 + 8 / 3 + 10 + 8 / 3 + 10 - 0.5)
    walking = [a for a in cor.crowd.agents if a.goal is not None]
    assert all(a.remove_at_goal for a in walking)
    assert sum(a.start_time_s > 0 for a in walking) > 0  # newcomers keep the density
    pos = np.array([a.position for a in walking])
    assert (np.abs(pos[:, 0]) <= 6).all() and (np.abs(pos[:, 1]) <= 4).all()
    assert sum(a.goal is None for a in cor.crowd.agents) == 2  # standing people
    # same seed, same scenario; another seed, another crowd
    a = build_scenario(EpisodeSpec(seed=3)).crowd.agents
    assert a == build_scenario(EpisodeSpec(seed=3)).crowd.agents
    assert a != build_scenario(EpisodeSpec(seed=4)).crowd.agents


def test_grid_and_spec_validation():
    full = ChallengeGrid.full().episodes()
    assert len(full) == 160 and len({e.id for e in full}) == 160
    assert len(ChallengeGrid().episodes()) == 16
    with pytest.raises(InputError, match="layout"):
        EpisodeSpec(layout="maze")
    with pytest.raises(InputError, match="unknown crowd policy"):
        EpisodeSpec(policy="NoSuchPolicy")
    with pytest.raises(InputError, match="density"):
        EpisodeSpec(density_ppm2=-1)
    with pytest.raises(InputError, match="crowd_max_neighbors"):
        EpisodeSpec(crowd_max_neighbors=2.5)
    for k in (0, 10):  # every neighbour in range (UMANS's ORCA) or RVO2's k nearest
        (orca,) = build_scenario(EpisodeSpec(crowd_max_neighbors=k)).crowd.policies[0].costs
        assert orca.maxNeighbors == k
    with pytest.raises(InputError, match="RobotSpec"):
        RobotSpec(max_speed_mps=0)
    with pytest.raises(InputError, match="Controller"):
        run_episode(EpisodeSpec(), lambda obs: (0, 0))


def test_crowd_reaction_switch():
    spec = EpisodeSpec(layout="open", flow="facing", density_ppm2=0.5, time_limit_s=12.0)
    blind = run_episode(dataclasses.replace(spec, crowd_reacts=False), StraightToGoal()).metrics
    assert blind["crowd_speed_loss_mps"] == 0 and blind["crowd_extra_path_m"] == 0
    seen = run_episode(spec, StraightToGoal()).metrics
    assert seen["crowd_speed_loss_mps"] != 0 and seen["crowd_extra_path_m"] != 0


def _frames_equal(a: pd.DataFrame, b: pd.DataFrame):
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert a.attrs == b.attrs


def test_same_seed_same_dataset_serial_and_parallel(tmp_path):
    specs = [EpisodeSpec(layout="open", flow="random", density_ppm2=0.5, time_limit_s=4.0),
             EpisodeSpec(layout="s_corridor", flow="facing", density_ppm2=0.5, time_limit_s=4.0,
                         seed=1)]
    ctrls = [DynamicWindow(), ReciprocalVelocityObstacle()]
    t1 = run_grid(specs, ctrls, workers=1, out_dir=tmp_path / "a", lidar_every=20)
    t2 = run_grid(specs, ctrls, workers=2, out_dir=tmp_path / "b", lidar_every=20)
    assert list(t1["episode"]) == sorted(t1["episode"]) and len(t1) == 4
    pd.testing.assert_frame_equal(t1.drop(columns="wall_time_s"), t2.drop(columns="wall_time_s"),
                                  check_exact=True)
    for eid in t1["episode"]:
        a, b = (read_parquet(tmp_path / "a" / f"{eid}.parquet"),
                read_parquet(tmp_path / "b" / f"{eid}.parquet"))
        _frames_equal(a, b)
        S.validate_trajectories(a)
        assert a[S.IS_ROBOT].dtype == bool and a[S.IS_ROBOT].sum() == a[S.FRAME].nunique()
        assert (a[S.DATASET] == "challenge").all() and a.attrs["dt_s"] == 0.1
        sa = np.load(tmp_path / "a" / f"{eid}.lidar.npz")
        sb = np.load(tmp_path / "b" / f"{eid}.lidar.npz")
        n_frames = a[S.FRAME].nunique()
        assert sa["ranges"].shape == (-(-n_frames // 20), 720)  # every 20th frame
        assert np.array_equal(sa["ranges"], sb["ranges"])
    # a rerun of one episode gives the same table
    _frames_equal(run_episode(specs[1], ctrls[0]).trajectories,
                  run_episode(specs[1], ctrls[0]).trajectories)


def test_grid_from_config_like_values():
    g = ChallengeGrid(densities=[0.5], flows=["facing"], layouts=["open"], seeds=[0, 1],
                      robot={"radius_m": 0.3})
    specs = g.episodes()
    assert len(specs) == 2 and specs[0].robot == RobotSpec(radius_m=0.3)
    assert hash(g) == hash(ChallengeGrid(densities=(0.5,), flows=("facing",), layouts=("open",),
                                         seeds=(0, 1), robot=RobotSpec(radius_m=0.3)))


def test_run_grid_refuses_bad_arguments():
    spec = [EpisodeSpec(time_limit_s=1.0)]
    with pytest.raises(InputError, match="workers"):
        run_grid(spec, [StraightToGoal()], workers=0)
    with pytest.raises(InputError, match="distinct"):
        run_grid(spec, [StraightToGoal(), StraightToGoal()])
    with pytest.raises(InputError, match="mp_context"):
        run_grid(spec, [StraightToGoal()], workers=2, mp_context="fork")
    with pytest.raises(InputError, match="unknown controller"):
        from crowdkit.challenge import make_controller
        make_controller("teleport")



def test_orca_keeps_off_a_wall_it_approaches_at_a_slant():
    # the goal lies past the end of a wall the straight line meets at 20°: the edge's nearest
    # point alone (the old obstacle model) never enters the velocity obstacle until contact
    wall = np.array([[-5.0, 0.6], [0.5, 0.6]])
    crowd = Scenario(name="t", dt_s=0.1, end_time_s=30.0, world=World(),
                     policies={0: crowd_policy("SocialForces")}, agents=(), obstacles=(wall,))
    sc = ChallengeScenario(id="t", crowd=crowd, robot=RobotSpec(), start=(-4.0, 0.0),
                           waypoints=((3.0, 2.5),), crowd_reacts=True, time_limit_s=30.0)
    assert run_scenario(sc, StraightToGoal()).metrics["obstacle_collisions"] >= 1
    for c in (OptimalReciprocal(), SocialForce()):
        m = run_scenario(sc, c).metrics
        assert m["success"] == 1.0 and m["obstacle_collisions"] == 0, (c.name, m["outcome"])


def test_s_corridor_path_clears_pillars_and_standing_people():
    # an empty corridor (only the two standing people): every controller, the blind one too,
    # follows the waypoints to the goal within the time limit
    spec = EpisodeSpec(layout="s_corridor", density_ppm2=0.0, policy="SocialForces")
    for name in ("straight", "orca"):
        m = run_episode(spec, make_controller(name)).metrics
        assert m["outcome"] == "success" and m["time_to_goal_s"] < m["time_limit_s"] / 2, name
