"""Jülich / PeTrack trajectory files with ``#`` headers (Jülich data archive): F-JUELICH25.

Format: ``id frame x y [z]`` whitespace-separated (tabs or spaces), ``#`` header/comment lines.
The leading ``#`` block may state the frame rate (``# framerate: 25 fps`` / ``25.00``) and the
unit through the column labels (``# id frame x/m y/m z/m`` or ``x/cm``).

Header versus arguments, as in PedPy's ``load_trajectory``: a header value and an explicit
``fps=``/``unit=`` that differ is an error (naming the header line); when the header says
nothing, the argument decides; when neither says, a clear error asks for the argument.
(``traj_UNI_CORR_500_01.txt`` states 25 fps but no unit: read it with ``unit="m"``.)
Unlike PedPy, blank lines inside the header block do not end it.

Coordinates are converted to metres; a 5th column is kept as ``z`` in metres (position height
or body height, per the file's own comment). Velocities: backward differences (NaN at a track's
first sample and after a gap).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from crowdkit.io import _common as c

FORMAT = "petrack_txt"
READER_VERSION = f"{FORMAT}/1"
DEFAULT_DATASET = "juelich"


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
    """Read a PeTrack ``id frame x y [z]`` file; header facts must agree with fps/unit."""

    def rate(p: Path, data: bytes) -> tuple[float, str]:
        return c.resolve_fps_unit(c.parse_hash_header(data), fps=fps, unit=unit, path=p)

    return c.read_columns(path, format=FORMAT, rate=rate, dataset=dataset or DEFAULT_DATASET,
                          scene=scene, reader_version=READER_VERSION, check_units=check_units,
                          outliers=outliers)
