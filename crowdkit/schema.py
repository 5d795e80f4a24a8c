"""The canonical trajectory table: one row per agent per frame.

Columns (SI units, converted on read, never later)::

    dataset (str), scene (str), frame (int64), t (float64, s), agent_id (int64),
    x, y (float64, m), vx, vy (float64, m/s; NaN where undefined)

plus optional columns (e.g. ``z`` body height in m for HERMES, ``is_robot``).
Table-level facts travel in ``DataFrame.attrs`` and in the Parquet metadata:
``fps`` (native frame rate of the ``frame`` counter's sampling, Hz),
``dt_s`` (seconds between consecutive annotated samples), ``source``,
``sha256`` and ``reader_version``.
"""

from __future__ import annotations

from typing import Final

import numpy as np
import pandas as pd

from crowdkit.errors import InputError

DATASET: Final = "dataset"
SCENE: Final = "scene"
FRAME: Final = "frame"
T: Final = "t"
AGENT_ID: Final = "agent_id"
X: Final = "x"
Y: Final = "y"
VX: Final = "vx"
VY: Final = "vy"
Z: Final = "z"
IS_ROBOT: Final = "is_robot"

CANONICAL_COLUMNS: Final = (DATASET, SCENE, FRAME, T, AGENT_ID, X, Y, VX, VY)
DTYPES: Final = {
    DATASET: "string",
    SCENE: "string",
    FRAME: "int64",
    T: "float64",
    AGENT_ID: "int64",
    X: "float64",
    Y: "float64",
    VX: "float64",
    VY: "float64",
}

# Keys of DataFrame.attrs / Parquet metadata.
META_FPS: Final = "fps"
META_DT: Final = "dt_s"
META_SOURCE: Final = "source"
META_SHA256: Final = "sha256"
META_READER_VERSION: Final = "reader_version"


def validate_trajectories(df: pd.DataFrame) -> None:
    """Raise InputError unless ``df`` is a canonical table (columns,
    dtypes, unique keys, finite x/y)."""
    missing = [c for c in CANONICAL_COLUMNS if c not in df.columns]
    if missing:
        raise InputError(f"trajectory table lacks columns {missing}")
    for col, dtype in DTYPES.items():
        if str(df[col].dtype) != dtype:
            raise InputError(f"column '{col}' has dtype {df[col].dtype}, expected {dtype}")
    if not np.isfinite(df[[X, Y]].to_numpy()).all():
        raise InputError("x/y contain NaN or inf")
    if df.duplicated([DATASET, SCENE, FRAME, AGENT_ID]).any():
        raise InputError("duplicate (dataset, scene, frame, agent_id) rows")


def require_agents(df: pd.DataFrame, n: int, *, what: str) -> None:
    """InputError unless ``df`` holds at least ``n`` agents, naming its source and what needs
    them (a stage's minimum: e.g. a robot and one other agent)."""
    agents = int(df[AGENT_ID].nunique())
    if agents < n:
        raise InputError(f"{df.attrs.get(META_SOURCE, 'trajectory table')}: {len(df)} rows of "
                         f"{agents} agents; {what} needs at least {n} agents")


def frame_rate(df: pd.DataFrame) -> float:
    """The sampling rate 1/dt_s of a canonical table, in Hz (2.5 for ETH/UCY, 16 for HERMES)."""
    try:
        return 1.0 / float(df.attrs[META_DT])
    except KeyError as exc:
        raise InputError("trajectory table has no 'dt_s' in attrs; read it with "
                         "crowdkit.io") from exc


def backward_velocities(df: pd.DataFrame) -> pd.DataFrame:
    """Fill vx, vy by backward differences per agent: v_k = (x_k - x_{k-1}) / (t_k - t_{k-1}).

    The first sample of each track (and the sample after a gap's start) uses only the past,
    so it is NaN at a track's first sample: no value ever depends on a later position.
    Expects rows sorted by (agent_id, frame); returns a new frame.
    """
    out = df.copy()
    g = out.groupby(AGENT_ID, sort=False)
    dt = g[T].diff()
    out[VX] = (g[X].diff() / dt).astype("float64")
    out[VY] = (g[Y].diff() / dt).astype("float64")
    return out


def string_column(value: str, n: int) -> pd.api.extensions.ExtensionArray:
    """A "string"-dtype column of one repeated value (a C-level take, not n Python objects)."""
    return pd.array([str(value)], dtype="string").take(np.zeros(n, dtype=np.intp))
