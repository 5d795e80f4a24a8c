"""ETH / Hotel ``obsmat.txt`` (BIWI Walking Pedestrians, EWAP annotation): F-OBSMAT.

Format: 8 whitespace-separated floats ``frame ped_id pos_x pos_z pos_y v_x v_z v_y`` (note the
order x, z, y), scientific notation, CRLF. Ground-plane metres; ``pos_z``/``v_z`` are always 0
and dropped.

Velocities (``velocities=``): ``"file"`` (default) keeps the file's v_x, v_y. Checked against the
positions: in the ETH/Hotel files they are **central differences**
v_k = (p_{k+1} - p_{k-1}) / (2 dt) at interior samples (about 90 % of rows agree to 1e-4 m/s),
so they depend on the next position; the derived UCY files differ (zara01: backward
differences, students03: forward differences). A prediction input must not see the future:
pass ``velocities="backward"`` there, which recomputes ``crowdkit.schema.backward_velocities``
(NaN at a track's first sample and after a gap) like the other readers.

Time: annotations are at 2.5 Hz (0.4 s, ``info.txt``), and ``frame`` is the video frame index.
So the video rate is fps = (frame step) x 2.5: seq_eth steps by 6 -> 15 fps, seq_hotel by 10 ->
25 fps. ``t = frame / fps`` is then physical seconds, 0.4 s apart in both sequences. The step is
the most common frame difference inside tracks; an explicit ``fps=`` overrides the inference.
The same reader reads the derived UCY ``obsmat.txt`` files (step 10 -> 25 fps, LF endings).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from crowdkit.errors import InputError
from crowdkit.io import _common as c

FORMAT = "eth_obsmat"
READER_VERSION = f"{FORMAT}/1"
ANNOTATION_HZ = 2.5
DEFAULT_UNIT = "m"
DEFAULT_DATASET = "eth_ucy"
VELOCITY_SOURCES = ("file", "backward")


def read(
    path: str | Path,
    *,
    fps: float | None = None,
    unit: str | None = None,
    dataset: str | None = None,
    scene: str | None = None,
    annotation_hz: float = ANNOTATION_HZ,
    velocities: str = "file",
    check_units: bool = True,
    outliers: str = "error",
) -> pd.DataFrame:
    """Read an obsmat file into the canonical table; fps inferred as frame step x annotation_hz."""

    def rate(p: Path, data: bytes) -> tuple[float | None, str]:
        if velocities not in VELOCITY_SOURCES:
            raise InputError(f"velocities={velocities!r} for {p} is not one of {VELOCITY_SOURCES}",
                             argument="velocities")
        return (None if fps is None else c.check_positive(fps, name="fps", path=p),
                unit or DEFAULT_UNIT)

    return c.read_columns(
        path, format=FORMAT, rate=rate, dataset=dataset or DEFAULT_DATASET, scene=scene,
        reader_version=READER_VERSION, check_units=check_units,
        outliers=outliers,
        file_velocities=velocities == "file",
        fps_per_step=None if fps is not None else c.check_positive(
            annotation_hz, name="annotation_hz", path=Path(path)))
