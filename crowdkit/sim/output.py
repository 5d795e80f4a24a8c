"""Writers: UMANS CSV (one ``output_<id>.csv`` per agent) and the canonical Parquet table."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from crowdkit import schema as S
from crowdkit.errors import InputError


def write_umans_csv(trajectories: pd.DataFrame, *, out_dir: str | Path,
                    with_direction: bool = False) -> list[Path]:
    """One headerless CSV per agent, rows ``t,x,y`` (2020 UMANS) or ``t,x,y,dir_x,dir_y`` (MIT)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cols = [S.T, S.X, S.Y] + (["dir_x", "dir_y"] if with_direction else [])
    missing = [c for c in cols if c not in trajectories.columns]
    if missing:
        raise InputError(f"trajectory table lacks columns {missing}")
    paths = []
    for aid, g in trajectories.groupby(S.AGENT_ID, sort=True):
        p = out / f"output_{int(aid)}.csv"
        np.savetxt(p, g.sort_values(S.FRAME)[cols].to_numpy(), delimiter=",", fmt="%.10g")
        paths.append(p)
    return paths


def write_parquet(trajectories: pd.DataFrame, *, path: str | Path) -> Path:
    """The canonical table as Parquet, with ``dt_s``/``fps``/``source`` in the file metadata."""
    import json

    import pyarrow as pa
    import pyarrow.parquet as pq

    S.validate_trajectories(trajectories)
    table = pa.Table.from_pandas(trajectories, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta[b"crowdkit"] = json.dumps({k: v for k, v in trajectories.attrs.items()}).encode()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(table.replace_schema_metadata(meta), path)
    return path
