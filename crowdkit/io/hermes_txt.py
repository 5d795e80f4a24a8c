"""HERMES 2009 corridor/bottleneck/ring trajectories (PeTrack output, OpenTraj copies): F-HERMES.

Format: 5 whitespace-separated columns ``id frame x y z``, CRLF line endings, no header in the
shipped copies (copies from the Jülich archive may carry ``#`` lines; they are skipped, and a
frame rate or unit they state must agree with the effective fps/unit, else an error).

- Units: centimetres -> converted to metres on read (``unit="cm"`` default).
- Frame rate: 16 fps (OpenTraj HERMES README, "frame rate is 1/16s"); dt_s = 1/16 s.
- ``z`` is constant per pedestrian (141-199 cm): the body height. It is kept as column ``z``
  in metres; it is not a coordinate.
- Axes: the file's x/y are kept as they are (corridor axis along y, x across). OpenTraj's
  HERMES loader swaps x and y; we do not, so that positions match PedPy and the Jülich archive.
  Swap explicitly downstream if a figure wants the corridor horizontal.
- Velocities: backward differences per agent, NaN at a track's first sample and after a gap
  (see ``crowdkit.io._common``).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from crowdkit.io import _common as c

FORMAT = "hermes_txt"
READER_VERSION = f"{FORMAT}/1"
DEFAULT_FPS = 16.0
DEFAULT_UNIT = "cm"
DEFAULT_DATASET = "hermes"


def read(
    path: str | Path,
    *,
    fps: float | None = None,
    unit: str | None = None,
    dataset: str | None = None,
    scene: str | None = None,
    check_units: bool = True,
    outliers: str = "error",
) -> pd.DataFrame:
    """Read a HERMES ``id frame x y z`` file into the canonical table (metres, t = frame / fps)."""

    def rate(p: Path, data: bytes) -> tuple[float, str]:
        facts = c.parse_hash_header(data)
        return c.resolve_fps_unit(
            facts,
            fps=DEFAULT_FPS if fps is None and facts.fps is None else fps,
            unit=DEFAULT_UNIT if unit is None and facts.unit is None else unit,
            path=p,
        )

    return c.read_columns(path, format=FORMAT, rate=rate, dataset=dataset or DEFAULT_DATASET,
                          scene=scene, reader_version=READER_VERSION, check_units=check_units,
                          outliers=outliers)
