"""Every shipped trajectory file against the statistics of shared/datasets/MANIFEST.md section 4.

MANIFEST computes: pedestrians = distinct ids, frames = distinct frame numbers, duration =
(last frame - first frame) / video fps (15 seq_eth, 25 hotel/UCY, 16 HERMES, 25 Jülich, the
nominal 25 for the Social-GAN files), median speed = median per-step speed. The numbers below
are copied from that table (its rounding: durations 0.1 s, speeds 0.01 m/s).
"""

from __future__ import annotations

import numpy as np
import pytest

from crowdkit import schema
from crowdkit.io import read_trajectories
from crowdkit.io.ucy_vsp import read_control_points

from .conftest import DATA

# path, format, kwargs, peds, frames, first, last, duration_s, median_speed (None: not listed)
ORIGINALS = [
    ("eth/seq_eth/obsmat.txt", "eth_obsmat", {}, 360, 1448, 780, 12381, 773.4, 1.47),
    ("eth/seq_hotel/obsmat.txt", "eth_obsmat", {}, 390, 1168, 1, 18061, 722.4, 1.27),
    ("ucy/students03/obsmat.txt", "eth_obsmat", {}, 428, 540, 1, 5391, 215.6, 0.62),
    ("ucy/zara01/obsmat.txt", "eth_obsmat", {}, 148, 866, 1, 9011, 360.4, 1.19),
    ("ucy/zara02/obsmat.txt", "eth_obsmat", {}, 204, 1052, 7, 10517, 420.4, 1.04),
    ("hermes/juelich_25fps/040_c_56_h-.txt", "petrack_txt", {}, 75, 1657, 0, 1656, 66.2, 0.14),
    ("hermes/juelich_25fps/bi_corr_400_b_03.txt", "petrack_txt", {}, 480, 3247, 94, 3340,
     129.8, 1.03),
    ("hermes/juelich_25fps/traj_UNI_CORR_500_01.txt", "petrack_txt", {"unit": "m"}, 148, 1889,
     98, 1986, 75.5, 1.45),
]

# name, rows, peds, frames, first, last, duration_s, median speed (all at 0.4 s / 10 frames)
SGAN = [
    ("all_data/biwi_eth", 5492, 360, 876, 780, 12380, 464.0, 2.45),
    ("all_data/biwi_hotel", 6543, 389, 1168, 0, 18060, 722.4, 1.27),
    ("all_data/crowds_zara01", 5153, 148, 872, 0, 9010, 360.4, 1.15),
    ("all_data/crowds_zara02", 9722, 204, 1052, 10, 10520, 420.4, 1.01),
    ("all_data/crowds_zara03", 5005, 137, 754, 0, 7530, 301.2, 1.13),
    ("all_data/students001", 21813, 415, 444, 0, 4430, 177.2, 0.52),
    ("all_data/students003", 17953, 434, 541, 0, 5400, 216.0, 0.72),
    ("all_data/uni_examples", 2747, 118, 734, 0, 7410, 296.4, 1.46),
    ("train/biwi_eth_train", 3666, 250, 700, 780, 10230, 378.0, 2.53),
    ("train/biwi_hotel_train", 4946, 311, 934, 0, 14390, 575.6, 1.21),
    ("train/crowds_zara01_train", 4307, 125, 697, 0, 7100, 284.0, 1.16),
    ("train/crowds_zara02_train", 7621, 171, 841, 10, 8410, 336.0, 1.02),
    ("train/crowds_zara03_train", 3708, 106, 603, 0, 6020, 240.8, 1.17),
    ("train/students001_train", 18353, 375, 355, 0, 3540, 141.6, 0.52),
    ("train/students003_train", 15641, 364, 432, 0, 4310, 172.4, 0.70),
    ("train/uni_examples_train", 2266, 96, 587, 0, 5930, 237.2, 1.44),
    ("val/biwi_eth_val", 1826, 120, 176, 10240, 12380, 85.6, 2.31),
    ("val/biwi_hotel_val", 1597, 81, 234, 14400, 18060, 146.4, 1.38),
    ("val/crowds_zara01_val", 846, 29, 175, 7110, 9010, 76.0, 1.11),
    ("val/crowds_zara02_val", 2101, 47, 211, 8420, 10520, 84.0, 0.93),
    ("val/crowds_zara03_val", 1297, 33, 151, 6030, 7530, 60.0, 1.02),
    ("val/students001_val", 3460, 96, 89, 3550, 4430, 35.2, 0.50),
    ("val/students003_val", 2312, 92, 109, 4320, 5400, 43.2, 0.84),
    ("val/uni_examples_val", 481, 24, 147, 5940, 7410, 58.8, 1.52),
]

# folder/name, peds, frames, first, last, duration_s, median speed, x range cm, y range cm,
# height range cm
HERMES = [
    ("bottleneck/uo-180-180-070", 148, 1600, 218, 1817, 99.9, 0.38, (-40, 255), (-615, 797),
     (151, 198)),
    ("bottleneck/uo-180-180-095", 159, 1589, 111, 1699, 99.2, 0.45, (-60, 227), (-622, 802),
     (143, 192)),
    ("bottleneck/uo-180-180-120", 170, 1312, 60, 1371, 81.9, 0.65, (-50, 244), (-613, 798),
     (151, 199)),
    ("bottleneck/uo-180-180-180", 220, 1439, 29, 1467, 89.9, 0.96, (-64, 275), (-615, 799),
     (151, 198)),
    ("corridor_bidirectional/bo-360-050-050", 118, 973, 84, 1056, 60.8, 1.46, (-136, 485),
     (-715, 701), (142, 197)),
    ("corridor_bidirectional/bo-360-090-090", 214, 1059, 102, 1160, 66.1, 1.26, (-134, 486),
     (-718, 697), (142, 197)),
    ("corridor_bidirectional/bo-360-160-160", 309, 1325, 63, 1387, 82.8, 0.75, (-138, 487),
     (-722, 699), (142, 198)),
    ("corridor_bidirectional/boa-300-050-085", 125, 1024, 48, 1071, 63.9, 1.27, (-166, 454),
     (-715, 703), (142, 196)),
    ("corridor_bidirectional/boa-300-080-120", 219, 1184, 40, 1223, 73.9, 1.01, (-166, 455),
     (-716, 696), (142, 197)),
    ("corridor_bidirectional/bot-300-065-065", 147, 1058, 264, 1321, 66.1, 1.35, (-168, 454),
     (-714, 696), (142, 197)),
    ("corridor_bidirectional/bot-360-075-075", 127, 875, 47, 921, 54.6, 1.32, (-130, 483),
     (-719, 692), (150, 196)),
    ("corridor_bidirectional/bot-360-160-160", 306, 1306, 49, 1354, 81.6, 0.67, (-138, 485),
     (-719, 700), (143, 199)),
    ("corridor_bidirectional/bot-360-250-250", 304, 1227, 64, 1290, 76.6, 0.53, (-139, 485),
     (-718, 700), (143, 198)),
    ("corridor_unidirectional/uo-050-180-180", 61, 975, 43, 1017, 60.9, 1.38, (0, 210), (-617, 797),
     (151, 190)),
    ("corridor_unidirectional/uo-065-240-240", 70, 883, 869, 1751, 55.1, 1.48, (11, 218),
     (-616, 804), (142, 197)),
    ("corridor_unidirectional/uo-100-180-180", 121, 944, 15, 958, 58.9, 1.23, (-24, 215),
     (-612, 797), (152, 197)),
    ("corridor_unidirectional/uo-100-300-300", 100, 849, 67, 915, 53.0, 1.46, (16, 294),
     (-616, 798), (150, 192)),
    ("corridor_unidirectional/uo-145-180-180", 175, 1219, 87, 1305, 76.1, 0.94, (-48, 214),
     (-621, 800), (142, 192)),
    ("corridor_unidirectional/uo-145-240-240", 155, 944, 149, 1092, 58.9, 1.31, (-18, 293),
     (-622, 802), (143, 198)),
    ("corridor_unidirectional/uo-180-300-300", 208, 975, 68, 1042, 60.9, 1.24, (-97, 329),
     (-617, 800), (142, 192)),
    ("corridor_unidirectional/uo-240-240-240", 246, 1200, 119, 1318, 74.9, 0.89, (-25, 284),
     (-616, 796), (152, 199)),
    ("corridor_unidirectional/uo-300-300-300", 349, 1325, 115, 1439, 82.8, 0.95, (-29, 304),
     (-624, 801), (141, 199)),
    ("ring_corridor/ug-180-015", 54, 1644, 0, 1643, 102.7, 1.13, (-53, 304), (-709, 572),
     (158, 187)),
    ("ring_corridor/ug-180-030", 88, 1543, -11, 1531, 96.4, 1.04, (-53, 309), (-710, 599),
     (157, 194)),
    ("ring_corridor/ug-180-060", 160, 1669, 0, 1668, 104.2, 0.79, (-66, 324), (-713, 626),
     (154, 198)),
]

# name, splines, control points, first frame, last frame, duration at 25 fps (s)
VSP = [
    ("arxiepiskopi", 24, 281, 0, 767, 30.7),
    ("students01", 415, 6173, 0, 4433, 177.3),
    ("students03", 434, 5779, 0, 5404, 216.2),
    ("uni_examples", 118, 1085, 0, 7413, 296.5),
    ("zara01", 148, 1520, 0, 9014, 360.6),
    ("zara02", 204, 2375, 6, 10518, 420.5),
    ("zara03", 137, 1505, 0, 7526, 301.0),
]


def duration_s(df) -> float:
    """MANIFEST's duration: (last frame - first frame) / fps of the frame counter."""
    return (df[schema.FRAME].max() - df[schema.FRAME].min()) / df.attrs[schema.META_FPS]


def median_step_speed(df) -> float:
    """Median of |p_k - p_{k-1}| / dt over consecutive samples (one nominal step apart)."""
    step = round(df.attrs[schema.META_DT] * df.attrs[schema.META_FPS])
    same = (df[schema.AGENT_ID].diff() == 0) & (df[schema.FRAME].diff() == step)
    d = np.hypot(df[schema.X].diff(), df[schema.Y].diff())[same]
    return float(np.median(d) / df.attrs[schema.META_DT])


def check_common(df, *, peds, frames, first, last, dur, speed):
    assert df[schema.AGENT_ID].nunique() == peds
    assert df[schema.FRAME].nunique() == frames
    shift = df.attrs.get("frame_shift", 0)  # a file whose frames start below 0 (ug-180-030)
    assert shift == max(-first, 0)
    assert (df[schema.FRAME].min() - shift, df[schema.FRAME].max() - shift) == (first, last)
    assert duration_s(df) == pytest.approx(dur, abs=0.05 + 1e-9)
    if speed is not None:
        assert median_step_speed(df) == pytest.approx(speed, abs=0.005 + 1e-9)


@pytest.mark.parametrize("rel,fmt,kw,peds,frames,first,last,dur,speed", ORIGINALS,
                         ids=[r[0] for r in ORIGINALS])
def test_originals_match_manifest(rel, fmt, kw, peds, frames, first, last, dur, speed):
    df = read_trajectories(DATA / rel, format=fmt, **kw)
    check_common(df, peds=peds, frames=frames, first=first, last=last, dur=dur, speed=speed)


@pytest.mark.parametrize("name,rows,peds,frames,first,last,dur,speed", SGAN,
                         ids=[r[0] for r in SGAN])
def test_sgan_match_manifest(name, rows, peds, frames, first, last, dur, speed):
    df = read_trajectories(DATA / "eth_ucy_sgan" / f"{name}.txt", format="sgan_txt")
    assert len(df) == rows
    assert df.attrs[schema.META_DT] == pytest.approx(0.4)
    check_common(df, peds=peds, frames=frames, first=first, last=last, dur=dur, speed=speed)


@pytest.mark.parametrize("name,peds,frames,first,last,dur,speed,xr,yr,zr", HERMES,
                         ids=[r[0] for r in HERMES])
def test_hermes_match_manifest(name, peds, frames, first, last, dur, speed, xr, yr, zr):
    df = read_trajectories(DATA / "hermes" / f"{name}.txt", format="hermes_txt")
    assert df.attrs[schema.META_FPS] == 16.0
    check_common(df, peds=peds, frames=frames, first=first, last=last, dur=dur, speed=speed)
    # Ranges in cm, rounded as in MANIFEST: the file's axes are kept (no swap), cm -> m.
    for col, (lo, hi) in ((schema.X, xr), (schema.Y, yr), (schema.Z, zr)):
        assert abs(df[col].min() * 100 - lo) <= 1.0
        assert abs(df[col].max() * 100 - hi) <= 1.0


@pytest.mark.parametrize("name,splines,points,first,last,dur", VSP, ids=[r[0] for r in VSP])
def test_vsp_control_points_match_manifest(name, splines, points, first, last, dur):
    cp = read_control_points(DATA / "ucy" / name / "annotation.vsp")
    assert cp["agent_id"].nunique() == splines
    assert cp["agent_id"].max() == splines
    assert len(cp) == points
    assert (cp["frame"].min(), cp["frame"].max()) == (first, last)
    assert (last - first) / 25.0 == pytest.approx(dur, abs=0.05)


@pytest.mark.parametrize("name,splines,points,first,last,dur",
                         [r for r in VSP if r[0] != "arxiepiskopi"],
                         ids=[r[0] for r in VSP if r[0] != "arxiepiskopi"])
def test_vsp_sampled_match_manifest(name, splines, points, first, last, dur):
    df = read_trajectories(DATA / "ucy" / name / "annotation.vsp", format="ucy_vsp")
    # One pedestrian per spline; sampling at multiples of 10 frames inside the span can only
    # shorten the span, by less than one 0.4 s step at each end.
    assert df[schema.AGENT_ID].nunique() == splines
    assert df.attrs[schema.META_DT] == pytest.approx(0.4)
    assert (df[schema.FRAME] % 10 == 0).all()
    assert first <= df[schema.FRAME].min() < first + 10
    assert last - 10 < df[schema.FRAME].max() <= last
    assert dur - 0.8 < duration_s(df) <= dur + 0.05
