"""Social-GAN / Trajectron++ ETH-UCY benchmark files: F-SGAN4.

Format: 4 tab-separated columns ``frame ped_id x y`` (floats such as ``780``, ``1.0``), LF, metres,
rows sorted by frame, frame step 10. Parsed as whitespace-separated, so space-separated copies
read too. Velocities: backward differences per agent (NaN at a track's first sample and after a
gap, see ``crowdkit.io._common``).

Time convention (``time=``):

- ``"published"`` (default): every file has a 25 fps frame counter, so 10 frames = 0.4 s
  (2.5 Hz, 8 observed + 12 predicted steps = 3.2 s + 4.8 s). This is what Social-GAN,
  Trajectron++ and the published ADE/FDE tables use, so it is the default.
- ``"physical"``: the biwi_eth files (``biwi_eth*.txt``) come from the seq_eth video whose frame
  counter runs at 15 fps, so their 10-frame step is really 0.667 s (MANIFEST F-SGAN4: median speed
  2.45 m/s at 0.4 s versus 1.47 m/s from obsmat). With ``"physical"`` those files get fps = 15,
  dt_s = 0.667 s; the others keep 25 fps. Use ``eth/seq_eth/obsmat.txt`` for physical ETH data.

An explicit ``fps=`` overrides both conventions (it may not be combined with ``time="physical"``).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from crowdkit.errors import InputError
from crowdkit.io import _common as c

FORMAT = "sgan_txt"
READER_VERSION = f"{FORMAT}/1"
NOMINAL_FPS = 25.0  # published convention: 10 frames = 0.4 s
SEQ_ETH_VIDEO_FPS = 15.0  # seq_eth frame counter (obsmat step 6 = 0.4 s)
DEFAULT_UNIT = "m"
DEFAULT_DATASET = "eth_ucy_sgan"
TIME_CONVENTIONS = ("published", "physical")


def physical_fps(path: Path) -> float:
    """The true frame-counter rate of a Social-GAN file: 15 fps for biwi_eth*, 25 fps otherwise."""
    return SEQ_ETH_VIDEO_FPS if path.name.lower().startswith("biwi_eth") else NOMINAL_FPS


def read(
    path: str | Path,
    *,
    fps: float | None = None,
    unit: str | None = None,
    dataset: str | None = None,
    scene: str | None = None,
    time: str = "published",
    check_units: bool = True,
    outliers: str = "error",
) -> pd.DataFrame:
    """Read a Social-GAN ``frame id x y`` file into the canonical table (t = frame / fps)."""

    def rate(p: Path, data: bytes) -> tuple[float, str]:
        if time not in TIME_CONVENTIONS:
            raise InputError(f"time={time!r} for {p} is not one of {TIME_CONVENTIONS}",
                             argument="time")
        if fps is not None and time == "physical":
            raise InputError(f"give either fps= or time='physical' for {p}, not both",
                             argument="fps")
        if fps is not None:
            return c.check_positive(fps, name="fps", path=p), unit or DEFAULT_UNIT
        return (physical_fps(p) if time == "physical" else NOMINAL_FPS), unit or DEFAULT_UNIT

    return c.read_columns(path, format=FORMAT, rate=rate, dataset=dataset or DEFAULT_DATASET,
                          scene=scene, reader_version=READER_VERSION, check_units=check_units,
                          outliers=outliers)
