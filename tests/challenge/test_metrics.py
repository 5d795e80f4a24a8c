"""Navigation metrics against hand-computed episodes."""

import numpy as np
import pandas as pd
import pytest

from crowdkit.challenge.metrics import (ENERGETIC_PROFILE, GENERAL_PROFILE, crowd_disturbance,
                                        episode_metrics, plot_energetic_profile,
                                        plot_general_profile, profile_table)
from crowdkit.errors import InputError

DT = 0.1


def _table(rows):
    df = pd.DataFrame(rows, columns=["frame", "agent_id", "x", "y", "vx", "vy", "is_robot"])
    df["t"] = df["frame"] * DT
    df.attrs["dt_s"] = DT
    return df


def _passing_robot():
    """Robot along y = 0 at 1 m/s from x = −5 (frame 0) to x = 5 (frame 100); people standing at
    (0, 0.7) and (3, 0.2)."""
    rows = []
    for k in range(101):
        x = -5.0 + k * DT
        rows.append((k, 0, x, 0.0, 1.0, 0.0, True))
        rows.append((k, 1, 0.0, 0.7, 0.0, 0.0, False))
        rows.append((k, 2, 3.0, 0.2, 0.0, 0.0, False))
    return _table(rows)


def test_passing_standing_people_by_hand():
    m = episode_metrics(_passing_robot(), goal=(5.05, 0.0), reference_length_m=9.55,
                        robot_radius_m=0.3, max_speed_mps=1.0, goal_tolerance_m=0.5,
                        person_radius_m=0.25)
    # goal circle (radius 0.5 around x = 5.05) entered at x = 4.55: path 9.55 m in 9.55 s
    assert m["success"] == 1.0
    assert m["path_length_m"] == pytest.approx(9.55, abs=1e-9)
    assert m["time_to_goal_s"] == pytest.approx(9.55, abs=1e-9)
    assert m["path_ratio"] == pytest.approx(1.0, abs=1e-9)
    assert m["time_ratio"] == pytest.approx(1.0, abs=1e-9)
    # frames 0..96 (x ≤ 4.6) count. Person 2: clearance sqrt((x−3)² + 0.04) − 0.55 < 0 for
    # |x − 3| < 0.512: x = 2.5..3.5, 11 frames, one contact
    assert m["collisions"] == 1.0
    assert m["contact_time_s"] == pytest.approx(1.1)
    assert m["min_distance_m"] == pytest.approx(0.2 - 0.55)
    # intimate (< 0.45): person 1 |x| < 0.714 → 15 frames; person 2 |x − 3| < 0.98 → 19 frames
    assert m["time_intimate_s"] == pytest.approx(3.4)
    # personal (< 1.2): person 1 |x| < 1.604 → 33 frames; person 2 x = 1.3..4.6 → 34; overlap 4
    assert m["time_personal_s"] == pytest.approx(6.3)
    assert m["jerk_ms"] == pytest.approx(0.0, abs=1e-6)
    assert m["accel_ms"] == pytest.approx(0.0, abs=1e-6)
    assert m["motion_energy"] == pytest.approx(9.6)  # 96 steps of 1 m/s² · 0.1 s
    assert np.isnan(m["crowd_speed_loss_mps"])  # no baseline given


def test_failure_keeps_whole_path_and_nan_ratios():
    m = episode_metrics(_passing_robot(), goal=(9.0, 0.0), reference_length_m=13.5,
                        robot_radius_m=0.3, max_speed_mps=1.0, goal_tolerance_m=0.5)
    assert m["success"] == 0.0 and np.isnan(m["time_to_goal_s"]) and np.isnan(m["path_ratio"])
    assert m["path_length_m"] == pytest.approx(10.0)
    assert m["duration_s"] == pytest.approx(10.1)


def test_contact_onsets_and_torus_distance():
    # person 1 touches the (standing) robot at frames 2, 3 and 6: two onsets, 3 frames of contact;
    # at frame 6 it touches through the torus edge (x = 5.9 vs robot at −5.9, width 12)
    rows = []
    for k in range(8):
        rows.append((k, 0, -5.9, 0.0, 0.0, 0.0, True))
        x = {2: -5.5, 3: -5.5, 6: 5.9}.get(k, -3.0)
        rows.append((k, 1, x, 0.0, 0.0, 0.0, False))
    m = episode_metrics(_table(rows), goal=(0.0, 0.0), reference_length_m=5.0, robot_radius_m=0.3,
                        max_speed_mps=1.0, goal_tolerance_m=0.5, person_radius_m=0.25,
                        torus=(12.0, 8.0))
    assert m["collisions"] == 2.0
    assert m["contact_time_s"] == pytest.approx(0.3)
    assert m["min_distance_m"] == pytest.approx(0.2 - 0.55)


def test_jerk_of_a_cubic():
    # x(t) = t³/6: jerk 1 m/s³ everywhere, the third difference is exact for a cubic
    rows = [(k, 0, (k * DT) ** 3 / 6, 0.0, 0.0, 0.0, True) for k in range(30)]
    m = episode_metrics(_table(rows), goal=(100.0, 0.0), reference_length_m=99.5,
                        robot_radius_m=0.3, max_speed_mps=1.0, goal_tolerance_m=0.5)
    assert m["jerk_ms"] == pytest.approx(1.0, rel=1e-6)
    assert np.isinf(m["min_distance_m"]) and m["collisions"] == 0.0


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
    t["controller"] = ["straight", "dwa", "rvo"] * 2
    prof = profile_table(t)
    assert list(prof.index) == ["straight", "dwa", "rvo"]
    assert prof.loc["dwa", ("success", "count")] == 2
    assert prof.loc["dwa", ("success", "mean")] == pytest.approx(t["success"][[1, 4]].mean())
    for f, cols_ in ((plot_general_profile, GENERAL_PROFILE), (plot_energetic_profile, ENERGETIC_PROFILE)):
        fig = f(t)
        visible = [a for a in fig.axes if a.get_visible()]
        assert len(visible) == len(cols_)
        assert len(visible[0].patches) == 3  # one bar per controller
    with pytest.raises(InputError, match="lacks"):
        plot_general_profile(t.drop(columns="success"))
