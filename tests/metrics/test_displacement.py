import numpy as np
import pytest

from crowdkit.errors import InputError
from crowdkit.metrics import ade_fde


def _truth():
    # Two pedestrians, three steps along x.
    return np.array([[[1.0, 0], [2, 0], [3, 0]], [[0.0, 1], [0, 2], [0, 3]]])


def test_single_prediction_hand_computed():
    truth = _truth()
    pred = truth.copy()
    pred[0, :, 1] += [0.0, 3.0, 4.0]  # errors 0, 3, 4 -> ADE 7/3, FDE 4
    pred[1, 2] += [3.0, 4.0]  # errors 0, 0, 5 -> ADE 5/3, FDE 5
    e = ade_fde(pred, truth)
    assert e.ade == pytest.approx((7 / 3 + 5 / 3) / 2)
    assert e.fde == pytest.approx(4.5)
    np.testing.assert_allclose(e.ade_per_agent, [7 / 3, 5 / 3])
    assert e.k == 1


def test_best_and_mean_of_k_are_independent_minima():
    truth = _truth()
    # Sample 0: constant offset 1 (ADE 1, FDE 1); sample 1: offset only
    # at the end, 2 (ADE 2/3, FDE 2).
    s0 = truth + np.array([0.0, 1.0])
    s1 = truth.copy()
    s1[:, -1, 1] += 2.0
    pred = np.stack([s0, s1])
    best = ade_fde(pred, truth, reduce="best_of_k")
    np.testing.assert_allclose(best.ade_per_agent, [2 / 3, 2 / 3])
    np.testing.assert_allclose(best.fde_per_agent, [1.0, 1.0])  # from another sample than the ADE
    mean = ade_fde(pred, truth, reduce="mean_of_k")
    np.testing.assert_allclose(mean.ade_per_agent, [(1 + 2 / 3) / 2] * 2)
    np.testing.assert_allclose(mean.fde_per_agent, [1.5, 1.5])


def test_window_rule_picks_one_sample_per_window():
    truth = _truth()
    s0 = truth.copy()
    s0[0] += [0.0, 1.0]  # agent 0 error 1, agent 1 error 0 -> window sum 1
    s1 = truth.copy()
    s1[1] += [0.0, 0.6]  # agent 0 error 0, agent 1 error 0.6 -> window sum 0.6
    pred = np.stack([s0, s1])
    same = ade_fde(pred, truth, reduce="best_of_k_window", group=np.array([0, 0]))
    np.testing.assert_allclose(same.ade_per_agent, [0.0, 0.6])
    apart = ade_fde(pred, truth, reduce="best_of_k_window", group=np.array([0, 1]))
    np.testing.assert_allclose(apart.ade_per_agent, [0.0, 0.0])
    with pytest.raises(InputError):
        ade_fde(pred, truth, reduce="best_of_k_window")


def test_per_scene_means():
    truth = _truth()
    pred = truth + np.array([[[0.0, 1.0]], [[0.0, 3.0]]])
    e = ade_fde(pred, truth, scene=np.array(["a", "b"]))
    assert e.per_scene == {"a": (1.0, 1.0), "b": (3.0, 3.0)}
    assert e.ade == pytest.approx(2.0) and e.ade_scene_mean == pytest.approx(2.0)


@pytest.mark.parametrize("pred_shape", [(2, 3), (1, 2, 4, 2), (3, 2, 3, 3)])
def test_bad_shapes_are_input_errors(pred_shape):
    with pytest.raises(InputError):
        ade_fde(np.zeros(pred_shape), _truth())


def test_nan_and_unknown_reduce_rejected():
    bad = _truth()
    bad[0, 0, 0] = np.nan
    with pytest.raises(InputError):
        ade_fde(bad, _truth())
    with pytest.raises(InputError):
        ade_fde(_truth(), _truth(), reduce="median")
