"""Readers of the shipped trajectory formats into the canonical table, and its Parquet storage.

``read_trajectories(path, format=...)`` dispatches to one module per source format:

==============  ============================================================  ==========
format          files                                                          module
==============  ============================================================  ==========
eth_obsmat      ETH/Hotel ``obsmat.txt`` (and the derived UCY obsmat files)   eth_obsmat
ucy_vsp         UCY ``annotation.vsp`` splines -> 2.5 Hz, metres              ucy_vsp
sgan_txt        Social-GAN / Trajectron++ 4-column benchmark files            sgan_txt
hermes_txt      HERMES ``id frame x y z`` (cm, 16 fps)                        hermes_txt
petrack_txt     Jülich/PeTrack files with ``#`` headers (fps, units)          petrack_txt
==============  ============================================================  ==========

The four columnar formats are rows of ``crowdkit.io._common.LAYOUTS`` read by one skeleton,
``read_columns``; each module adds only its frame-rate and unit rule. Every reader returns rows
sorted by (agent_id, frame) with the dtypes of
``crowdkit.schema.DTYPES`` and sets ``attrs`` fps, dt_s, source, sha256, reader_version.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pandas as pd

from crowdkit.errors import InputError
from crowdkit.io import eth_obsmat, hermes_txt, petrack_txt, sgan_txt, ucy_vsp
from crowdkit.io._common import sha256_file
from crowdkit.io.export import individual_speed, to_pedpy, write_jupedsim_sqlite
from crowdkit.io.parquet import TRAJECTORIES, read_parquet, write_parquet

FORMATS: dict[str, Callable[..., pd.DataFrame]] = {
    eth_obsmat.FORMAT: eth_obsmat.read,
    ucy_vsp.FORMAT: ucy_vsp.read,
    sgan_txt.FORMAT: sgan_txt.read,
    hermes_txt.FORMAT: hermes_txt.read,
    petrack_txt.FORMAT: petrack_txt.read,
}

__all__ = ["FORMATS", "TRAJECTORIES", "read_trajectories", "read_parquet", "write_parquet",
           "sha256_file", "individual_speed", "to_pedpy", "write_jupedsim_sqlite"]


def read_trajectories(
    path: str | Path,
    *,
    format: str,
    fps: float | None = None,
    unit: str | None = None,
    dataset: str | None = None,
    scene: str | None = None,
    **options,
) -> pd.DataFrame:
    """Read one trajectory file of the named ``format`` into the canonical table.

    ``fps`` / ``unit`` (``"m"``, ``"cm"``, ``"mm"``) override or complete what the format
    implies (each reader's docstring says how); ``dataset`` / ``scene`` name the rows
    (defaults: the format's dataset family and the file's scene name). Reader-specific
    ``options`` (e.g. ``time="physical"`` for sgan_txt, ``homography=`` for ucy_vsp,
    ``check_units=False``) are passed through.
    """
    try:
        reader = FORMATS[format]
    except (KeyError, TypeError):
        raise InputError(
            f"unknown trajectory format {format!r}; known formats: {', '.join(sorted(FORMATS))}",
            argument="format",
        ) from None
    return reader(path, fps=fps, unit=unit, dataset=dataset, scene=scene, **options)
