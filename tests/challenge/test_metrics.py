"""Navigation metrics against hand-computed episodes."""

import numpy as np
import pandas as pd
import pytest

from crowdkit.challenge.metrics import (
    ENERGETIC_PROFILE,
    GENERAL_PROFILE,
    OUTCOMES,
    crowd_disturbance,
    episode_metrics,
    outcome_table,
    profile_table,
    wilson_interval,
)
from crowdkit.challenge.plot import plot_energetic_profile, plot_general_profile
from crowdkit.errors import InputError
from crowdkit.geometry import time_to_collision

DT = 0.1


def _table(rows):
    df = pd.DataFrame(rows, columns=["frame", "agent_id", "x", "y", "vx", "vy", "is_robot"])
    df["t"] = df["frame"] * DT
    df.attrs["dt_s"] = DT
    return df


def _passing_robot(people=((1, 0.0, 0.7), (2, 3.0, 0.2)), frames=101):
    """Robot along y = 0 at 1 m/s from x = −5 (frame 0); people standing at the given points
    (default (0, 0.7) and (3, 0.2))."""
    rows = []
    for k in range(frames):
        x = -5.0 + k * DT
        rows.append((k, 0, x, 0.0, 1.0, 0.0, True))
        for pid, px, py in people:
            rows.append((k, pid, px, py, 0.0, 0.0, False))
    return _table(rows)


def _m(df, goal=(5.05, 0.0), ref=9.55, **kw):
    return episode_metrics(df, goal=goal, reference_length_m=ref, robot_radius_m=0.3,
                           max_speed_mps=1.0, goal_tolerance_m=0.5, person_radius_m=0.25, **kw)


def test_passing_a_standing_person_by_hand():
    m = _m(_passing_robot(people=((1, 0.0, 0.7),)))
    # goal circle (radius 0.5 around x = 5.05) entered at x = 4.55: path 9.55 m in 9.55 s
    assert m["outcome"] == "success" and m["success"] == 1.0
    assert m["collision"] == m["obstacle_collision"] == m["timeout"] == 0.0
    assert m["path_length_m"] == pytest.approx(9.55, abs=1e-9)
    assert m["time_to_goal_s"] == pytest.approx(9.55, abs=1e-9)
    # CrowdNav's whole steps: the step that enters the disk ends at frame 96, 9.6 s
    steps = _m(_passing_robot(people=((1, 0.0, 0.7),)), time_convention="steps")
    assert steps["time_to_goal_s"] == pytest.approx(9.6, abs=1e-9)
    assert steps["path_length_m"] == m["path_length_m"]
    assert m["path_ratio"] == pytest.approx(1.0, abs=1e-9)
    assert m["time_ratio"] == pytest.approx(1.0, abs=1e-9)
    assert m["collisions"] == 0 and m["contact_time_s"] == 0
    assert m["min_distance_m"] == pytest.approx(0.7 - 0.55)
    # steps 1..96 count (frame 96, x = 4.6, is inside the goal disk). Swept clearance < 0.2 m
    # for |x| < 0.2693: the steps ending at x = −0.2 … 0.3, 6 of 96
    assert m["discomfort_freq"] == pytest.approx(6 / 96)
    # intimate (< 0.45): |x| < 0.714 → 15 frames; personal (< 1.2): |x| < 1.604 → 33 frames
    assert m["time_intimate_s"] == pytest.approx(1.5)
    assert m["time_personal_s"] == pytest.approx(3.3)
    assert np.isinf(m["min_ttc_s"])  # passes 0.7 m beside, never on a collision course
    assert m["path_irregularity_rad"] == pytest.approx(0.0, abs=1e-12)
    assert m["goal_traversal_ratio"] == pytest.approx(0.45 / 10.05)  # SocNavBench's d_end/d_start
    assert m["goal_progress"] == pytest.approx(1 - 0.45 / 10.05)
    # CrowdNav's discounted reward: discomfort (d − 0.2)·0.5·Δt on the steps closer than 0.2 m,
    # discounted by 0.9^(t Δt v_pref), and 1 for the step that reaches the goal (t = 95)
    want, danger = 0.9 ** 9.5, []
    for k in range(1, 96):
        x0, x1 = -5.0 + (k - 1) * DT, -5.0 + k * DT
        d = 0.15 if x0 <= 0 <= x1 else np.hypot(min(abs(x0), abs(x1)), 0.7) - 0.55
        if d < 0.2:
            want += 0.9 ** ((k - 1) * DT) * (d - 0.2) * 0.5 * DT
            danger.append(d)
    assert m["discounted_reward"] == pytest.approx(want, abs=1e-12)
    assert (m["danger_steps"], m["n_steps"]) == (len(danger), 96) and len(danger) == 6
    assert m["danger_separation_m"] == pytest.approx(np.mean(danger))
    assert np.isnan(m["first_contact_by_robot"])
    assert m["jerk_ms"] == pytest.approx(0.0, abs=1e-6)
    assert m["accel_ms"] == pytest.approx(0.0, abs=1e-6)
    assert m["motion_energy"] == pytest.approx(96.0)  # SocNavBench's: 96 steps of (1 m/s)²
    assert m["speed_sq_integral_m2ps"] == pytest.approx(9.6)  # ours: · 0.1 s
    assert np.isnan(m["crowd_speed_loss_mps"])  # no baseline given


def test_success_never_counts_an_episode_with_a_contact():
    # the robot runs on through person 2 (clearance sqrt((x−3)² + 0.04) − 0.55) and reaches the goal
    m = _m(_passing_robot())
    assert m["outcome"] == "collision" and m["success"] == 0.0 and np.isnan(m["time_to_goal_s"])
    # swept contact from the step ending at x = 2.5 to the one ending
    # at x = 3.6: 12 steps, one onset
    assert m["collisions"] == 1.0
    assert m["contact_time_s"] == pytest.approx(1.2)
    assert m["min_distance_m"] == pytest.approx(0.2 - 0.55)
    assert m["first_contact_by_robot"] == 1.0  # the person stands: the robot closed in
    assert m["min_ttc_s"] == 0.0
    assert sum(m[o] for o in OUTCOMES) == 1.0


def test_swept_contact_between_frames():
    # robot and person swap places within one step: both frames are 1 m apart, the bodies meet
    rows = [(0, 0, 0.0, 0.0, 0.0, 0.0, True), (0, 1, 1.0, 0.0, 0.0, 0.0, False),
            (1, 0, 1.0, 0.0, 10.0, 0.0, True), (1, 1, 0.0, 0.0, -10.0, 0.0, False)]
    m = _m(_table(rows), goal=(9.0, 0.0), ref=8.5)
    assert m["outcome"] == "collision" and m["collisions"] == 1.0
    # the person is faster (and the robot too is closing in): the faster closer caused it, a tie
    # goes to the robot
    assert m["first_contact_by_robot"] == 1.0


def test_obstacle_contact():
    # the robot stops touching a wall at x = 0.3 (robot radius 0.3): an obstacle collision
    rows = [(k, 0, min(-1.0 + 0.2 * k, 0.0), 0.0, 0.0, 0.0, True) for k in range(10)]
    m = _m(_table(rows), goal=(5.0, 0.0), ref=5.5, segments=[[0.3, -1.0, 0.3, 1.0]])
    assert m["outcome"] == "obstacle_collision" and m["obstacle_collision"] == 1.0
    assert m["obstacle_collisions"] == 1.0 and m["obstacle_contact_time_s"] == pytest.approx(0.5)


def test_failure_keeps_whole_path_and_nan_ratios():
    m = _m(_passing_robot(people=((1, 0.0, 0.7),)), goal=(9.0, 0.0), ref=13.5)
    assert m["outcome"] == "timeout" and m["timeout"] == 1.0
    assert m["success"] == 0.0 and np.isnan(m["time_to_goal_s"]) and np.isnan(m["path_ratio"])
    assert m["path_length_m"] == pytest.approx(10.0)
    assert m["duration_s"] == pytest.approx(10.0)


def test_contact_onsets_cooldown_and_torus_distance():
    # person 1 touches the (standing) robot at frames 2-3 (steps 2-4 swept), at frame 20 through
    # the torus edge (x = 5.9 vs robot at −5.9, width 12: steps 20-21) and at frame 24 (steps
    # 24-25), which is within the 1 s cooldown of the contact at 20: two collisions
    rows = []
    for k in range(30):
        rows.append((k, 0, -5.9, 0.0, 0.0, 0.0, True))
        x = {2: -5.5, 3: -5.5, 20: 5.9, 24: -5.5}.get(k, -3.0)
        rows.append((k, 1, x, 0.0, 0.0, 0.0, False))
    m = _m(_table(rows), goal=(0.0, 0.0), ref=5.0, torus=(12.0, 8.0))
    assert m["outcome"] == "collision"
    assert m["collisions"] == 2.0
    assert m["contact_time_s"] == pytest.approx(0.7)
    # step 20 sweeps the person from x = −3 across the edge to 5.9, through the robot's centre
    assert m["min_distance_m"] == pytest.approx(-0.55)
    assert m["first_contact_by_robot"] == 0.0  # the robot stands still


def test_wilson_interval_and_outcome_table():
    lo, hi = wilson_interval([0, 5, 10], [10, 10, 10])
    assert lo == pytest.approx([0.0, 0.2366, 0.7225], abs=1e-4)
    assert hi == pytest.approx([0.2775, 0.7634, 1.0], abs=1e-4)
    t = pd.DataFrame({"controller": ["a"] * 4 + ["b"] * 2,
                      "outcome": ["success", "collision", "success", "timeout", "collision",
                                  "obstacle_collision"],
                      "time_to_goal_s": [10.0, np.nan, 12.0, np.nan, np.nan, np.nan]})
    for o in OUTCOMES:
        t[o] = (t["outcome"] == o).astype(float)
    tab = outcome_table(t)
    assert tab.loc["a", "success"] == 0.5 and tab.loc["a", "time_to_goal_s"] == 11.0
    assert np.allclose(tab[list(OUTCOMES)].sum(axis=1), 1.0)
    assert ((tab.filter(like="_lo") >= 0).all().all() and (tab.filter(like="_hi") <= 1).all().all())


def test_jerk_of_a_cubic():
    # x(t) = t³/6: jerk 1 m/s³ everywhere, the third difference is exact for a cubic
    rows = [(k, 0, (k * DT) ** 3 / 6, 0.0, 0.0, 0.0, True) for k in range(30)]
    m = episode_metrics(_table(rows), goal=(100.0, 0.0), reference_length_m=99.5,
                        robot_radius_m=0.3, max_speed_mps=1.0, goal_tolerance_m=0.5)
    assert m["jerk_ms"] == pytest.approx(1.0, rel=1e-6)
    assert np.isinf(m["min_distance_m"]) and m["collisions"] == 0.0


def test_time_to_collision_by_hand():
    p = np.array([[2.0, 0.0], [0.0, 3.0], [0.5, 0.0], [0.5, 0.0], [2.0, 0.0]])
    w = np.array([[-1.0, 0.0], [-1.0, 0.0], [-1.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    # head-on 1 m apart (gap 2 − 1) at 1 m/s; beside, 3 m off; overlapping and closing;
    # overlapping and separating; standing still
    got = time_to_collision(p, w, np.ones(5))
    assert got[0] == 1.0 and np.isinf(got[1]) and got[2] == 0.0
    assert np.isinf(got[3]) and np.isinf(got[4])


def test_radii_per_person():
    df = _passing_robot()
    by_id = episode_metrics(df, goal=(5.05, 0.0), reference_length_m=9.55, robot_radius_m=0.3,
                            max_speed_mps=1.0, goal_tolerance_m=0.5,
                            person_radius_m={2: 0.25, 1: 0.25})
    assert pd.Series(by_id).equals(pd.Series(_m(df)))  # NaNs count as equal
    # person 2 smaller by 0.1 m: the deepest overlap (0.2 m off the path) shrinks as much
    small = episode_metrics(df, goal=(5.05, 0.0), reference_length_m=9.55, robot_radius_m=0.3,
                            max_speed_mps=1.0, goal_tolerance_m=0.5,
                            person_radius_m={1: 0.25, 2: 0.15})
    assert small["min_distance_m"] == pytest.approx(0.2 - 0.45)
    with pytest.raises(InputError, match="lacks some agent ids"):
        episode_metrics(df, goal=(5.05, 0.0), reference_length_m=9.55, robot_radius_m=0.3,
                        max_speed_mps=1.0, goal_tolerance_m=0.5, person_radius_m={1: 0.25})


def test_crowd_disturbance_by_hand():
    # without the robot the person walks at 1 m/s for 10 frames; with it, at 0.5 m/s for the
    # last 5: mean speed loss 0.25 m/s, extra path −0.25 m, energy ½·80·(1 − 0.625) = 15 J
    base = pd.DataFrame({"frame": np.arange(10), "agent_id": 7, "vx": 1.0, "vy": 0.0})
    ep = base.assign(vx=np.r_[np.ones(5), np.full(5, 0.5)])
    d = crowd_disturbance(ep, baseline=base, frames=np.arange(10), dt_s=DT)
    assert d["crowd_speed_loss_mps"] == pytest.approx(0.25)
    assert d["crowd_extra_path_m"] == pytest.approx(-0.25)
    assert d["crowd_energy_loss_j"] == pytest.approx(15.0)


def test_bad_tables_are_refused():
    df = _passing_robot()
    with pytest.raises(InputError, match="is_robot"):
        episode_metrics(df.drop(columns="is_robot"), goal=(5, 0), reference_length_m=9.5,
                        robot_radius_m=0.3, max_speed_mps=1, goal_tolerance_m=0.5)
    df2 = df.copy()
    df2.attrs = {}
    with pytest.raises(InputError, match="dt_s"):
        episode_metrics(df2, goal=(5, 0), reference_length_m=9.5, robot_radius_m=0.3,
                        max_speed_mps=1, goal_tolerance_m=0.5)


def test_profiles_as_figures():
    rng = np.random.default_rng(0)
    cols = GENERAL_PROFILE + ENERGETIC_PROFILE
    t = pd.DataFrame(rng.uniform(size=(6, len(cols))), columns=cols)
    t[list(OUTCOMES)] = np.eye(4)[[0, 1, 0, 2, 3, 0]]
    t["controller"] = ["straight", "dwa", "rvo"] * 2
    prof = profile_table(t)
    assert list(prof.index) == ["straight", "dwa", "rvo"]
    assert prof.loc["dwa", ("success", "count")] == 2
    assert prof.loc["dwa", ("success", "mean")] == pytest.approx(t["success"][[1, 4]].mean())
    for f, cols_ in ((plot_general_profile, GENERAL_PROFILE),
                     (plot_energetic_profile, ENERGETIC_PROFILE)):
        fig = f(t)
        visible = [a for a in fig.axes if a.get_visible()]
        assert len(visible) == len(cols_)
        assert len(visible[0].patches) == 3  # one bar per controller
    with pytest.raises(InputError, match="lacks"):
        plot_general_profile(t.drop(columns="success"))
