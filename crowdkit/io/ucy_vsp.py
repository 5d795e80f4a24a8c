"""UCY Crowds-by-Example ``annotation.vsp`` splines: F-VSP, mapped to Social-GAN metres (F-H).

Format (CRLF): first line ``N - the number of splines``; per pedestrian a line
``K - Num of control points`` and K lines ``x y frame gaze - (2D point, m_id)``; everything after
`` - `` is a comment. x, y are pixels with the origin at the centre of the 720x576 frame
(row = 288 - y); frame is the 25 fps video frame; gaze is the head direction in degrees.
Spline i (1-based, in file order) is pedestrian i, the id used by the Social-GAN and obsmat files.

``read``: control points linearly interpolated at the video frames that are multiples of
``sample_step=10`` (2.5 Hz, dt_s = 0.4 s; ``ends="within"`` inside each span, ``ends="sgan"``
the Social-GAN preprocessing); the homography H (default ``ucy/students03/H.txt``, any 3x3 via
``homography=``) applied to the centred (x, y, 1): [X, Y, W] = H [x, y, 1]^T, position
(X/W, Y/W) in m; backward-difference velocities (NaN at a track's first sample). Frame numbers
stay the video frames, t = frame / 25 s; obstacle sections after the splines are ignored. A file
whose coordinates are not centred pixels (arxiepiskopi) is refused with a TrajectoryFormatError
unless ``homography=`` is given; ``read_control_points`` reads any vsp unmapped. The choices and
how they match the Social-GAN files: docs/ingest.md.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from crowdkit.errors import InputError, TrajectoryFormatError
from crowdkit.io import _common as c, plausibility

FORMAT = "ucy_vsp"
READER_VERSION = f"{FORMAT}/1"
VIDEO_FPS = 25.0
SAMPLE_STEP = 10  # video frames between samples: 25 fps / 10 = 2.5 Hz
DEFAULT_DATASET = "ucy"
DEFAULT_HOMOGRAPHY = Path("..") / "students03" / "H.txt"
FRAME_HALF_WIDTH_PX = 360.0
# Centred-pixel files span hundreds of pixels; a file whose |x|, |y| all stay below this is not
# in centred pixels (the arxiepiskopi quirk).
MIN_PIXEL_SPAN = 50.0

MAX_FRAME = 2.0**53  # beyond, a float no longer holds every integer
MAX_SAMPLES_PER_SPLINE = 1_000_000  # 4.6 days at 2.5 Hz: a longer span is a broken frame number
SPLINE_ENDS = ("within", "sgan")
CONTROL_COLUMNS = ("agent_id", "frame", "x_px", "y_px", "gaze_deg", "line")


def _fields(line: str) -> list[str]:
    """The data part of a vsp line (before the ' - ' comment)."""
    return line.split(" - ", 1)[0].split()


def read_control_points(path: str | Path) -> pd.DataFrame:
    """The raw spline control points: agent_id (1-based spline index), frame, x_px, y_px,
    gaze_deg and the file line of each point (for error messages); no mapping, no resampling."""
    p, data = c.load_bytes(path)
    return _parse(p, data)


def _parse(p: Path, data: bytes) -> pd.DataFrame:
    """Fast structural parse; any irregularity is re-read by ``_parse_checked`` for its line."""
    lines = data.decode("utf-8", errors="replace").split("\n")
    fields = [_fields(ln) for ln in lines]
    try:
        n_splines = _count(fields[0])
        pos, starts, counts = 1, [], []
        for _sid in range(1, n_splines + 1):
            while not fields[pos]:  # blank lines between sections
                pos += 1
            k = _count(fields[pos])
            starts.append(pos + 1)
            counts.append(k)
            pos += k + 1
        rows = [i for st, k in zip(starts, counts) for i in range(st, st + k)]
        pts = np.array([fields[i] for i in rows], dtype=np.float64)
        rest = [f for f in fields[pos:] if f]
    except (ValueError, IndexError):
        return _parse_checked(p, lines)
    if (pts.ndim != 2 or pts.shape[1] != 4 or not np.isfinite(pts).all()
            or (rest and not _is_obstacle_section(lines, pos))):
        return _parse_checked(p, lines)
    agent = np.repeat(np.arange(1, n_splines + 1, dtype=np.int64), counts)
    frame = pts[:, 2]
    same = agent[1:] == agent[:-1]
    if ((frame != np.rint(frame)).any() or (np.abs(frame) > MAX_FRAME).any()
            or (same & (np.diff(frame) <= 0)).any()):
        return _parse_checked(p, lines)
    return pd.DataFrame({
        "agent_id": agent, "frame": frame.astype(np.int64), "x_px": pts[:, 0],
        "y_px": pts[:, 1], "gaze_deg": pts[:, 3], "line": np.asarray(rows, dtype=np.int64) + 1,
    })


def _count(f: list[str]) -> int:
    """A count line's integer (``434 - the number of splines``); ValueError otherwise."""
    if len(f) != 1:
        raise ValueError("not a count line")
    n = int(f[0])
    if n < 0:
        raise ValueError("negative count")
    return n


def _is_obstacle_section(lines: list[str], pos: int) -> bool:
    """Whether the first non-blank line at or after ``pos`` opens an obstacle section."""
    for ln in lines[pos:]:
        if ln.strip():
            return "obstacle" in ln.split(" - ", 1)[-1].lower()
    return False


def _parse_checked(p: Path, lines: list[str]) -> pd.DataFrame:
    """Line-by-line parse with precise errors (file and line)."""
    nonempty = [(i + 1, ln) for i, ln in enumerate(lines) if ln.strip()]
    if not nonempty:
        raise TrajectoryFormatError("empty file: no spline count", path=p, line=1)

    def count(lineno: int, line: str, what: str) -> int:
        f = _fields(line)
        try:
            n = int(f[0])
        except (IndexError, ValueError):
            raise TrajectoryFormatError(
                f"expected the {what} (an integer), got {line.strip()!r}", path=p, line=lineno
            ) from None
        if n < 0 or len(f) != 1:
            raise TrajectoryFormatError(
                f"expected the {what} (one non-negative integer), got {line.strip()!r}",
                path=p, line=lineno,
            )
        return n

    n_splines = count(*nonempty[0], "number of splines")
    rows: list[tuple[int, float, float, float, float, int]] = []
    pos = 1
    for sid in range(1, n_splines + 1):
        if pos >= len(nonempty):
            raise TrajectoryFormatError(
                f"truncated file: header announces {n_splines} splines, found {sid - 1}",
                path=p, line=nonempty[-1][0],
            )
        k = count(*nonempty[pos], "number of control points")
        pos += 1
        for j in range(k):
            if pos >= len(nonempty):
                raise TrajectoryFormatError(
                    f"truncated last line/file: spline {sid} announces {k} control points, "
                    f"found {j}", path=p, line=nonempty[-1][0],
                )
            lineno, line = nonempty[pos]
            f = _fields(line)
            if len(f) != 4:
                what = "truncated last line" if pos == len(nonempty) - 1 else "wrong column count"
                raise TrajectoryFormatError(
                    f"{what}: {len(f)} fields, expected 4 (x y frame gaze)", path=p, line=lineno
                )
            try:
                x, y, fr, gz = (float(v) for v in f)
            except ValueError:
                raise TrajectoryFormatError(
                    f"non-numeric field in {line.strip()!r}", path=p, line=lineno
                ) from None
            if not all(math.isfinite(v) for v in (x, y, fr, gz)):
                raise TrajectoryFormatError(
                    f"NaN/non-finite value in {line.strip()!r}", path=p, line=lineno
                )
            if fr != int(fr) or abs(fr) > MAX_FRAME:
                raise TrajectoryFormatError(
                    f"frame must be an integer (|n| <= 2**53), got {f[2]!r}", path=p, line=lineno
                )
            if rows and rows[-1][0] == sid and fr < rows[-1][1]:
                raise TrajectoryFormatError(
                    f"control-point frames of spline {sid} go backwards "
                    f"({rows[-1][1]:g} -> {fr:g})",
                    path=p, line=lineno,
                )
            if rows and rows[-1][0] == sid and fr == rows[-1][1]:
                raise TrajectoryFormatError(
                    f"duplicate (frame, id) = ({int(fr)}, {sid}): also on line {rows[-1][5]}",
                    path=p, line=lineno,
                )
            rows.append((sid, fr, x, y, gz, lineno))
            pos += 1
    if pos < len(nonempty):
        lineno, line = nonempty[pos]
        # students03 appends obstacle sections ("7 - number of line obstacles", cylinders):
        # not trajectories, ignored. Anything else after the splines is an error.
        if "obstacle" in line.split(" - ", 1)[-1].lower():
            pos = len(nonempty)
    if pos < len(nonempty):
        raise TrajectoryFormatError(
            f"data after the {n_splines} announced splines: {line.strip()!r}", path=p, line=lineno
        )
    out = pd.DataFrame(rows, columns=list(CONTROL_COLUMNS))
    out["agent_id"] = out["agent_id"].astype(np.int64)
    out["frame"] = out["frame"].astype(np.int64)
    out["line"] = out["line"].astype(np.int64)
    return out


def load_homography(homography: str | Path | np.ndarray | None, *, vsp_path: Path) -> np.ndarray:
    """The 3x3 pixel->metre homography: an array, a whitespace text file, or the default."""
    if isinstance(homography, np.ndarray) or (
        homography is not None and not isinstance(homography, (str, Path))
    ):
        h = np.asarray(homography, dtype=np.float64)
        if h.shape != (3, 3) or not np.isfinite(h).all():
            raise InputError(f"homography for {vsp_path} must be a finite 3x3 array")
        return h
    hp = Path(homography) if homography is not None else (vsp_path.parent / DEFAULT_HOMOGRAPHY)
    if not hp.is_file():
        raise TrajectoryFormatError(
            "homography file not found (the default is ucy/students03/H.txt next to the UCY "
            "folders; pass homography=<path or 3x3 array>)", path=hp,
        )
    try:
        h = np.loadtxt(hp, dtype=np.float64)
    except ValueError as exc:
        raise TrajectoryFormatError(f"not a numeric 3x3 matrix ({exc})", path=hp) from None
    if h.shape != (3, 3) or not np.isfinite(h).all():
        raise TrajectoryFormatError(f"expected a 3x3 matrix, got shape {h.shape}", path=hp)
    return h


def _extrapolate_ends(q: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """np.interp inside [xp[0], xp[-1]], linear continuation of the end segments outside."""
    r = np.interp(q, xp, fp)
    if xp.size > 1:
        lo, hi = q < xp[0], q > xp[-1]
        r[lo] = fp[0] + (q[lo] - xp[0]) * (fp[1] - fp[0]) / (xp[1] - xp[0])
        r[hi] = fp[-1] + (q[hi] - xp[-1]) * (fp[-1] - fp[-2]) / (xp[-1] - xp[-2])
    return r


def sample_splines(
    cp: pd.DataFrame, *, sample_step: int = SAMPLE_STEP, ends: str = "within"
) -> pd.DataFrame:
    """Linear interpolation of each spline at frames that are multiples of ``sample_step``.

    ``ends="within"``: only sample frames inside the control-point span (no invented positions);
    a spline whose span holds no such frame yields no rows. ``ends="sgan"``: the span's ends are
    rounded to the nearest sample frame (half up) and the end segments are extended linearly,
    which is how the Social-GAN files were made. Returns agent_id, frame, x_px, y_px.
    """
    if ends not in SPLINE_ENDS:
        raise InputError(f"ends={ends!r} is not one of {SPLINE_ENDS}")
    ids = cp["agent_id"].to_numpy()
    fr = cp["frame"].to_numpy()
    xs = cp["x_px"].to_numpy()
    ys = cp["y_px"].to_numpy()
    starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
    stops = np.r_[starts[1:], ids.size]
    out_id, out_f, out_x, out_y = [], [], [], []
    for s, e in zip(starts, stops):
        f0, f1 = int(fr[s]), int(fr[e - 1])
        if ends == "within":
            lo, hi, sample = -(-f0 // sample_step) * sample_step, f1, np.interp
        else:
            half = sample_step // 2
            lo = (f0 + half) // sample_step * sample_step
            hi = (f1 + half) // sample_step * sample_step
            sample = _extrapolate_ends
        grid = np.arange(lo, hi + 1, sample_step, dtype=np.int64)
        if grid.size == 0:
            continue
        out_id.append(np.full(grid.size, ids[s], dtype=np.int64))
        out_f.append(grid)
        out_x.append(sample(grid, fr[s:e].astype(np.float64), xs[s:e]))
        out_y.append(sample(grid, fr[s:e].astype(np.float64), ys[s:e]))
    if not out_id:
        return pd.DataFrame({k: np.array([], dtype=d) for k, d in
                             [("agent_id", np.int64), ("frame", np.int64),
                              ("x_px", np.float64), ("y_px", np.float64)]})
    return pd.DataFrame({"agent_id": np.concatenate(out_id), "frame": np.concatenate(out_f),
                         "x_px": np.concatenate(out_x), "y_px": np.concatenate(out_y)})


def _check_spans(cp: pd.DataFrame, *, step: int, path: Path) -> None:
    """Refuse a spline whose frames span more than ``MAX_SAMPLES_PER_SPLINE`` samples."""
    ids, fr = cp["agent_id"].to_numpy(), cp["frame"].to_numpy()
    starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
    stops = np.r_[starts[1:], ids.size] - 1
    long = np.flatnonzero((fr[stops] - fr[starts]) // step > MAX_SAMPLES_PER_SPLINE)
    if long.size:
        k = starts[long[0]]
        raise TrajectoryFormatError(
            f"spline {ids[k]} spans frames {fr[k]}..{fr[stops[long[0]]]}: more than "
            f"{MAX_SAMPLES_PER_SPLINE} samples of {step} frames", path=path,
            line=int(cp["line"].iloc[k]))


def apply_homography(h: np.ndarray, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(X/W, Y/W) with [X, Y, W] = H [x, y, 1]^T."""
    w = h[2, 0] * x + h[2, 1] * y + h[2, 2]
    return (h[0, 0] * x + h[0, 1] * y + h[0, 2]) / w, (h[1, 0] * x + h[1, 1] * y + h[1, 2]) / w


def read(
    path: str | Path,
    *,
    fps: float | None = None,
    unit: str | None = None,
    dataset: str | None = None,
    scene: str | None = None,
    homography: str | Path | np.ndarray | None = None,
    sample_step: int = SAMPLE_STEP,
    ends: str = "within",
    check_units: bool = True,
    outliers: str = "error",
) -> pd.DataFrame:
    """Read a vsp file: splines sampled every ``sample_step`` video frames, mapped by H to m."""
    plausibility.check_policy(outliers)
    p, data = c.load_bytes(path)
    if unit is not None:
        raise InputError(
            f"unit={unit!r} for {p}: vsp coordinates are centred pixels; the homography "
            "sets the metric scale (pass homography= instead)"
        )
    fps_eff = VIDEO_FPS if fps is None else c.check_positive(fps, name="fps", path=p)
    step = int(c.check_positive(sample_step, name="sample_step", path=p))
    cp = _parse(p, data)
    if cp.empty:
        raise TrajectoryFormatError("no control points in the file", path=p, line=1)
    xs, ys = cp["x_px"].to_numpy(), cp["y_px"].to_numpy()
    span = float(max(np.abs(xs).max(), np.abs(ys).max()))
    if homography is None and span < MIN_PIXEL_SPAN:
        raise TrajectoryFormatError(
            f"coordinates stay within +-{span:.3g} (x {xs.min():.3g}...{xs.max():.3g}, "
            f"y {ys.min():.3g}...{ys.max():.3g}): not centred pixels of a 720x576 "
            "frame (the arxiepiskopi quirk: units undocumented, no homography known); pass an "
            "explicit homography= to read it", path=p, line=int(cp["line"].iloc[0]),
        )
    h = load_homography(homography, vsp_path=p)
    _check_spans(cp, step=step, path=p)
    s = sample_splines(cp, sample_step=step, ends=ends)
    x_m, y_m = apply_homography(h, s["x_px"].to_numpy(), s["y_px"].to_numpy())
    if not (np.isfinite(x_m).all() and np.isfinite(y_m).all()):
        raise InputError(f"the homography maps points of {p} to infinity (W = 0)")
    sample_ids = s["agent_id"].to_numpy()
    cp_ids, cp_lines = cp["agent_id"].to_numpy(), cp["line"].to_numpy()

    def line_of_row(i: int) -> int:
        """A sampled row's spline is reported at its first control point's line."""
        return int(cp_lines[np.searchsorted(cp_ids, sample_ids[i])])

    return c.build_table(
        path=p,
        data=data,
        frame=s["frame"].to_numpy(),
        agent_id=s["agent_id"].to_numpy(),
        x_m=x_m,
        y_m=y_m,
        fps=fps_eff,
        step=step,
        unit="m",
        dataset=dataset or DEFAULT_DATASET,
        scene=scene or c.default_scene(p),
        reader_version=READER_VERSION,
        check_units=check_units,
        outliers=outliers,
        line_of_row=line_of_row,
    )
