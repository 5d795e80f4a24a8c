"""Shared machinery of the trajectory readers: bytes in, canonical table out.

Every reader follows the same path, so that each rule is written once. The columnar formats
share one skeleton, ``read_columns``: a format is a row of ``LAYOUTS`` (which column holds the
frame, the id, x, y, and optionally the file's velocities and z) plus its rule for the frame
rate and unit; ucy_vsp (splines, not rows) parses its own way and joins at step 3.

1. ``load_bytes``: read the whole file once (a missing file is a TrajectoryFormatError naming
   it); the same bytes are hashed (sha256) and parsed.
2. ``parse_numeric_table``: the pandas C parser on the whole file; only when that fails, or its
   result has NaN or the wrong width, a line-by-line scan finds the first offending line and
   raises TrajectoryFormatError(path, line).
3. ``build_table``: sort by (agent_id, frame), refuse duplicate (frame, id) rows, compute
   t = frame / fps (s), backward velocities (m/s; NaN at a track's first sample and after a
   gap), the unit/rate check (median step speed in [MIN_MEDIAN_SPEED_MPS,
   MAX_MEDIAN_SPEED_MPS], else a UnitError naming the likely cause), plausibility and the attrs.

``backward_velocities_sorted`` gives the numbers of ``crowdkit.schema.backward_velocities``
with plain numpy on the sorted arrays (a test asserts bit-identity). Rules and reasons:
docs/ingest.md.
"""

from __future__ import annotations

import hashlib
import io
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from crowdkit import schema
from crowdkit.errors import InputError, TrajectoryFormatError, UnitError
from crowdkit.io import plausibility

# Unit name -> factor to metres.
UNIT_TO_M: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001}

WALKING_SPEED_MAX_MPS = 2.5
SPEED_CHECK_FACTOR = 3.0
MAX_MEDIAN_SPEED_MPS = WALKING_SPEED_MAX_MPS * SPEED_CHECK_FACTOR
MIN_MEDIAN_SPEED_MPS = 0.01
# Below this many valid steps a median speed says nothing.
MIN_STEPS_FOR_SPEED_CHECK = 10
SPEED_CHECK_SAMPLES = 20_000

_NAN_TOKENS = {"nan", "-nan", "+nan", "na", "n/a", "null", "none", "#n/a", "<na>"}


# --------------------------------------------------------------------------- files

def load_bytes(path: str | Path) -> tuple[Path, bytes]:
    """Return (path, contents); a missing file or a folder is a TrajectoryFormatError naming it."""
    p = Path(path)
    if not p.exists():
        raise TrajectoryFormatError("trajectory file not found", path=p)
    if not p.is_file():
        raise TrajectoryFormatError("not a regular file (a folder?)", path=p)
    data = p.read_bytes()
    if not data.strip():
        raise TrajectoryFormatError("empty file: no data rows", path=p, line=1)
    return p, data


def sha256_bytes(data: bytes) -> str:
    """Hex sha256 of ``data``."""
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: str | Path, *, chunk_bytes: int = 1 << 20) -> str:
    """Hex sha256 of a file, read in chunks; a missing file is a TrajectoryFormatError."""
    p = Path(path)
    if not p.is_file():
        raise TrajectoryFormatError("file not found", path=p)
    h = hashlib.sha256()
    with p.open("rb") as fh:
        for block in iter(lambda: fh.read(chunk_bytes), b""):
            h.update(block)
    return h.hexdigest()


def unit_factor(unit: str, *, path: Path) -> float:
    """Metres per file unit; an unknown unit name is an InputError listing the known ones."""
    try:
        return UNIT_TO_M[unit]
    except KeyError:
        raise InputError(
            f"unit={unit!r} for {path} is not one of {sorted(UNIT_TO_M)}"
        ) from None


def default_scene(path: Path) -> str:
    """Scene name: the folder for generic file names (obsmat.txt, annotation.vsp), else the stem."""
    if path.stem.lower() in {"obsmat", "annotation"}:
        return path.parent.name
    return path.stem


def check_positive(value: float, *, name: str, path: Path) -> float:
    """A finite, positive float argument (fps, step) or an InputError naming it and the file."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}={value!r} for {path} is not a number") from None
    if not np.isfinite(v) or v <= 0:
        raise InputError(f"{name}={value!r} for {path} must be a positive number")
    return v


# --------------------------------------------------------------------------- parsing

def parse_numeric_table(
    data: bytes,
    *,
    path: Path,
    ncols: int | tuple[int, ...],
    comment: str | None = "#",
    what: str = "columns",
) -> np.ndarray:
    """Whole-file whitespace-separated numeric parse into an (n, k) float64 array.

    ``ncols`` is the required width (or the allowed widths; then every line must have the width
    of the first data line). Lines that are blank or start with ``comment`` are skipped.
    Any failure is re-diagnosed line by line and raised as TrajectoryFormatError(path, line).
    """
    allowed = (ncols,) if isinstance(ncols, int) else tuple(ncols)
    if not data.strip():
        raise TrajectoryFormatError("empty file: no data rows", path=path, line=1)
    # A single-character separator parses ~1.6x faster than the r"\s+" regex mode; when the
    # first data line suggests one but the file disagrees, retry in the general mode.
    seps = [r"\s+"]
    single = _single_separator(data, comment=comment)
    if single is not None:
        seps.insert(0, single)
    for sep in seps:
        values = _try_read(data, sep=sep, comment=comment)
        if (values is not None and values.shape[0] > 0 and values.shape[1] in allowed
                and np.isfinite(values).all()):
            return values
    _locate_problem(data, path=path, allowed=allowed, comment=comment, what=what)
    # The scan found nothing the fast path disliked: describe what we saw.
    width = values.shape[1] if values is not None else "no"
    raise TrajectoryFormatError(
        f"expected {_widths(allowed)} {what}, parsed {width}", path=path
    )


def _try_read(data: bytes, *, sep: str, comment: str | None) -> np.ndarray | None:
    """The C parser over the whole buffer, or None when it refuses the text."""
    try:
        df = pd.read_csv(
            io.BytesIO(data),
            sep=sep,
            header=None,
            comment=comment,
            dtype=np.float64,
            engine="c",
            skip_blank_lines=True,
        )
    except (pd.errors.ParserError, ValueError, pd.errors.EmptyDataError):
        return None
    return df.to_numpy(dtype=np.float64, copy=False)


def _single_separator(data: bytes, *, comment: str | None) -> str | None:
    """"\t" or " " when the first data line uses exactly one of them, singly, else None."""
    for raw in data[: 64 * 1024].split(b"\n")[:1000]:
        line = raw.rstrip(b"\r")
        if not line.strip() or (comment is not None and line.lstrip().startswith(comment.encode())):
            continue
        for sep in (b"\t", b" "):
            other = b" " if sep == b"\t" else b"\t"
            if (sep in line and other not in line and sep + sep not in line
                    and not line.startswith(sep) and not line.endswith(sep)):
                return sep.decode()
        return None
    return None


def _widths(allowed: tuple[int, ...]) -> str:
    return " or ".join(str(a) for a in allowed)


def iter_data_lines(data: bytes, *, comment: str | None = "#") -> Iterable[tuple[int, list[str]]]:
    """Yield (1-based line number, fields) of the data lines, with the fast parser's rules."""
    text = data.decode("utf-8", errors="replace")
    for lineno, raw in enumerate(text.split("\n"), start=1):
        line = raw
        if comment is not None:
            cut = line.find(comment)
            if cut >= 0:
                line = line[:cut]
        fields = line.split()
        if fields:
            yield lineno, fields


def data_line_numbers(data: bytes, *, comment: str | None = "#") -> np.ndarray:
    """File line number of each parsed data row (used only to report a bad row)."""
    return np.fromiter((n for n, _ in iter_data_lines(data, comment=comment)), dtype=np.int64)


def _locate_problem(
    data: bytes, *, path: Path, allowed: tuple[int, ...], comment: str | None, what: str
) -> None:
    """Raise TrajectoryFormatError at the first bad line; return if every line looks fine."""
    lines = list(iter_data_lines(data, comment=comment))
    if not lines:
        raise TrajectoryFormatError(
            "empty file: no data rows (only blank or comment lines)", path=path, line=1
        )
    width = len(lines[0][1]) if len(lines[0][1]) in allowed else None
    ends_with_newline = data.endswith(b"\n")
    last_lineno = lines[-1][0]
    for lineno, fields in lines:
        expected = width if width is not None else allowed[0]
        if len(fields) != expected:
            if lineno == last_lineno and len(fields) < expected:
                tail = "" if ends_with_newline else " and the file ends without a newline"
                raise TrajectoryFormatError(
                    f"truncated last line: {len(fields)} of {expected} {what}{tail}",
                    path=path, line=lineno,
                )
            raise TrajectoryFormatError(
                f"wrong column count: {len(fields)} fields, expected {_widths(allowed)} {what}",
                path=path, line=lineno,
            )
        for col, tok in enumerate(fields, start=1):
            if tok.lower() in _NAN_TOKENS:
                raise TrajectoryFormatError(
                    f"NaN/missing value {tok!r} in field {col}", path=path, line=lineno
                )
            try:
                v = float(tok)
            except ValueError:
                raise TrajectoryFormatError(
                    f"non-numeric field {col}: {tok!r}", path=path, line=lineno
                ) from None
            if not np.isfinite(v):
                raise TrajectoryFormatError(
                    f"non-finite value {tok!r} in field {col}", path=path, line=lineno
                )


def as_int_column(
    values: np.ndarray, *, name: str, path: Path, data: bytes, comment: str | None = "#"
) -> np.ndarray:
    """float column -> int64, refusing non-integral values (e.g. a frame 12.5) with the line."""
    ints = np.rint(values)
    # Beyond 2**53 a float no longer holds every integer exactly (and int64 soon overflows).
    bad = np.flatnonzero((ints != values) | (np.abs(values) > 2.0**53))
    if bad.size:
        line = int(data_line_numbers(data, comment=comment)[bad[0]])
        raise TrajectoryFormatError(
            f"{name} must be an integer (|n| <= 2**53), got {float(values[bad[0]])!r}",
            path=path, line=line,
        )
    return ints.astype(np.int64)


# --------------------------------------------------------------------------- the table

def sort_order(agent_id: np.ndarray, frame: np.ndarray) -> np.ndarray | None:
    """Permutation to (agent_id, frame) order, or None when already strictly sorted."""
    if agent_id.size < 2:
        return None
    da = np.diff(agent_id)
    if np.all((da > 0) | ((da == 0) & (np.diff(frame) > 0))):
        return None
    return np.lexsort((frame, agent_id))


def check_duplicates(
    agent_id: np.ndarray, frame: np.ndarray, row: np.ndarray, *, path: Path,
    line_of_row,
) -> None:
    """Refuse two rows with the same (frame, id); arrays sorted, ``row`` = original row index."""
    dup = np.flatnonzero((np.diff(agent_id) == 0) & (np.diff(frame) == 0))
    if dup.size:
        i = dup[0]
        first, second = sorted((int(row[i]), int(row[i + 1])))
        raise TrajectoryFormatError(
            f"duplicate (frame, id) = ({frame[i]}, {agent_id[i]}): also on line "
            f"{line_of_row(first)}",
            path=path, line=line_of_row(second),
        )


def nominal_step(agent_id: np.ndarray, frame: np.ndarray) -> int:
    """Most common positive frame difference inside tracks (1 for HERMES, 10 for Social-GAN)."""
    same = np.diff(agent_id) == 0
    d = np.diff(frame)[same]
    d = d[d > 0]
    if d.size == 0:
        return 1
    vals, counts = np.unique(d, return_counts=True)
    return int(vals[np.argmax(counts)])


def consecutive_mask(agent_id: np.ndarray, frame: np.ndarray, step: int) -> np.ndarray:
    """True where the previous row is the same agent exactly one nominal step earlier."""
    ok = np.zeros(agent_id.size, dtype=bool)
    ok[1:] = (agent_id[1:] == agent_id[:-1]) & ((frame[1:] - frame[:-1]) == step)
    return ok


def check_speed(
    x: np.ndarray, y: np.ndarray, ok: np.ndarray, *, dt_s: float, path: Path,
    unit: str, fps: float,
) -> float | None:
    """Median step speed (m/s) over valid steps; UnitError when it is no walking speed."""
    if ok.sum() < MIN_STEPS_FOR_SPEED_CHECK:
        return None
    idx = np.flatnonzero(ok)
    # A median over an evenly spread 20k of the steps is as good a sanity check as over all.
    idx = idx[:: max(1, idx.size // SPEED_CHECK_SAMPLES)]
    step_m = np.hypot(x[idx] - x[idx - 1], y[idx] - y[idx - 1])
    v = float(np.median(step_m) / dt_s)
    if MIN_MEDIAN_SPEED_MPS <= v <= MAX_MEDIAN_SPEED_MPS:
        return v
    if v > MAX_MEDIAN_SPEED_MPS:
        bound = (f"above walking speed (limit {MAX_MEDIAN_SPEED_MPS:g} m/s = "
                 f"{SPEED_CHECK_FACTOR:g} x {WALKING_SPEED_MAX_MPS:g} m/s)")
    else:
        bound = f"below walking speed (limit {MIN_MEDIAN_SPEED_MPS:g} m/s)"
    raise UnitError(
        f"median step speed {v:.4g} m/s is far {bound} with unit={unit!r}, fps={fps:g}: "
        f"{_likely_cause(v, unit=unit, fps=fps)}",
        path=path,
    )


TYPICAL_SPEED_MPS = 1.3  # free walking, to rank the explanations of an implausible speed
COMMON_FPS = (2.5, 10.0, 15.0, 16.0, 25.0, 30.0, 50.0, 60.0, 100.0)


def _likely_cause(v: float, *, unit: str, fps: float) -> str:
    """Name the unit or the frame rate that turns speed ``v`` into a walking speed, best first."""
    here = UNIT_TO_M.get(unit, 1.0)
    options: list[tuple[float, str]] = []
    for name, f in UNIT_TO_M.items():
        if name != unit:
            implied = v * f / here
            options.append((implied, f"the file is probably in {name!r}, not {unit!r} "
                                     f"(-> {implied:.3g} m/s): pass unit={name!r}"))
    if v > 0:
        rate = min(COMMON_FPS, key=lambda r: abs(np.log(v * r / fps / TYPICAL_SPEED_MPS)))
        implied = v * rate / fps
        side = "lower" if rate < fps else "higher"
        options.append((implied, f"the frame rate is probably {side} than fps={fps:g} "
                                 f"(fps={rate:g} -> {implied:.3g} m/s)"))
    options.sort(key=lambda o: abs(np.log(max(o[0], 1e-12) / TYPICAL_SPEED_MPS)))
    return "; otherwise ".join(text for _, text in options[:2])


def backward_velocities_sorted(
    t: np.ndarray, x: np.ndarray, y: np.ndarray, ok: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``crowdkit.schema.backward_velocities`` plus the gap rule, on arrays sorted by track.

    v_k = (p_k - p_{k-1}) / (t_k - t_{k-1}) where ``ok[k]`` (previous row = same agent, one
    nominal step earlier), NaN elsewhere (a track's first sample, the sample after a gap).
    Same float operations as the pandas groupby version, so bit-identical to it on gapless
    tracks (tested), at a fifth of its cost, which keeps ingest within 2x of read_csv.
    """
    vx = np.full(t.size, np.nan)
    vy = np.full(t.size, np.nan)
    m = ok[1:]
    dt = (t[1:] - t[:-1])[m]
    vx[1:][m] = (x[1:] - x[:-1])[m] / dt
    vy[1:][m] = (y[1:] - y[:-1])[m] / dt
    return vx, vy


def build_table(
    *,
    path: Path,
    data: bytes,
    frame: np.ndarray,
    agent_id: np.ndarray,
    x_m: np.ndarray,
    y_m: np.ndarray,
    fps: float,
    dataset: str,
    scene: str,
    reader_version: str,
    unit: str,
    vx: np.ndarray | None = None,
    vy: np.ndarray | None = None,
    extra: Mapping[str, np.ndarray] | None = None,
    step: int | None = None,
    check_units: bool = True,
    outliers: str = "error",
    line_of_row=None,
    comment: str | None = "#",
) -> pd.DataFrame:
    """Canonical table from parsed columns (SI already), sorted by (agent_id, frame).

    ``vx``/``vy`` from the file are kept as they are; otherwise backward differences with the
    gap rule of the module docstring. Rows are checked by ``crowdkit.io.plausibility``
    (``outliers``: "error" or "drop"; frames below 0 shifted). ``line_of_row(i)`` maps an
    input row to its file line (default: the i-th data line of ``data``).
    """
    if line_of_row is None:
        lines_cache: list[np.ndarray] = []

        def line_of_row(i: int) -> int:
            if not lines_cache:
                lines_cache.append(data_line_numbers(data, comment=comment))
            return int(lines_cache[0][i])

    order = sort_order(agent_id, frame)
    if order is None:
        row = np.arange(agent_id.size)
    else:
        row = order
        frame, agent_id, x_m, y_m = frame[order], agent_id[order], x_m[order], y_m[order]
        vx = None if vx is None else vx[order]
        vy = None if vy is None else vy[order]
        extra = {k: v[order] for k, v in (extra or {}).items()}
    check_duplicates(agent_id, frame, row, path=path, line_of_row=line_of_row)
    frame, frame_shift = plausibility.shift_frames(frame, path=path)

    given_step = step
    step = nominal_step(agent_id, frame) if given_step is None else int(given_step)
    ok = consecutive_mask(agent_id, frame, step)
    if check_units:  # a wrong unit or rate first: it would make every row implausible
        check_speed(x_m, y_m, ok, dt_s=step / fps, path=path, unit=unit, fps=fps)
    bad = plausibility.implausible_rows(agent_id, frame, x_m, y_m, fps=fps, vx=vx, vy=vy)
    dropped = plausibility.refuse_or_drop(
        bad, outliers=outliers, path=path, line_of=lambda i: line_of_row(int(row[i])),
        reason=lambda i: plausibility.why(i, bad, agent_id, frame, x_m, y_m, fps=fps, vx=vx,
                                          vy=vy, line_of=lambda j: line_of_row(int(row[j]))))
    if dropped:
        keep = ~bad
        if not keep.any():
            raise TrajectoryFormatError("no plausible row left (outliers=drop dropped them all)",
                                        path=path)
        frame, agent_id, x_m, y_m, row = (frame[keep], agent_id[keep], x_m[keep], y_m[keep],
                                          row[keep])
        vx = None if vx is None else vx[keep]
        vy = None if vy is None else vy[keep]
        extra = {k: v[keep] for k, v in (extra or {}).items()}
        step = nominal_step(agent_id, frame) if given_step is None else step
        ok = consecutive_mask(agent_id, frame, step)
    dt_s = step / fps

    n = frame.size
    cols: dict[str, object] = {
        schema.DATASET: schema.string_column(dataset, n),
        schema.SCENE: schema.string_column(scene, n),
        schema.FRAME: frame.astype(np.int64, copy=False),
        schema.T: frame.astype(np.float64) / fps,
        schema.AGENT_ID: agent_id.astype(np.int64, copy=False),
        schema.X: np.ascontiguousarray(x_m, dtype=np.float64),
        schema.Y: np.ascontiguousarray(y_m, dtype=np.float64),
    }
    df = pd.DataFrame(cols)
    if vx is None or vy is None:
        df[schema.VX], df[schema.VY] = backward_velocities_sorted(
            cols[schema.T], cols[schema.X], cols[schema.Y], ok)
    else:
        df[schema.VX] = np.asarray(vx, dtype=np.float64)
        df[schema.VY] = np.asarray(vy, dtype=np.float64)
    for name, values in (extra or {}).items():
        df[name] = np.asarray(values, dtype=np.float64)
    df.attrs.update({
        schema.META_FPS: float(fps),
        schema.META_DT: float(dt_s),
        schema.META_SOURCE: str(path),
        schema.META_SHA256: sha256_bytes(data),
        schema.META_READER_VERSION: reader_version,
    })
    if dropped:
        df.attrs["rows_dropped"] = dropped
    if frame_shift:
        df.attrs["frame_shift"] = frame_shift
    return df


# --------------------------------------------------------------------------- '#' headers

class HeaderFacts:
    """Frame rate and unit stated in a file's '#' header lines, with the line that states each."""

    __slots__ = ("fps", "fps_line", "unit", "unit_line")

    def __init__(self) -> None:
        self.fps: float | None = None
        self.fps_line: int | None = None
        self.unit: str | None = None
        self.unit_line: int | None = None


_UNIT_TOKENS = {"x/m": "m", "x/cm": "cm", "x/mm": "mm", "x[m]": "m", "x[cm]": "cm", "x[mm]": "mm"}


def parse_hash_header(data: bytes, *, max_lines: int = 200) -> HeaderFacts:
    """Read frame rate (``# framerate: 25 fps``) and unit (``# id frame x/cm ...``) from '#' lines.

    Only the leading block is scanned: comment and blank lines before the first data line.
    """
    facts = HeaderFacts()
    head = data[: 64 * 1024].decode("utf-8", errors="replace").split("\n")[:max_lines]
    for lineno, raw in enumerate(head, start=1):
        line = raw.strip()
        if not line:
            continue
        if not line.startswith("#"):
            break
        low = line.lower()
        if facts.fps is None and ("framerate" in low or "frame rate" in low or "fps" in low):
            for tok in low.replace(":", " ").replace("=", " ").split():
                try:
                    facts.fps, facts.fps_line = float(tok), lineno
                    break
                except ValueError:
                    continue
        if facts.unit is None:
            for tok in low.lstrip("#").split():
                if tok in _UNIT_TOKENS:
                    facts.unit, facts.unit_line = _UNIT_TOKENS[tok], lineno
                    break
    return facts


def resolve_fps_unit(
    facts: HeaderFacts, *, fps: float | None, unit: str | None, path: Path,
) -> tuple[float, str]:
    """PedPy's rule: header and argument must agree when both are given; one of them must be."""
    if fps is not None:
        fps = check_positive(fps, name="fps", path=path)
    if unit is not None:
        unit_factor(unit, path=path)
    if facts.fps is not None and fps is not None and not np.isclose(facts.fps, fps, rtol=1e-9):
        raise TrajectoryFormatError(
            f"header frame rate {facts.fps:g} fps conflicts with the argument fps={fps:g}",
            path=path, line=facts.fps_line,
        )
    if facts.unit is not None and unit is not None and facts.unit != unit:
        raise TrajectoryFormatError(
            f"header unit {facts.unit!r} conflicts with the argument unit={unit!r}",
            path=path, line=facts.unit_line,
        )
    fps_out = facts.fps if facts.fps is not None else fps
    unit_out = facts.unit if facts.unit is not None else unit
    if fps_out is None:
        raise TrajectoryFormatError(
            "the header states no frame rate and no fps argument was given: pass fps=...",
            path=path, line=1,
        )
    if not (np.isfinite(fps_out) and fps_out > 0):
        raise TrajectoryFormatError(
            f"header frame rate {fps_out:g} is not a positive number", path=path,
            line=facts.fps_line,
        )
    if unit_out is None:
        raise TrajectoryFormatError(
            "the header states no unit (no x/m or x/cm column label) and no unit argument "
            f"was given: pass unit= one of {sorted(UNIT_TO_M)}",
            path=path, line=1,
        )
    return float(fps_out), unit_out


# --------------------------------------------------------------------------- columnar formats

@dataclass(frozen=True)
class ColumnLayout:
    """Where a whitespace-separated format keeps each quantity (0-based column indices).

    ``ncols``: the row width (or the allowed widths); ``vx``/``vy``: the file's own velocities,
    if any; ``z``: a height column kept as ``z`` in metres when the row has it; ``what`` names the
    columns in error messages.
    """

    ncols: int | tuple[int, ...]
    frame: int
    agent_id: int
    x: int
    y: int
    vx: int | None = None
    vy: int | None = None
    z: int | None = None
    what: str = "columns"


LAYOUTS: dict[str, ColumnLayout] = {
    "eth_obsmat": ColumnLayout(8, frame=0, agent_id=1, x=2, y=4, vx=5, vy=7,
                               what="columns (frame id x z y vx vz vy)"),
    "sgan_txt": ColumnLayout(4, frame=0, agent_id=1, x=2, y=3, what="columns (frame id x y)"),
    "hermes_txt": ColumnLayout(5, frame=1, agent_id=0, x=2, y=3, z=4,
                               what="columns (id frame x y z)"),
    "petrack_txt": ColumnLayout((5, 4), frame=1, agent_id=0, x=2, y=3, z=4,
                                what="columns (id frame x y [z])"),
}

# (path, bytes) -> (fps, unit); fps None: fps = nominal frame step x ``fps_per_step``
RateRule = Callable[[Path, bytes], tuple[float | None, str]]


def read_columns(
    path: str | Path,
    *,
    format: str,
    rate: RateRule,
    dataset: str,
    scene: str | None,
    reader_version: str,
    check_units: bool = True,
    outliers: str = "error",
    file_velocities: bool = True,
    fps_per_step: float | None = None,
) -> pd.DataFrame:
    """The columnar reader: load, the format's fps/unit rule, parse by ``LAYOUTS[format]``,
    metres, then ``build_table`` (sort, duplicates, t, velocities, unit check, attrs)."""
    layout = LAYOUTS[format]
    plausibility.check_policy(outliers)
    p, data = load_bytes(path)
    fps, unit = rate(p, data)
    k = unit_factor(unit, path=p)
    a = parse_numeric_table(data, path=p, ncols=layout.ncols, what=layout.what)
    frame = as_int_column(a[:, layout.frame], name="frame", path=p, data=data)
    agent_id = as_int_column(a[:, layout.agent_id], name="id", path=p, data=data)
    step = None
    if fps is None:
        if fps_per_step is None:
            raise InputError(f"{format}: no frame rate rule for {p}")
        order = sort_order(agent_id, frame)
        f, i = (frame, agent_id) if order is None else (frame[order], agent_id[order])
        step = nominal_step(i, f)
        fps = step * fps_per_step
    has_v = file_velocities and layout.vx is not None and layout.vy is not None
    has_z = layout.z is not None and a.shape[1] > layout.z
    return build_table(
        path=p, data=data, frame=frame, agent_id=agent_id,
        x_m=a[:, layout.x] * k, y_m=a[:, layout.y] * k,
        vx=a[:, layout.vx] * k if has_v else None, vy=a[:, layout.vy] * k if has_v else None,
        extra={schema.Z: a[:, layout.z] * k} if has_z else None,
        fps=fps, step=step, unit=unit, dataset=dataset, scene=scene or default_scene(p),
        reader_version=reader_version, check_units=check_units, outliers=outliers,
    )
