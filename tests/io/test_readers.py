"""Reader behaviour: canonical schema and attrs, velocities and the gap rule, per-format rules."""

from __future__ import annotations

import hashlib

import numpy as np
import pandas as pd
import pytest

from crowdkit import schema
from crowdkit.errors import InputError, TrajectoryFormatError
from crowdkit.io import FORMATS, read_trajectories, sha256_file

from .conftest import DATA, write

ONE_PER_FORMAT = [
    ("eth/seq_hotel/obsmat.txt", "eth_obsmat", {}),
    ("ucy/zara02/annotation.vsp", "ucy_vsp", {}),
    ("eth_ucy_sgan/all_data/biwi_hotel.txt", "sgan_txt", {}),
    ("hermes/ring_corridor/ug-180-030.txt", "hermes_txt", {}),
    ("hermes/juelich_25fps/traj_UNI_CORR_500_01.txt", "petrack_txt", {"unit": "m"}),
]


def test_formats_registry():
    assert set(FORMATS) == {"eth_obsmat", "ucy_vsp", "sgan_txt", "hermes_txt", "petrack_txt"}


@pytest.mark.parametrize("rel,fmt,kw", ONE_PER_FORMAT, ids=[r[1] for r in ONE_PER_FORMAT])
def test_canonical_table(rel, fmt, kw):
    path = DATA / rel
    df = read_trajectories(path, format=fmt, **kw)
    assert tuple(df.columns[: len(schema.CANONICAL_COLUMNS)]) == schema.CANONICAL_COLUMNS
    for col, dtype in schema.DTYPES.items():
        assert str(df[col].dtype) == dtype, col
    schema.validate_trajectories(df)
    key = df[schema.AGENT_ID].to_numpy() * 10**7 + df[schema.FRAME].to_numpy()
    assert np.all(np.diff(key) > 0)  # sorted by (agent_id, frame), unique
    assert isinstance(df.index, pd.RangeIndex)
    a = df.attrs
    optional = {"frame_shift", "rows_dropped"}  # crowdkit.io.plausibility, when it acted
    assert set(a) - optional == {"fps", "dt_s", "source", "sha256", "reader_version"}
    assert a["sha256"] == sha256_file(path) == hashlib.sha256(path.read_bytes()).hexdigest()
    assert a["source"] == str(path)
    assert a["reader_version"].startswith(fmt + "/")
    assert np.allclose(df[schema.T], df[schema.FRAME] / a["fps"])
    assert schema.frame_rate(df) == pytest.approx(1 / a["dt_s"])


def test_dataset_and_scene_names():
    df = read_trajectories(DATA / "ucy/zara01/annotation.vsp", format="ucy_vsp")
    assert set(df[schema.DATASET]) == {"ucy"} and set(df[schema.SCENE]) == {"zara01"}
    df = read_trajectories(DATA / "hermes/ring_corridor/ug-180-015.txt", format="hermes_txt",
                           dataset="hermes2009", scene="ring15")
    assert set(df[schema.DATASET]) == {"hermes2009"} and set(df[schema.SCENE]) == {"ring15"}


# --------------------------------------------------------------------------- velocities

def test_backward_velocities_and_gap_rule(tmp_path):
    """Hand-computed: HERMES cm at 16 fps; agent 1 misses frame 3; agent 2 starts later."""
    rows = [
        (1, 0, 100.0, 0.0), (1, 1, 108.0, 2.0), (1, 2, 116.0, 4.0),
        (1, 4, 140.0, 4.0), (1, 5, 150.0, 4.0),  # gap: frame 3 missing
        (2, 3, 0.0, 50.0), (2, 4, 0.0, 40.0),
    ]
    # written out of order: the reader sorts by (agent_id, frame)
    text = "\n".join(f"{i} {f} {x} {y} 170" for i, f, x, y in reversed(rows)) + "\n"
    df = read_trajectories(write(tmp_path, "gap.txt", text, newline="\r\n"),
                           format="hermes_txt")
    assert df[schema.AGENT_ID].tolist() == [1, 1, 1, 1, 1, 2, 2]
    assert df[schema.FRAME].tolist() == [0, 1, 2, 4, 5, 3, 4]
    vx = df[schema.VX].to_numpy()
    vy = df[schema.VY].to_numpy()
    # 8 cm per 1/16 s = 1.28 m/s; first samples and the sample after the gap: NaN
    expect_vx = [np.nan, 1.28, 1.28, np.nan, 1.6, np.nan, 0.0]
    expect_vy = [np.nan, 0.32, 0.32, np.nan, 0.0, np.nan, -1.6]
    assert np.allclose(vx, expect_vx, equal_nan=True)
    assert np.allclose(vy, expect_vy, equal_nan=True)
    assert df[schema.Z].tolist() == [1.7] * 7


@pytest.mark.parametrize("rel,fmt", [
    ("hermes/bottleneck/uo-180-180-120.txt", "hermes_txt"),
    ("eth_ucy_sgan/all_data/students003.txt", "sgan_txt"),
    ("eth_ucy_sgan/all_data/biwi_hotel.txt", "sgan_txt"),
    ("ucy/zara02/annotation.vsp", "ucy_vsp"),
])
def test_velocities_are_schema_backward_velocities_except_across_gaps(rel, fmt):
    df = read_trajectories(DATA / rel, format=fmt)
    ref = schema.backward_velocities(df)
    step = round(df.attrs["dt_s"] * df.attrs["fps"])
    after_gap = df.groupby(schema.AGENT_ID)[schema.FRAME].diff() > step
    keep = ~after_gap
    for col in (schema.VX, schema.VY):
        # bit-identical where the previous sample is one step back ...
        pd.testing.assert_series_equal(df.loc[keep, col], ref.loc[keep, col], check_exact=True)
        # ... and NaN after a gap, where backward_velocities alone spans the gap
        assert df.loc[after_gap, col].isna().all()
    first = df.groupby(schema.AGENT_ID).head(1)
    assert first[schema.VX].isna().all()
    assert df[schema.VX].isna().sum() == len(first) + after_gap.sum()


# --------------------------------------------------------------------------- ETH obsmat

@pytest.mark.parametrize("seq,fps", [("seq_eth", 15.0), ("seq_hotel", 25.0)])
def test_eth_time_steps_are_0_4_s(seq, fps):
    df = read_trajectories(DATA / "eth" / seq / "obsmat.txt", format="eth_obsmat")
    assert df.attrs["fps"] == fps
    assert df.attrs["dt_s"] == pytest.approx(0.4)
    steps = df.groupby(schema.AGENT_ID)[schema.T].diff().dropna()
    assert (np.abs(steps - 0.4) < 1e-9).mean() > 0.99  # the rest are track gaps
    assert (steps > 0.4 - 1e-9).all()


def test_eth_velocities_from_file_are_central_differences():
    path = DATA / "eth" / "seq_eth" / "obsmat.txt"
    raw = np.loadtxt(path)
    df = read_trajectories(path, format="eth_obsmat")
    ped1 = df[df[schema.AGENT_ID] == 1]
    raw1 = raw[raw[:, 1] == 1]
    assert np.array_equal(ped1[schema.X].to_numpy(), raw1[:, 2])  # columns x, z, y: x
    assert np.array_equal(ped1[schema.Y].to_numpy(), raw1[:, 4])  # ... and y
    assert np.array_equal(ped1[schema.VX].to_numpy(), raw1[:, 5])
    assert np.array_equal(ped1[schema.VY].to_numpy(), raw1[:, 7])
    # MANIFEST: ped 1, dx = 0.669 m between frames 780 and 786, v_x = 1.672 m/s
    assert ped1[schema.T].iloc[1] - ped1[schema.T].iloc[0] == pytest.approx(0.4)
    x, t, v = (ped1[c].to_numpy() for c in (schema.X, schema.T, schema.VX))
    central = (x[2:] - x[:-2]) / (t[2:] - t[:-2])
    assert np.allclose(v[1:-1], central, atol=1e-5)
    back = read_trajectories(path, format="eth_obsmat", velocities="backward")
    b1 = back[back[schema.AGENT_ID] == 1][schema.VX].to_numpy()
    assert np.isnan(b1[0]) and np.allclose(b1[1:], np.diff(x) / 0.4)


def test_ucy_obsmat_fps_inferred_from_step():
    df = read_trajectories(DATA / "ucy/zara01/obsmat.txt", format="eth_obsmat")
    assert df.attrs["fps"] == 25.0 and df.attrs["dt_s"] == pytest.approx(0.4)
    df = read_trajectories(DATA / "ucy/zara01/obsmat.txt", format="eth_obsmat", fps=50)
    assert df.attrs["fps"] == 50.0 and df.attrs["dt_s"] == pytest.approx(0.2)


# --------------------------------------------------------------------------- Social-GAN

def test_sgan_published_and_physical_time():
    path = DATA / "eth_ucy_sgan" / "all_data" / "biwi_eth.txt"
    pub = read_trajectories(path, format="sgan_txt")
    phy = read_trajectories(path, format="sgan_txt", time="physical")
    assert pub.attrs["dt_s"] == pytest.approx(0.4)
    assert phy.attrs["fps"] == 15.0 and phy.attrs["dt_s"] == pytest.approx(10 / 15)
    sp_pub = np.nanmedian(np.hypot(pub[schema.VX], pub[schema.VY]))
    sp_phy = np.nanmedian(np.hypot(phy[schema.VX], phy[schema.VY]))
    assert sp_pub == pytest.approx(2.45, abs=0.01)  # MANIFEST, at 0.4 s
    assert sp_phy == pytest.approx(sp_pub * 0.4 / (10 / 15))
    assert sp_phy == pytest.approx(1.47, abs=0.03)  # obsmat's physical median speed
    # physical time changes nothing for the 25 fps sequences
    hotel = read_trajectories(DATA / "eth_ucy_sgan/all_data/biwi_hotel.txt", format="sgan_txt",
                              time="physical")
    assert hotel.attrs["fps"] == 25.0
    with pytest.raises(InputError, match="not both"):
        read_trajectories(path, format="sgan_txt", time="physical", fps=15)
    with pytest.raises(InputError, match="time="):
        read_trajectories(path, format="sgan_txt", time="video")


def test_sgan_reads_space_separated_copies(tmp_path):
    text = "".join(f"{10 * k} 1.0  {0.5 * k}   2.0\n" for k in range(12))
    df = read_trajectories(write(tmp_path, "spaces.txt", text), format="sgan_txt")
    assert np.allclose(df[schema.VX].dropna(), 1.25)


# --------------------------------------------------------------------------- HERMES

HERMES_FILES = sorted(p for p in (DATA / "hermes").glob("*/*.txt")
                      if p.parent.name != "juelich_25fps")


def test_hermes_all_files_metres_corridor_speed():
    assert len(HERMES_FILES) == 25
    for path in HERMES_FILES:
        df = read_trajectories(path, format="hermes_txt")
        x, y = df[schema.X], df[schema.Y]
        # corridor axis along y (no swap), about 14 m long; 1.5-7 m across incl. entrances
        assert 12.0 < y.max() - y.min() < 15.5, path.name
        assert 1.5 < x.max() - x.min() < 7.0, path.name
        speed = np.nanmedian(np.hypot(df[schema.VX], df[schema.VY]))
        assert 0.2 <= speed <= 2.5, path.name
        height = df.groupby(schema.AGENT_ID)[schema.Z]
        assert (height.nunique() == 1).all()  # body height: constant per pedestrian
        assert 1.4 < df[schema.Z].min() and df[schema.Z].max() < 2.0


def test_hermes_first_row_keeps_file_axes():
    # first line of the file: "1 218 129.748 787.177 155.467" (cm)
    df = read_trajectories(DATA / "hermes/bottleneck/uo-180-180-070.txt", format="hermes_txt")
    row = df.iloc[0]
    assert (row[schema.AGENT_ID], row[schema.FRAME]) == (1, 218)
    assert row[schema.X] == pytest.approx(1.29748) and row[schema.Y] == pytest.approx(7.87177)
    assert row[schema.Z] == pytest.approx(1.55467) and row[schema.T] == pytest.approx(218 / 16)


def test_hermes_header_must_agree(tmp_path):
    body = "".join(f"1 {k} {8.0 * k} 0.0 170\n" for k in range(20))
    ok = write(tmp_path, "ok.txt", "# framerate: 16 fps\n# id frame x/cm y/cm z/cm\n" + body)
    assert read_trajectories(ok, format="hermes_txt").attrs["fps"] == 16.0
    bad = write(tmp_path, "bad.txt", "# framerate: 25 fps\n" + body)
    with pytest.raises(TrajectoryFormatError, match="conflicts") as info:
        read_trajectories(bad, format="hermes_txt", fps=16)
    assert info.value.line == 1


# --------------------------------------------------------------------------- PeTrack headers

JUELICH = DATA / "hermes" / "juelich_25fps"


def test_petrack_header_conflicts():
    with pytest.raises(TrajectoryFormatError, match="header frame rate 25 fps conflicts") as e:
        read_trajectories(JUELICH / "040_c_56_h-.txt", format="petrack_txt", fps=16)
    assert e.value.line == 5 and str(JUELICH / "040_c_56_h-.txt") in str(e.value)
    with pytest.raises(TrajectoryFormatError, match="header unit 'cm' conflicts") as e:
        read_trajectories(JUELICH / "bi_corr_400_b_03.txt", format="petrack_txt", unit="m")
    assert e.value.line == 5
    # agreeing arguments are fine
    df = read_trajectories(JUELICH / "bi_corr_400_b_03.txt", format="petrack_txt", fps=25,
                           unit="cm")
    assert df[schema.X].min() == pytest.approx(-5.6247, abs=5e-5)  # MANIFEST: -562.47 cm


def test_petrack_missing_facts():
    path = JUELICH / "traj_UNI_CORR_500_01.txt"
    with pytest.raises(TrajectoryFormatError, match="no unit"):
        read_trajectories(path, format="petrack_txt")
    with pytest.raises(TrajectoryFormatError, match="conflicts"):
        read_trajectories(path, format="petrack_txt", unit="m", fps=30)


def test_petrack_without_header(tmp_path):
    body = "".join(f"3\t{k}\t{0.05 * k:.3f}\t1.0\n" for k in range(30))
    path = write(tmp_path, "plain.txt", body)
    with pytest.raises(TrajectoryFormatError, match="no frame rate"):
        read_trajectories(path, format="petrack_txt", unit="m")
    df = read_trajectories(path, format="petrack_txt", unit="m", fps=25)
    assert schema.Z not in df.columns  # a 4-column file has no z
    assert np.allclose(df[schema.VX].dropna(), 1.25)
