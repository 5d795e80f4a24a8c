"""write_parquet / read_parquet keep data, dtypes and attrs (in the file's key-value metadata)."""

from __future__ import annotations

import json

import pandas as pd
import pyarrow.parquet as pq
import pytest

from crowdkit import schema
from crowdkit.errors import TrajectoryFormatError
from crowdkit.io import read_parquet, read_trajectories, write_parquet

from .conftest import DATA

CASES = [
    ("hermes/ring_corridor/ug-180-015.txt", "hermes_txt", {}),  # extra column z
    ("eth_ucy_sgan/val/biwi_eth_val.txt", "sgan_txt", {"time": "physical"}),
    ("eth/seq_eth/obsmat.txt", "eth_obsmat", {}),
]


@pytest.mark.parametrize("rel,fmt,kw", CASES, ids=[c[1] for c in CASES])
def test_round_trip(tmp_path, rel, fmt, kw):
    df = read_trajectories(DATA / rel, format=fmt, **kw)
    out = write_parquet(df, tmp_path / "t.parquet")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.parquet"]  # no temporary left
    back = read_parquet(out)
    pd.testing.assert_frame_equal(back, df, check_exact=True)
    for col, dtype in schema.DTYPES.items():
        assert str(back[col].dtype) == dtype
    assert back.attrs == df.attrs
    meta = pq.read_schema(out).metadata
    assert json.loads(meta[b"crowdkit.fps"]) == df.attrs["fps"]
    assert json.loads(meta[b"crowdkit.sha256"]) == df.attrs["sha256"]
    assert json.loads(meta[b"crowdkit.reader_version"]) == df.attrs["reader_version"]


def test_read_parquet_missing_or_broken(tmp_path):
    with pytest.raises(TrajectoryFormatError, match="not found"):
        read_parquet(tmp_path / "none.parquet")
    broken = tmp_path / "broken.parquet"
    broken.write_bytes(b"not parquet at all")
    with pytest.raises(TrajectoryFormatError, match="not a readable Parquet") as info:
        read_parquet(broken)
    assert str(broken) in str(info.value)


def test_reads_attrs_of_a_plain_pandas_parquet(tmp_path):
    df = read_trajectories(DATA / "eth_ucy_sgan/val/uni_examples_val.txt", format="sgan_txt")
    df.to_parquet(tmp_path / "plain.parquet")
    back = read_parquet(tmp_path / "plain.parquet")
    assert back.attrs == df.attrs
    pd.testing.assert_frame_equal(back, df)
