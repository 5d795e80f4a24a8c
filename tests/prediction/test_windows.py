import numpy as np
import pytest

from crowdkit import schema
from crowdkit.errors import InputError
from crowdkit.metrics import ade_fde
from crowdkit.prediction.baselines import constant_velocity
from crowdkit.prediction.windows import (
    BENCHMARKS,
    PLACES,
    Benchmark,
    WindowSet,
    WindowSpec,
    build_benchmark,
    build_windows,
    concat_windows,
    folds_like_test,
    matched_folds,
    neighbour_index,
    observed_states,
    stretch,
    temporal_split,
    unseen_place_folds,
    unseen_recording_folds,
)

from .conftest import DATA, make_table

SHORT = WindowSpec(obs_s=0.8, pred_s=0.4, step_s=0.4)  # 2 observed + 1 predicted sample


def _toy():
    # Agent 1 at frames 0..4, agent 2 at frames 1..3, agent 3 at
    # frames 0..1 only; x = frame + id/10.
    rows = [(f, 1, f + 0.1, 0.0) for f in range(5)]
    rows += [(f, 2, f + 0.2, 1.0) for f in range(1, 4)]
    rows += [(f, 3, f + 0.3, 2.0) for f in range(2)]
    return make_table(rows)


def test_windows_hand_counted():
    ws = build_windows(_toy(), spec=SHORT)
    # Starts 0, 1, 2 (length 3): {1}, {1, 2}, {1}; agent 3 is never present for 3 samples.
    assert ws.group.tolist() == [0, 1, 1, 2]
    assert ws.agent_id.tolist() == [1, 1, 2, 1]
    np.testing.assert_allclose(ws.obs[1], [[1.1, 0.0], [2.1, 0.0]])
    np.testing.assert_allclose(ws.fut[2], [[3.2, 1.0]])
    np.testing.assert_allclose(ws.t_last_obs_s, [0.4, 0.8, 0.8, 1.2])
    sgan = build_windows(_toy(), spec=WindowSpec(obs_s=0.8, pred_s=0.4, step_s=0.4, min_agents=2))
    assert sgan.agent_id.tolist() == [1, 2]


def test_resampling_to_integer_multiples_only():
    table = make_table([(f, 1, 0.5 * f, 0.0) for f in range(10)], dt_s=0.2)
    ws = build_windows(table, spec=WindowSpec(obs_s=0.8, pred_s=0.4, step_s=0.4))
    np.testing.assert_allclose(ws.obs[0, :, 0], [0.0, 1.0])  # every second sample
    assert ws.dt_s == 0.4 and len(ws) == 6
    with pytest.raises(InputError, match="integer multiple"):
        build_windows(table, spec=WindowSpec(obs_s=0.9, pred_s=0.3, step_s=0.3))
    with pytest.raises(InputError, match="integer multiple"):
        WindowSpec(obs_s=3.0, pred_s=4.8, step_s=0.4).steps()


def test_grid_phase_may_change_across_a_gap_only():
    """seq_eth's obsmat: its frames are 0, 5 and 3 mod 6 in three stretches. Here agent 1 walks
    at t = 0..1.6 s, agent 2 at t = 10.1..11.7 s (a 0.1 s shift of the 0.4 s grid after a gap):
    each stretch gives its windows, none spans the gap; a shift without a gap is refused."""
    rows = [(f, 1, 0.5 * f, 0.0) for f in range(5)] + [(f, 2, 0.5 * f, 1.0) for f in range(5)]
    table = make_table(rows)
    table.loc[table[schema.AGENT_ID] == 2, schema.T] += 10.1
    ws = build_windows(table, spec=SHORT)
    assert ws.agent_id.tolist() == [1, 1, 1, 2, 2, 2]
    assert ws.n_windows == 6
    np.testing.assert_allclose(ws.t_last_obs_s, [0.4, 0.8, 1.2, 10.5, 10.9, 11.3])
    np.testing.assert_allclose(ws.obs[3], [[0.0, 1.0], [0.5, 1.0]])
    jitter = make_table([(f, 1, 0.5 * f, 0.0) for f in range(5)])
    jitter.loc[3, schema.T] += 0.1  # 1.3 s: between two grid times, no gap before it
    with pytest.raises(InputError, match=r"not on a 0.4 s grid \(t = 1.300 s\)"):
        build_windows(jitter, spec=SHORT)


def test_physical_eth_comes_from_obsmat_at_its_own_rate():
    """time="physical": biwi_eth from seq_eth's obsmat (0.4 s apart in physical time) instead of
    the benchmark file (0.667 s apart, read as 0.4 s). A window's 20 samples then span 8 s, not
    13.3 s, so far more of seq_eth's 360 pedestrians are tracked over a whole window; the
    published test keeps the few who stay in view that long. The train/val cut of biwi_eth for
    the other benchmarks is the benchmark files' frame."""
    pub = build_benchmark("eth", data_dir=DATA)
    phy = build_benchmark("eth", data_dir=DATA, time="physical")
    assert np.unique(pub.test.agent_id).size == 44
    assert np.unique(phy.test.agent_id).size > 250 and phy.test.dt_s == 0.4
    speed = lambda ws: np.median(np.linalg.norm(np.diff(ws.obs, axis=1), axis=-1)) / ws.dt_s  # noqa: E731
    assert speed(pub.test) < 1.1 < 1.3 < speed(phy.test) < 1.5  # obsmat's median: 1.47 m/s
    assert len(phy.train) == len(pub.train)  # no biwi_eth in ETH's training split
    hotel = build_benchmark("hotel", data_dir=DATA, time="physical")
    eth_train = hotel.train.subset(hotel.train.scene == "biwi_eth")
    eth_val = hotel.val.subset(hotel.val.scene == "biwi_eth")
    cut = 10230 / 15.0  # biwi_eth_train.txt's last frame, seq_eth's 15 fps counter
    assert len(eth_train) and len(eth_val)
    assert eth_train.t_last_obs_s.max() + 12 * 0.4 <= cut + 1e-6 < eth_val.t_last_obs_s.min()
    with pytest.raises(InputError, match="unknown time"):
        build_benchmark("eth", data_dir=DATA, time="video")


def test_stretch_reads_samples_25_15_apart_as_the_eth_file_does():
    """``stretch``: agent 1 walks 1 m/s for 4 s; agent 2 the same with a 1.2 s gap. Sampled every
    0.667 s and read 0.4 s apart, positions are interpolated within a track, never across a gap."""
    rows = [(f, 1, 0.4 * f, 0.0) for f in range(11)]
    rows += [(f, 2, 0.4 * f, 1.0) for f in (0, 1, 2, 3, 6, 7, 8, 9)]
    out = stretch(make_table(rows), 25 / 15)
    one, two = (out[out[schema.AGENT_ID] == a] for a in (1, 2))
    np.testing.assert_allclose(one[schema.T], 0.4 * np.arange(7))
    np.testing.assert_allclose(one[schema.X], 2 / 3 * np.arange(7))
    assert one[schema.FRAME].tolist() == [0, 2, 3, 5, 7, 8, 10]
    np.testing.assert_allclose(two[schema.T], 0.4 * np.array([0, 1, 4, 5]))  # none in the gap
    np.testing.assert_allclose(two[schema.X], 2 / 3 * np.array([0, 1, 4, 5]))
    assert out.attrs[schema.META_DT] == 0.4
    with pytest.raises(InputError, match="stretch factor"):
        stretch(make_table(rows), 0.0)


def test_matched_time_trains_at_the_test_files_interval():
    """time="matched": the published test; training adds each sequence sampled otherwise than the
    test file, resampled at its interval, after the published windows; validation holds those in
    place of the published. eth: the others stretched to biwi_eth.txt's 0.667 s, so their windows
    span 13.3 s and fewer agents are tracked over one; hotel: biwi_eth from seq_eth's obsmat."""
    pub = build_benchmark("eth", data_dir=DATA)
    mat = build_benchmark("eth", data_dir=DATA, time="matched")
    np.testing.assert_array_equal(mat.test.obs, pub.test.obs)
    n = len(pub.train)
    np.testing.assert_array_equal(mat.train.obs[:n], pub.train.obs)
    assert 0.2 * n < len(mat.train) - n < 0.5 * n
    assert set(mat.val.scene) <= set(pub.val.scene) and len(mat.val) < 0.5 * len(pub.val)
    hotel = {t: build_benchmark("hotel", data_dir=DATA, time=t)
             for t in ("published", "physical", "matched")}
    eth = lambda ws: ws.subset(ws.scene == "biwi_eth")  # noqa: E731
    assert len(hotel["matched"].train) == len(hotel["published"].train) + len(
        eth(hotel["physical"].train))
    np.testing.assert_array_equal(eth(hotel["matched"].val).obs, eth(hotel["physical"].val).obs)
    np.testing.assert_array_equal(hotel["matched"].test.obs, hotel["published"].test.obs)


def test_matched_folds_validate_at_the_test_files_interval():
    """matched_folds: hotel's fold without eth validates on biwi_eth from seq_eth's obsmat only
    (hotel's test interval, 0.4 s), never on biwi_eth.txt's 0.667 s windows, and trains on none
    of eth; the fold without univ trains on both biwi_eth versions and validates on exactly the
    published fold's windows."""
    folds = {f.name: f for f in matched_folds(folds_like_test, "hotel", data_dir=DATA)}
    published = {f.name: f for f in folds_like_test(build_benchmark("hotel", data_dir=DATA))}
    assert list(folds) == list(published)
    physical = build_benchmark("hotel", data_dir=DATA, time="physical")
    eth = lambda ws: ws.subset(ws.scene == "biwi_eth")  # noqa: E731
    no_eth = folds["hotel/-eth"]
    assert "biwi_eth" not in set(no_eth.train.scene)
    np.testing.assert_array_equal(
        no_eth.val.obs, concat_windows([eth(physical.train), eth(physical.val)]).obs)
    no_univ, pub = folds["hotel/-univ"], published["hotel/-univ"]
    np.testing.assert_array_equal(no_univ.val.obs, pub.val.obs)
    assert len(eth(no_univ.train)) == len(eth(pub.train)) + len(eth(physical.train))


def test_neighbour_index_variable_counts():
    idx = neighbour_index(np.array([0, 1, 1, 1, 2, 2]))
    assert idx.shape == (6, 2)
    assert idx.tolist() == [[-1, -1], [2, 3], [1, 3], [1, 2], [5, -1], [4, -1]]
    with pytest.raises(InputError):
        neighbour_index(np.array([1, 0]))


def test_observed_states_use_only_past_positions():
    obs = np.array([[[0.0, 0.0], [0.4, 0.0], [1.2, 0.4]]])
    st = observed_states(obs, dt_s=0.4)
    np.testing.assert_allclose(st[0, :, 2:], [[1.0, 0.0], [1.0, 0.0], [2.0, 1.0]])
    # Changing a later position never changes an earlier state.
    obs2 = obs.copy()
    obs2[0, 2] = [9.0, 9.0]
    np.testing.assert_array_equal(observed_states(obs2, dt_s=0.4)[0, :2], st[0, :2])


def test_npz_round_trip(tmp_path, hotel):
    p = tmp_path / "hotel.npz"
    hotel.to_npz(p)
    back = Benchmark.from_npz(p)
    assert back.name == "hotel"
    for part in ("train", "val", "test"):
        a, b = getattr(hotel, part), getattr(back, part)
        np.testing.assert_array_equal(a.obs, b.obs)
        np.testing.assert_array_equal(a.group, b.group)
        np.testing.assert_array_equal(a.scene, b.scene)
    hotel.test.to_npz(tmp_path / "t.npz")
    assert len(WindowSet.from_npz(tmp_path / "t.npz")) == len(hotel.test)
    with np.load(p, allow_pickle=False) as z:
        assert all(z[k].dtype != object for k in z.files)


def test_benchmark_splits_leave_the_test_scene_out(all_benchmarks):
    for name, b in all_benchmarks.items():
        assert len(b.test) > 0 and len(b.train) > 0 and len(b.val) > 0
        assert set(b.test.scene) == set(BENCHMARKS[name])
        assert not set(b.train.scene) & set(BENCHMARKS[name])
        assert not set(b.val.scene) & set(BENCHMARKS[name])
        assert "crowds_zara03" in set(b.train.scene) and "uni_examples" in set(b.train.scene)
        # every window has its agents contiguous and ids are distinct across scenes
        assert np.all(np.diff(b.train.group) >= 0)
        assert b.test.obs.shape[1:] == (8, 2) and b.test.fut.shape[1:] == (12, 2)
        assert np.isfinite(b.test.obs).all() and np.isfinite(b.test.fut).all()


def test_unseen_place_folds_hold_out_whole_places_of_the_training_data(all_benchmarks):
    """Each fold validates on one place's windows (its train and val files) and trains on the
    rest of the training split; together they use every training window, the test never."""
    for name, b in all_benchmarks.items():
        folds = unseen_place_folds(b)
        held = {f.name.split("/-")[1] for f in folds}
        assert held == {p for p, seqs in PLACES.items() if set(seqs) & set(b.train.scene)}
        # univ and zara keep their place's other sequences in training: a fourth fold
        assert len(held) == (3 if name in ("eth", "hotel") else 4)
        for f in folds:
            seqs = PLACES[f.name.split("/-")[1]]
            assert set(f.val.scene) <= set(seqs) and not set(f.train.scene) & set(seqs)
            assert len(f.test) == 0
            assert len(f.train) + len(f.val) == len(b.train) + int(
                np.isin(b.val.scene, seqs).sum())
            assert not set(f.train.scene) & set(BENCHMARKS[name])
            assert np.all(np.diff(f.val.group) >= 0)


def test_unseen_recording_folds_hold_out_one_recording_of_a_seen_place(all_benchmarks):
    """Each fold validates on one sequence's windows while another sequence of its place stays
    in training; eth and hotel (whose test places have no other recording) get unseen-place
    folds as their test-like folds, univ, zara1 and zara2 recording folds."""
    for name, b in all_benchmarks.items():
        folds = unseen_recording_folds(b)
        held = [f.name.split("/-")[1] for f in folds]
        assert "biwi_eth" not in held and "biwi_hotel" not in held  # no second recording
        assert ("crowds_zara01" in held) == (name != "zara1")
        for f in folds:
            seq = f.name.split("/-")[1]
            place = next(seqs for seqs in PLACES.values() if seq in seqs)
            assert set(f.val.scene) == {seq} and seq not in set(f.train.scene)
            assert set(place) & set(f.train.scene)  # the place is still seen in training
            assert len(f.test) == 0
            assert len(f.train) + len(f.val) == len(b.train) + int((b.val.scene == seq).sum())
        like = [f.name for f in folds_like_test(b)]
        expected = unseen_place_folds(b) if name in ("eth", "hotel") else folds
        assert like == [f.name for f in expected]


def test_benchmark_is_deterministic(hotel):
    from crowdkit.prediction.windows import build_benchmark

    from .conftest import DATA

    again = build_benchmark("hotel", data_dir=DATA)
    np.testing.assert_array_equal(again.test.obs, hotel.test.obs)
    np.testing.assert_array_equal(again.train.agent_id, hotel.train.agent_id)
    # S-GAN loader rule (>1 agent per window) keeps a subset of windows with >= 2 agents.
    from crowdkit.prediction.windows import WindowSpec as WS
    sgan = build_benchmark("hotel", data_dir=DATA, spec=WS(min_agents=2))
    assert 0 < len(sgan.test) < len(hotel.test)
    _, counts = np.unique(sgan.test.group, return_counts=True)
    assert counts.min() >= 2


def test_temporal_split_orders_by_time(hotel):
    train, test = temporal_split(hotel.test, train_fraction=0.8)
    assert len(train) + len(test) == len(hotel.test)
    assert train.t_last_obs_s.max() <= test.t_last_obs_s.min()
    assert train.n_windows == int(np.floor(0.8 * hotel.test.n_windows))


def test_concat_keeps_windows_distinct():
    a = build_windows(_toy(), spec=SHORT, scene="a")
    both = concat_windows([a, a])
    assert both.n_windows == 2 * a.n_windows
    assert np.all(np.diff(both.group) >= 0)


def test_constant_velocity_eth_in_published_range(all_benchmarks):
    """Protocol: S-GAN leave-one-out eth test (all_data/biwi_eth.txt, 0.4 s convention, 8+12 steps,
    every fully observed agent), deterministic constant velocity from the last displacement.
    Expected range from the anchor table: ETH is the hardest scene; a single deterministic
    prediction is worse than best-of-20 S-GAN (0.71-0.81 / 1.29-1.52) and in the range of the
    single-sample Social-LSTM (1.09 / 2.35)."""
    t = all_benchmarks["eth"].test
    e = ade_fde(constant_velocity(t.obs), t.fut)
    assert 0.8 < e.ade < 1.4 and 1.6 < e.fde < 3.0
    # Averaged over the five benchmarks it is within ~0.4 m of the CVM's 0.39 / 0.83 (which also
    # scores partial tracks with a masked future, notes 6.3) and below Social-LSTM's 0.72 / 1.54.
    errs = [ade_fde(constant_velocity(b.test.obs), b.test.fut) for b in all_benchmarks.values()]
    ade, fde = np.mean([x.ade for x in errs]), np.mean([x.fde for x in errs])
    assert 0.39 <= ade < 0.72 and 0.83 <= fde < 1.54
