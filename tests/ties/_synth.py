"""Hand-built canonical tables for the ties tests (positions given, velocities derived)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from crowdkit import schema


def make_traj(tracks: dict[int, tuple], *, rate_hz: float = 16.0, frame_step: int = 1,
              scene: str = "s", dataset: str = "synthetic") -> pd.DataFrame:
    """tracks: {agent_id: (samples, x, y)} with integer sample numbers; frame = sample * step.

    Velocities are crowdkit.schema.backward_velocities (NaN at each track's first sample).
    """
    parts = []
    for aid, (s, x, y) in tracks.items():
        s = np.asarray(s, dtype=np.int64)
        parts.append(pd.DataFrame({
            schema.FRAME: s * frame_step, schema.AGENT_ID: np.int64(aid),
            schema.X: np.asarray(x, float) * np.ones(s.size),
            schema.Y: np.asarray(y, float) * np.ones(s.size),
        }))
    df = pd.concat(parts, ignore_index=True)
    fps = rate_hz * frame_step
    df[schema.T] = df[schema.FRAME] / fps
    df[schema.DATASET] = pd.array([dataset] * len(df), dtype="string")
    df[schema.SCENE] = pd.array([scene] * len(df), dtype="string")
    df = df.sort_values([schema.AGENT_ID, schema.FRAME], ignore_index=True)
    df[schema.VX] = np.nan
    df[schema.VY] = np.nan
    df = schema.backward_velocities(df)
    df = df[list(schema.CANONICAL_COLUMNS)].astype(schema.DTYPES)
    df.attrs.update({schema.META_FPS: fps, schema.META_DT: 1.0 / rate_hz})
    return df


def walker(n: int, *, x0: float, y0: float, vx: float, vy: float, rate_hz: float, start: int = 0):
    """Straight constant-velocity track over samples start..start+n-1."""
    s = np.arange(start, start + n)
    t = (s - start) / rate_hz
    return s, x0 + vx * t, y0 + vy * t
