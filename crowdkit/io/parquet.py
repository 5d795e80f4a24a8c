"""Parquet storage of the canonical table, with its attrs in the file's key-value metadata.

Each attr (fps, dt_s, source, sha256, reader_version, and any other JSON-serialisable one) is
stored under the key ``crowdkit.<name>`` as JSON, next to pyarrow's own ``pandas`` metadata, so
other tools see them with ``pyarrow.parquet.read_schema(path).metadata``. The file is written to
a temporary sibling and renamed into place, so a crash never leaves a half-written Parquet.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from crowdkit import schema
from crowdkit.errors import InputError, TrajectoryFormatError

META_PREFIX = "crowdkit."
TRAJECTORIES = "trajectories.parquet"  # the file name of a stage's canonical table


def write_parquet(df: pd.DataFrame, path: str | Path) -> Path:
    """Write ``df`` (index dropped) and ``df.attrs`` to ``path`` atomically; returns the path."""
    p = Path(path)
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    for key, value in df.attrs.items():
        try:
            meta[(META_PREFIX + str(key)).encode()] = json.dumps(value).encode()
        except TypeError:
            raise InputError(f"attr {key!r} = {value!r} is not JSON-serialisable") from None
    table = table.replace_schema_metadata(meta)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    try:
        pq.write_table(table, tmp)
        os.replace(tmp, p)
    finally:
        if tmp.exists():
            tmp.unlink()
    return p


def read_parquet(path: str | Path) -> pd.DataFrame:
    """Read a table written by ``write_parquet``: same columns, canonical dtypes, same attrs."""
    p = Path(path)
    if not p.is_file():
        raise TrajectoryFormatError("Parquet file not found", path=p)
    try:
        table = pq.read_table(p)
    except (pa.ArrowInvalid, OSError) as exc:
        raise TrajectoryFormatError(f"not a readable Parquet file ({exc})", path=p) from None
    meta = table.schema.metadata or {}
    attrs = {}
    for key, value in meta.items():
        k = key.decode()
        if k.startswith(META_PREFIX):
            attrs[k[len(META_PREFIX):]] = json.loads(value.decode())
    if not attrs and b"PANDAS_ATTRS" in meta:
        # A file written by DataFrame.to_parquet: pandas keeps attrs under its own key.
        attrs = dict(json.loads(meta[b"PANDAS_ATTRS"].decode()))
    df = table.to_pandas()
    # pandas may map Arrow strings to its default "str" dtype: restore the canonical dtypes.
    for col, dtype in schema.DTYPES.items():
        if col in df.columns and str(df[col].dtype) != dtype:
            df[col] = df[col].astype(dtype)
    df.attrs = attrs
    return df
