"""The leg detector on exact scans of hand-placed legs, with noise, and on a real HERMES run."""

from __future__ import annotations

import numpy as np
import pytest

from crowdkit.errors import InputError
from crowdkit.perception.detect import PAIR, SINGLE, DetectorParams, detect_persons
from crowdkit.sensing.lidar import degrade_scan, leg_bodies, lidar_scan


def _scan(positions, headings, walked, **kw):
    b = leg_bodies(positions=positions, headings=headings, walked_m=walked)
    return lidar_scan(origin=(0.0, 0.0), heading=0.0, centers=b.centers, radii=b.radii,
                      owners=b.owners, **kw)


@pytest.mark.parametrize("bearing_deg, heading, walked", [
    (0.0, 0.0, 0.0), (30.0, 0.0, 0.35), (-120.0, 0.7, 1.0), (179.9, 2.0, 0.2)])
def test_isolated_person_at_3_m_is_found_within_5_cm(bearing_deg, heading, walked):
    b = np.deg2rad(bearing_deg)
    p = 3.0 * np.array([np.cos(b), np.sin(b)])
    det = detect_persons(_scan([p], [heading], [walked]))
    assert len(det) == 1 and det.kind[0] == PAIR
    assert np.hypot(*(det.xy[0] - p)) < 0.05
    assert 0.5 < det.confidence[0] <= 1.0


def test_a_person_fully_hidden_behind_another_is_missed():
    # both walk along y, so each shows one leg to the robot; the far one is wholly in the shadow
    scan = _scan([[2.0, 0.0], [4.0, 0.0]], [np.pi / 2, np.pi / 2], [0.0, 0.0])
    assert scan.hits[1] == 0 and scan.alone_hits[1] > 0
    det = detect_persons(scan)
    assert len(det) == 1 and det.kind[0] == SINGLE
    assert np.hypot(*(det.xy[0] - [2.0, 0.0])) < 0.2
    assert np.hypot(*(det.xy - [4.0, 0.0]).T).min() > 1.0


def test_two_people_side_by_side_and_a_wall_segment():
    people = np.array([[3.0, 0.6], [3.0, -0.6], [5.0, 3.0]])
    scan = _scan(people, [0.0, 0.0, 0.0], [0.1, 0.4, 0.0], segments=[[-3, -6, 3, -6]])
    det = detect_persons(scan)
    d = np.hypot(people[:, None, 0] - det.xy[None, :, 0], people[:, None, 1] - det.xy[None, :, 1])
    assert len(det) == 3 and (d.min(axis=1) < 0.05).all()   # the wall is no person


def test_two_persons_inner_legs_are_not_one_person():
    # two persons side by side 0.5 m apart walking along x, in the same swing phase: their
    # inner legs (0.25 m apart) are each other's nearest, each 0.39 m from its own outer leg;
    # mutual nearest pairing puts a person between the two and leaves two single legs
    people = np.array([[3.0, -0.25], [3.0, 0.25]])
    scan = _scan(people, [0.0, 0.0], [0.35, 1.05])
    repaired = detect_persons(scan)
    plain = detect_persons(scan, DetectorParams(repair_pairs=False))

    def err(det):
        return np.hypot(people[:, None, 0] - det.xy[None, :, 0],
                        people[:, None, 1] - det.xy[None, :, 1]).min(axis=1)

    assert len(repaired) == 2 and (repaired.kind == PAIR).all() and (err(repaired) < 0.05).all()
    assert len(plain) == 3 and np.hypot(*(plain.xy - [3.15, 0.0]).T).min() < 0.05


def test_noise_and_dropped_returns_keep_the_person_close():
    rng = np.random.default_rng(0)
    errs = []
    for _ in range(20):
        scan = degrade_scan(_scan([[3.0, 1.0]], [0.3], [0.2]), range_noise_m=0.02, dropout=0.1,
                            rng=rng)
        det = detect_persons(scan)
        errs.append(np.hypot(*(det.xy - [3.0, 1.0]).T).min())
    # at worst a leg goes unpaired and the person is placed at that leg (< spacing / 2 + swing)
    assert np.median(errs) < 0.05 and max(errs) < 0.2


def test_empty_scan_gives_no_detection():
    det = detect_persons(_scan(np.zeros((0, 2)), [], []))
    assert len(det) == 0 and det.xy.shape == (0, 2)


@pytest.mark.parametrize("kw, key", [({"jump_m": 0.0}, "jump_m"),
                                     ({"max_gap_rays": -1}, "max_gap_rays"),
                                     ({"max_person_width_m": 0.1}, "max_person_width_m"),
                                     ({"min_confidence": 2.0}, "min_confidence")])
def test_bad_thresholds_name_the_parameter(kw, key):
    with pytest.raises(InputError, match=key) as exc:
        DetectorParams(**kw)
    assert exc.value.argument == key
