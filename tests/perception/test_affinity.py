"""The learned association affinity: its features, its file, and the tracker that uses it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from crowdkit.errors import ConfigError, InputError
from crowdkit.io import read_trajectories
from crowdkit.perception import PerceptionParams, TrackerParams
from crowdkit.perception.affinity import FEATURES, Affinity, fit_affinity, pair_features
from crowdkit.perception.chain import mot_sequences, perceive_robot, perception_schedule
from crowdkit.perception.evaluation import clear_mot
from crowdkit.perception.mot import count_mot
from crowdkit.perception.track import PairRecorder, Tracker
from crowdkit.sensing.robot import LidarSensor
from pipelines.run import build_stages

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "models" / "affinity" / "hermes.npz"
F = {name: k for k, name in enumerate(FEATURES)}


def test_pair_features_of_a_hand_made_frame():
    # track 0 walks along +x at 1 m/s, track 1 stands; detections at 0.1 m ahead of track 0,
    # 0.2 m to its left, and next to track 1
    pred = np.array([[0.0, 0.0], [3.0, 0.0]])
    z = np.array([[0.1, 0.0], [0.0, 0.2], [3.0, 0.1]])
    y = z[None] - pred[:, None]
    d2 = (y ** 2).sum(-1) / 0.04
    i, j = np.nonzero(np.ones((2, 3), bool))
    X = pair_features(d2, y, np.array([[1.0, 0.0], [0.0, 0.0]]), np.array([0, 2]),
                      np.array([10, 80]), np.array([False, True, False]), z, pred, 9.21,
                      np.array([0.05, 0.1]), np.array([0, 3]), i, j)
    assert X.shape == (6, len(FEATURES))
    X = X.reshape(2, 3, len(FEATURES))
    np.testing.assert_array_equal(pair_features(
        d2, y, np.array([[1.0, 0.0], [0.0, 0.0]]), np.array([0, 2]), np.array([10, 80]),
        np.array([False, True, False]), z, pred, 9.21, np.array([0.05, 0.1]),
        np.array([0, 3]), [1], [2])[0], X[1, 2])                 # one pair alone: the same
    np.testing.assert_allclose(X[0, 0, [F["along_m"], F["across_m"]]], [0.1, 0.0], atol=1e-12)
    np.testing.assert_allclose(X[0, 1, [F["along_m"], F["across_m"]]], [0.0, 0.2], atol=1e-12)
    np.testing.assert_allclose(X[1, 2, [F["along_m"], F["across_m"]]], [0.1, 0.0])  # standing
    assert X[1, 0, F["hits"]] == 50 and X[1, 0, F["misses"]] == 2
    np.testing.assert_array_equal(X[0, :, F["crowd"]], [1, 1, 0])      # within 0.5 m
    np.testing.assert_array_equal(X[0, :, F["rank_j"]], [0, 1, 2])
    np.testing.assert_allclose(X[0, 0, F["margin_j"]], d2[0, 0] - d2[0, 1])
    np.testing.assert_allclose(X[0, 1, F["margin_j"]], d2[0, 1] - d2[0, 0])
    np.testing.assert_allclose(X[0, 0, F["other_track_m"]], np.hypot(2.9, 0.0))
    np.testing.assert_allclose(X[1, 2, F["other_detection_m"]], np.hypot(2.9, 0.0))
    assert X[1, 2, F["margin_i"]] == d2[1, 2] - 99.0           # no other track gates it


def test_a_fitted_affinity_survives_its_file_and_bad_files_are_refused(tmp_path):
    rng = np.random.default_rng(0)
    X = rng.normal(size=(600, len(FEATURES)))
    same = X[:, 0] + 0.3 * rng.normal(size=600) < 0
    a = fit_affinity(X, same, n_trees=20, depth=2, about={"what": "test"})
    p = a.probability(X)
    assert p[same].mean() > 0.8 > 0.2 > p[~same].mean()
    a.save(tmp_path / "a.npz")
    b = Affinity.load(tmp_path / "a.npz")
    np.testing.assert_array_equal(b.probability(X), p)
    assert b.about == {"what": "test"}
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(InputError, match="junk.npz: not an association affinity"):
        Affinity.load(tmp_path / "junk.npz")
    raw = dict(np.load(tmp_path / "a.npz"))
    np.savez(tmp_path / "cut.npz", **{**raw, "left": raw["left"][:-1]})
    with pytest.raises(InputError, match="cut.npz: malformed trees"):
        Affinity.load(tmp_path / "cut.npz")
    np.savez(tmp_path / "roots.npz", **{**raw, "roots": raw["roots"][::-1]})
    with pytest.raises(InputError, match="roots.npz: malformed trees"):
        Affinity.load(tmp_path / "roots.npz")
    across = raw["left"].copy()
    across[0] = raw["roots"][1]                    # tree 0's root points into tree 1
    np.savez(tmp_path / "across.npz", **{**raw, "left": across})
    with pytest.raises(InputError, match="across.npz: malformed trees"):
        Affinity.load(tmp_path / "across.npz")
    with pytest.raises(InputError, match="both classes"):
        fit_affinity(X, np.ones(600, bool))


def test_learned_association_needs_its_file_and_a_probability():
    with pytest.raises(InputError) as exc:
        TrackerParams(association="learned")
    assert exc.value.argument == "affinity_path"
    with pytest.raises(InputError) as exc:
        TrackerParams(affinity_min_p=1.0)
    assert exc.value.argument == "affinity_min_p"


def test_the_stage_refuses_a_missing_affinity_file_naming_the_key(compose):
    cfg = compose(["pipeline=[ingest,perception]", "+debug=smoke",
                   "perception.tracker.association=learned",
                   "perception.tracker.affinity_path=nowhere.npz"])
    with pytest.raises(ConfigError) as exc:
        build_stages(cfg)
    assert exc.value.key == "perception.tracker.affinity_path"


def test_the_shipped_affinity_switches_less_than_joint_association_on_hermes():
    traj = read_trajectories(ROOT / "datasets/hermes/corridor_bidirectional/bo-360-090-090.txt",
                             format="hermes_txt")
    learned = TrackerParams(association="learned", affinity_path=str(SHIPPED))
    switches = {}
    for name, tracker in (("joint", TrackerParams()), ("learned", learned)):
        params = PerceptionParams(range_noise_m=0.02, dropout=0.01, tracker=tracker)
        counts = [count_mot(*mot_sequences(perceive_robot(
            traj, robot_id=rid, frames=frames[:160], sensor=LidarSensor().sense_kwargs(),
            params=params), counting="dontcare", match_m=0.5), match_m=0.5)
            for rid, frames in perception_schedule(traj, robots="test")[:4]]
        switches[name] = clear_mot(counts)["id_switches"]
    assert switches["learned"] < switches["joint"]


def test_the_recorder_labels_pairs_without_changing_association():
    # two walkers 0.3 m apart, each detected every frame: every track gates both detections
    t = np.arange(0.0, 2.0, 1 / 16)
    dets = [np.array([[1.2 * s, 0.0], [1.2 * s, 0.3]]) for s in t]
    plain, rec = Tracker(), PairRecorder()
    for z in dets:
        a = plain.step(z, dt=1 / 16)
        b = rec.step(z, dt=1 / 16, labels=[0, 1])
        np.testing.assert_array_equal(a.detection, b.detection)
    X, same = rec.recorded()
    assert X.shape[1] == len(FEATURES) and same.any() and not same.all()
    assert X[same, F["d2"]].mean() < X[~same, F["d2"]].mean()
    assert (X[same, F["rank_j"]] == 0).mean() > 0.9
