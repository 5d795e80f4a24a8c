"""UCY vsp splines in metres versus the Social-GAN files of the same sequences (MANIFEST F-H).

Tolerance: 2 cm on every common point, and on the median. What we measure is far below that:
max 0.17 mm, median 0.08 mm (H.txt's 8-digit coefficients differ slightly from the mapping the
Social-GAN files were made with; e.g. zara01 id 1 frame 0: 13.448740 m versus 13.448721 m).
MANIFEST's "max 0.41 m at a few points" are the Social-GAN end samples that lie outside a
spline's control-point span: Social-GAN extrapolates there, our default ``ends="within"``
does not produce them at all, and ``ends="sgan"`` reproduces them row for row.
"""

from __future__ import annotations

import numpy as np
import pytest

from crowdkit import schema
from crowdkit.io import read_trajectories

from .conftest import DATA

PAIRS = [
    ("zara01", "crowds_zara01"),
    ("zara02", "crowds_zara02"),
    ("zara03", "crowds_zara03"),
    ("students01", "students001"),
    ("students03", "students003"),
    ("uni_examples", "uni_examples"),
]
TOL_M = 0.02
KEY = [schema.AGENT_ID, schema.FRAME]


def _pair(vsp: str, sgan: str, **kw):
    a = read_trajectories(DATA / "ucy" / vsp / "annotation.vsp", format="ucy_vsp", **kw)
    b = read_trajectories(DATA / "eth_ucy_sgan" / "all_data" / f"{sgan}.txt", format="sgan_txt")
    m = a.merge(b, on=KEY, how="outer", suffixes=("", "_sgan"), indicator=True)
    return a, b, m


@pytest.mark.parametrize("vsp,sgan", PAIRS, ids=[p[0] for p in PAIRS])
def test_vsp_within_span_matches_sgan(vsp, sgan):
    a, b, m = _pair(vsp, sgan)
    assert set(m["_merge"]) <= {"both", "right_only"}  # every vsp sample is in Social-GAN
    both = m[m["_merge"] == "both"]
    err = np.hypot(both[schema.X] - both["x_sgan"], both[schema.Y] - both["y_sgan"])
    assert len(both) == len(a)
    assert np.median(err) < TOL_M and err.max() < TOL_M
    # The Social-GAN extras are end samples only: at a track's first or last frame there.
    extra = m[m["_merge"] == "right_only"]
    ends = b.groupby(schema.AGENT_ID)[schema.FRAME].agg(["min", "max"])
    e = extra.join(ends, on=schema.AGENT_ID)
    assert ((e[schema.FRAME] == e["min"]) | (e[schema.FRAME] == e["max"])).all()
    assert len(extra) <= 2 * b[schema.AGENT_ID].nunique()


@pytest.mark.parametrize("vsp,sgan", PAIRS, ids=[p[0] for p in PAIRS])
def test_vsp_sgan_ends_reproduce_sgan_rows(vsp, sgan):
    a, b, m = _pair(vsp, sgan, ends="sgan")
    assert (m["_merge"] == "both").all()
    assert len(a) == len(b)
    err = np.hypot(m[schema.X] - m["x_sgan"], m[schema.Y] - m["y_sgan"])
    assert err.max() < TOL_M


def test_default_homography_is_students03(tmp_path):
    """An explicit matrix equal to ucy/students03/H.txt gives the same table as the default."""
    h = np.loadtxt(DATA / "ucy" / "students03" / "H.txt")
    path = DATA / "ucy" / "zara01" / "annotation.vsp"
    a = read_trajectories(path, format="ucy_vsp")
    b = read_trajectories(path, format="ucy_vsp", homography=h)
    assert np.array_equal(a[[schema.X, schema.Y]].to_numpy(), b[[schema.X, schema.Y]].to_numpy())
    # and a 2x scale in H doubles the metric coordinates around the offset
    h2 = h.copy()
    h2[:2, :2] *= 2
    c = read_trajectories(path, format="ucy_vsp", homography=h2, check_units=False)
    assert np.allclose(c[schema.X] - h[0, 2], 2 * (a[schema.X] - h[0, 2]))
