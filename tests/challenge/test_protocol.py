"""The calibrated protocol: CrowdNav's circle crossing, the robot-free crowd, the RVO fallbacks."""

import dataclasses

import numpy as np
import pytest

from crowdkit import schema as S
from crowdkit.challenge import (
    ChallengeGrid,
    DynamicWindow,
    EpisodeSpec,
    Observation,
    OptimalReciprocal,
    ReciprocalVelocityObstacle,
    RobotSpec,
    SocialForce,
    StraightToGoal,
    build_scenario,
    limit_velocity,
    outcome_table,
    robot_free_crowd,
    run_grid,
    run_scenario,
)
from crowdkit.challenge.scenarios import PERSON_RADIUS_M, crowd_policy
from crowdkit.geometry import polygon_edges, seg_dist
from crowdkit.sim import Simulation

CROWDNAV_ROBOT = RobotSpec(radius_m=0.3, max_speed_mps=1.0, max_accel_mps2=float("inf"),
                           goal_tolerance_m=0.3)


def _circle(n_seeds, visible):
    """CrowdNav's circle crossing as its code runs it (crowdnav_circle's settings)."""
    return ChallengeGrid(densities=[0.0], flows=["opposite"], layouts=["circle"], n_seeds=n_seeds,
                         policy="ORCA", crowd_reacts=visible, time_limit_s=24.0, dt_s=0.25,
                         time_convention="steps", robot=CROWDNAV_ROBOT)


def test_crowdnav_circle_calibration():
    # Chen et al. 2019 (CRI, Table I), ORCA robot, invisible robot: success 0.43, collision 0.57,
    # time 10.86 s. Over CrowdNav's 500 test cases ours gives 10.86 s (crowdnav_circle), over
    # cases 0-119 success 0.52 and 11.02 s: the time band holds the published time and leaves
    # out a 0.4 s offset either way (without the 1 m slow-down the time drops by about that
    # much); the success band is ±2.4 standard errors of 120 episodes around 0.43, and the
    # blind straight-to-goal robot is far below
    tab = outcome_table(run_grid(_circle(120, False), [OptimalReciprocal(goal_slowdown_m=1.0),
                                                       StraightToGoal()]))
    orca, straight = tab.loc["orca"], tab.loc["straight"]
    assert 0.32 <= orca["success"] <= 0.54
    assert orca["success"] + orca["collision"] >= 0.98  # almost no timeouts
    assert 10.80 <= orca["time_to_goal_s"] <= 11.25
    assert straight["success"] <= 0.1
    assert np.allclose(
        tab[["success", "collision", "obstacle_collision", "timeout"]].sum(axis=1), 1)


def test_circle_scenario_is_crowdnavs():
    sc = build_scenario(EpisodeSpec(layout="circle", flow="opposite", density_ppm2=0.0, seed=3,
                                    robot=CROWDNAV_ROBOT, time_limit_s=25.0, dt_s=0.25))
    assert sc.start == (0.0, -4.0) and sc.goal == (0.0, 4.0)
    (orca,) = sc.crowd.policies[0].costs  # CrowdNav's humans: RVO2, 10 nearest within 10 m
    xy = np.array([a.position for a in sc.crowd.agents])
    goals = np.array(orca.goals)
    assert len(xy) == 5 and np.allclose(goals, -xy)
    assert (np.abs(np.hypot(*xy.T) - 4.0) <= np.sqrt(0.5)).all()
    others = np.vstack([xy, goals, [sc.start, sc.goal]])
    for p in xy:  # 0.8 m from anybody's start and goal, the robot's included
        d = np.hypot(*(others - p).T)
        assert (d[d > 1e-9] >= 0.8 - 1e-9).all() or np.isclose(d, np.hypot(*(2 * p))).any()
    # bodies of 0.3 m, simulated 0.01 m larger (CrowdNav's ORCA buffer)
    assert all(a.radius_m == 0.31 and a.pref_speed == 1.0 for a in sc.crowd.agents)
    assert sc.buffer_m == 0.01
    assert sc.crowd.policies[0].contact_force_scale == 0.0
    assert (orca.range, orca.maxNeighbors) == (10.0, 10)
    with pytest.raises(Exception, match="opposite"):
        EpisodeSpec(layout="circle", flow="facing")


@pytest.mark.parametrize("flow", ["facing", "crossing"])
def test_robot_free_crowd_does_not_collide(flow):
    # the grid's open-layout crowd at 1 p/m² keeps its overlaps below 1 cm on its own
    (spec,) = ChallengeGrid(densities=[1.0], flows=[flow], layouts=["open"]).episodes()
    res = Simulation(build_scenario(spec).crowd, seed=0).run(n_steps=150)
    assert res.metrics["max_overlap_m"] < 0.01


def _corridor_overlaps(spec, n_steps):
    """Largest person–person and person–wall overlap (m, bodies of 0.24 m) of the robot-free
    crowd of ``spec`` over frames 0..n_steps."""
    sc = build_scenario(spec)
    tab = robot_free_crowd(sc, n_steps=n_steps)
    segs = polygon_edges(sc.crowd.obstacles)
    xy = tab[[S.X, S.Y]].to_numpy()
    wall = float((PERSON_RADIUS_M - seg_dist(xy, segs).min(axis=1)).max())
    pp = -np.inf
    for _, g in tab.groupby(S.FRAME):
        p = g[[S.X, S.Y]].to_numpy()
        d = np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1)) + 9 * np.eye(len(p))
        pp = max(pp, 2 * PERSON_RADIUS_M - float(d.min()))
    return pp, wall, tab[S.AGENT_ID].nunique()


@pytest.mark.parametrize("flow", ["facing", "crossing"])
def test_robot_free_corridor_crowd_keeps_off_walls_and_each_other(flow):
    # ORCA people with RVO2's obstacle lines (the grid's wall_policy) in the S-corridor: streams
    # that enter, pass the pillars, the standing people and each other, and leave; SocialForces
    # people (the earlier wall_policy) meet walls only through contact forces
    spec = EpisodeSpec(layout="s_corridor", flow=flow, density_ppm2=0.2, seed=0)
    pp, wall, n = _corridor_overlaps(spec, 600)
    assert n > 60 and pp < 0.01 and wall < 0.01
    pp_sf, wall_sf, _ = _corridor_overlaps(dataclasses.replace(spec, policy="SocialForces"), 600)
    assert max(pp_sf, wall_sf) > 0.05


def test_orca_robot_commands_velocities_it_can_reach():
    # a person straight ahead, the robot at full speed with a_max Δt = 0.1 m/s: RVO2's optimum
    # (a sidestep at once) is out of reach, and the drive's clamp towards it would violate the
    # half-plane it came from; the program over the reachable disk stays within it
    obs = _obs(velocity=np.array([1.0, 0.0]), people_xy=np.array([[2.0, 0.05]]),
               people_v=np.array([[-1.3, 0.0]]), people_radius_m=np.array([0.24]))
    v = OptimalReciprocal().act(obs)
    assert np.hypot(*(v - obs.velocity)) <= 0.1 + 1e-9 and np.hypot(*v) <= 1.0 + 1e-6
    far = OptimalReciprocal(reachable_only=False).act(obs)
    assert np.hypot(*(far - obs.velocity)) > 0.3  # RVO2's program: out of reach
    clamped = limit_velocity(v, v_current=obs.velocity, max_speed_mps=1.0, max_accel_mps2=1.0,
                             dt_s=0.1)
    np.testing.assert_allclose(clamped, v, atol=1e-6)


def _obs(**kw):
    base = dict(t_s=0.0, dt_s=0.1, position=np.zeros(2), velocity=np.zeros(2),
                goal=np.array([5.0, 0.0]), is_final_goal=True, radius_m=0.35, max_speed_mps=1.0,
                max_accel_mps2=1.0, people_xy=np.zeros((0, 2)), people_v=np.zeros((0, 2)),
                people_radius_m=np.zeros(0), segments=np.zeros((0, 4)))
    base.update(kw)
    return Observation(**base)


def test_rvo_backs_out_when_every_candidate_collides():
    # a person touching the robot runs into it at 3 m/s: every candidate closes in (infinite
    # penalty); the robot must not keep its velocity into the person but take the least bad
    obs = _obs(velocity=np.array([0.5, 0.0]), people_xy=np.array([[0.5, 0.0]]),
               people_v=np.array([[-3.0, 0.0]]), people_radius_m=np.array([0.24]))
    v = ReciprocalVelocityObstacle().act(obs)
    assert v[0] <= 0.4 + 1e-9  # backs away from the person: brakes as hard as the drive allows


def test_rvo_escapes_a_wall_it_touches():
    # the robot touches a wall (clearance 0.005 m < margin) and its goal lies beyond it
    obs = _obs(position=np.array([0.0, 0.045]), goal=np.array([3.0, 3.0]),
               segments=np.array([[-5.0, 0.4, 5.0, 0.4]]))
    v = ReciprocalVelocityObstacle().act(obs)
    assert v[1] <= 1e-9 and np.hypot(*v) > 0.05  # slides along the wall instead of into it


def test_rvo_follows_its_drive():
    # the robot at 1 m/s (a_max Δt = 0.1 m/s), a person walking at it 0.3 m to its left: RVO
    # scores each target along the path the drive takes to it and commands that path's next
    # velocity, so what it scores is what the robot does (it commanded unreachable velocities
    # the drive clamped); and it turns away from the person (dead ahead, 0.05 m off the axis,
    # turning left, right or not at all score within 1 % of each other)
    obs = _obs(velocity=np.array([1.0, 0.0]), people_xy=np.array([[2.5, 0.3]]),
               people_v=np.array([[-1.3, 0.0]]), people_radius_m=np.array([0.24]))
    v = ReciprocalVelocityObstacle().act(obs)
    assert np.hypot(*(v - obs.velocity)) <= 0.1 + 1e-9 and np.hypot(*v) <= 1.0 + 1e-9
    assert v[1] < -0.05


@pytest.mark.parametrize("gap_m, people_xy, people_v", [
    (0.15, [[-0.1, -0.8]], [[1.0, 1.3]]),  # one person closing from behind and below
    (0.15, [[-0.3, -0.55], [0.3, -0.55], [0.0, -0.6]], [[0.0, 1.3]] * 3),  # three, touching
    (0.15, [[-0.55, 0.0]], [[1.3, 0.0]])])  # one pushing along the wall, touching
@pytest.mark.parametrize("controller", [
    ReciprocalVelocityObstacle(), DynamicWindow(), SocialForce(),
    SocialForce(name="sf_hfv", strength_mps2=25.0, range_m=0.08)],  # Helbing et al. 2000's A/m, B
    ids=lambda c: c.name)
def test_pressed_towards_a_wall_by_people_the_robot_can_still_stop(controller, gap_m, people_xy,
                                                                    people_v):
    # the robot drives at (0.6, 0.5) m/s with a wall gap_m above it; people walk into it.
    # Braking its approach is possible (v_y = 0.4: 0.04 + 0.08 = 0.12 m ≤ gap); the old RVO
    # and DWA fled the people into the wall, SF's wall force was diluted by their pushes, and
    # the drive's clamp then undid a bound applied before it
    y = 0.35 + gap_m
    obs = _obs(velocity=np.array([0.6, 0.5]), segments=np.array([[-5.0, y, 5.0, y]]),
               people_xy=np.array(people_xy, float), people_v=np.array(people_v, float),
               people_radius_m=np.full(len(people_xy), 0.24))
    v = limit_velocity(controller.act(obs), v_current=obs.velocity, max_speed_mps=1.0,
                       max_accel_mps2=1.0, dt_s=0.1)
    u = max(v[1], 0.0)  # speed towards the wall; one step at u, then braking at 1 m/s²
    assert u * 0.1 + u * u / 2 <= gap_m + 1e-9


def test_people_spawn_clear_of_each_other_and_the_robot():
    sc = build_scenario(EpisodeSpec(layout="s_corridor", flow="random", density_ppm2=1.5, seed=1))
    new = sorted((a for a in sc.crowd.agents if a.start_time_s > 0), key=lambda a: a.start_time_s)
    for i, a in enumerate(new):  # a newcomer enters once the earlier ones left its spot
        for b in new[i + 1:]:
            if a.position[0] == b.position[0] and abs(a.position[1] - b.position[1]) < 0.52:
                assert (b.start_time_s - a.start_time_s) * a.pref_speed >= 0.52 - 1e-9
    for spec in (EpisodeSpec(layout="open", density_ppm2=1.5), EpisodeSpec(layout="s_corridor")):
        sc = build_scenario(spec)
        xy = np.array([a.position for a in sc.crowd.agents if a.start_time_s == 0])
        for p in (sc.start, sc.goal):
            assert (np.hypot(*(xy - p).T) > 1.0).all()


@pytest.mark.parametrize("controller", [DynamicWindow(), ReciprocalVelocityObstacle()],
                         ids=lambda c: c.name)
def test_a_person_passing_as_the_crowd_plans_is_no_collision(controller):
    # the ORCA crowd passes the robot with a 2 cm gap (each simulated body is 1 cm larger): a
    # person walking head-on, offset so that it clears the robot's body by 2 cm, does not make
    # DWA or RVO leave their course; with a 5 cm margin both swerved for every such pass
    obs = _obs(velocity=np.array([1.0, 0.0]), people_xy=np.array([[3.0, 0.35 + 0.24 + 0.02]]),
               people_v=np.array([[-1.3, 0.0]]), people_radius_m=np.array([0.24]))
    np.testing.assert_allclose(controller.act(obs), [1.0, 0.0], atol=1e-12)
    wide = dataclasses.replace(controller, margin_m=0.05)
    assert np.hypot(*(wide.act(obs) - [1.0, 0.0])) > 1e-3


def _crowdnav_case(i, n=5, r=0.3, v=1.0, robot_r=0.3):
    """CrowdNav's test case i written out from its env (crowd_sim.py, circle_crossing):
    np.random.seed(1000 + i), then per human: angle, x noise, y noise, redrawn on a clash."""
    np.random.seed(1000 + i)
    agents = [((0.0, -4.0), (0.0, 4.0), robot_r)]
    out = []
    while len(out) < n:
        angle = np.random.random() * np.pi * 2
        px = 4.0 * np.cos(angle) + (np.random.random() - 0.5) * v
        py = 4.0 * np.sin(angle) + (np.random.random() - 0.5) * v
        if all(np.linalg.norm((px - p[0], py - p[1])) >= r + ra + 0.2 and
               np.linalg.norm((px - g[0], py - g[1])) >= r + ra + 0.2 for p, g, ra in agents):
            agents.append(((px, py), (-px, -py), r))
            out.append((px, py))
    return np.array(out)


def test_circle_cases_are_crowdnavs_test_cases():
    for seed in (0, 1, 137, 499):
        sc = build_scenario(EpisodeSpec(layout="circle", flow="opposite", density_ppm2=0.0,
                                        seed=seed, robot=CROWDNAV_ROBOT, dt_s=0.25))
        xy = np.array([a.position for a in sc.crowd.agents])
        np.testing.assert_allclose(xy, _crowdnav_case(seed), rtol=0, atol=1e-12)


def _crowdnav_crowd(people):
    """A circle scenario whose crowd is CrowdNav humans at the given (start, goal) pairs."""
    from crowdkit.challenge.scenarios import _crowdnav_humans

    sc = build_scenario(EpisodeSpec(layout="circle", flow="opposite", density_ppm2=0.0,
                                    robot=CROWDNAV_ROBOT, dt_s=0.25, time_limit_s=12.0))
    spec, pol = _crowdnav_humans([dict(position=x, goal=g) for x, g in people],
                                 crowd_policy("ORCA"))
    agents = tuple(dataclasses.replace(sc.crowd.agents[0], id=k + 1, **p)
                   for k, p in enumerate(spec))
    return dataclasses.replace(sc, crowd=dataclasses.replace(sc.crowd, agents=agents,
                                                             policies={0: pol}))


def test_crowdnav_humans_slow_down_near_their_goal_and_keep_avoiding_there():
    # v_p = g − x within 1 m of the goal: 0.5 m/s at 0.5 m
    alone = Simulation(_crowdnav_crowd([((0.0, 0.0), (0.5, 0.0))]).crowd, seed=0)
    alone.step()
    np.testing.assert_allclose(alone.vel[0], [0.5, 0.0], atol=1e-9)
    # a person has arrived at its goal on the robot's line; the blind robot drives through it:
    # the person makes way (the simulator's own agents stop dead at their goal)
    sc = _crowdnav_crowd([((-0.001, 0.0), (0.0, 0.0))])
    ep = run_scenario(dataclasses.replace(sc, crowd_reacts=True), StraightToGoal())
    assert ep.metrics["outcome"] == "success"
    person = ep.trajectories[~ep.trajectories[S.IS_ROBOT]]
    assert np.hypot(person[S.X], person[S.Y]).max() > 0.3  # it stepped aside
    frozen = dataclasses.replace(sc.crowd, policies={0: crowd_policy("ORCA")},
                                 agents=tuple(dataclasses.replace(a, goal=(0.0, 0.0))
                                              for a in sc.crowd.agents))
    assert run_scenario(dataclasses.replace(sc, crowd=frozen, crowd_reacts=True),
                        StraightToGoal()).metrics["outcome"] == "collision"


def test_entry_waits_only_in_the_corridor():
    assert build_scenario(EpisodeSpec(layout="s_corridor")).entry_waits
    for spec in (EpisodeSpec(layout="open", density_ppm2=1.5),
                 EpisodeSpec(layout="circle", flow="opposite", density_ppm2=0.0)):
        assert not build_scenario(spec).entry_waits


def test_protocol_record_holds_the_parameters_the_circle_uses():
    from crowdkit.challenge.scenarios import protocol_record

    rec = protocol_record(_circle(2, False))
    circle = rec["layouts"]["circle"]
    assert circle["person_radius_m"] == [0.3] and circle["preferred_speed_mps"].startswith("1.0")
    (cost,) = circle["costs"]
    assert (cost["name"], cost["range"], cost["maxNeighbors"], cost["slowdown_m"]) == \
        ("CrowdNavORCA", 10.0, 10, 1.0)
    assert circle["symmetry_breaking_mps"] == 0.0 and circle["contact_force_scale"] == 0.0
    grid = protocol_record(ChallengeGrid(densities=[0.5], flows=["facing"], n_seeds=1))
    assert grid["layouts"]["open"]["costs"][0]["maxNeighbors"] == 0
    assert grid["layouts"]["s_corridor"]["entry_waits"]
