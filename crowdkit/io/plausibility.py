"""Plausibility of a recording, row by row, at ingest (every reader calls it through
``crowdkit.io._common.build_table``; the rules and reasons: datasets/README.md, "Plausibility").

A row (one agent at one frame) is implausible when

- a coordinate lies beyond ``MAX_ABS_COORDINATE_M`` (10 km: a coordinate of 1e6 m is a glitch),
  or the file's own velocity is faster than ``MAX_STEP_SPEED_MPS``;
- it is a spike: every step that touches it, from the agent's previous sample and to its next
  one, is faster than ``MAX_STEP_SPEED_MPS`` = 10 m/s (4 x the fastest walking speed); a track's
  first or last sample has one step, which decides;
- after the spikes are set aside, it is faster than that from the agent's last plausible sample
  (a run of glitched samples, a jump), walking each track forward.

A step's speed is the distance over the time between the two samples, (frame difference) / fps,
so a track gap counts at its real duration. ``outliers="error"`` (the default) raises a
TrajectoryFormatError at the first implausible row's line, naming its values; ``"drop"`` drops
every implausible row and logs how many and why (``attrs["rows_dropped"]``). Frame numbers
below 0 are shifted so that the first is 0, with a logged note (``attrs["frame_shift"]``).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path

import numpy as np

from crowdkit.errors import InputError, TrajectoryFormatError

MAX_ABS_COORDINATE_M = 1.0e4
MAX_STEP_SPEED_MPS = 10.0
OUTLIER_POLICIES = ("error", "drop")
_SPIKE_PASSES = 3

log = logging.getLogger("crowdkit.io")


def check_policy(outliers: str) -> str:
    if outliers not in OUTLIER_POLICIES:
        raise InputError(f"outliers={outliers!r} is not one of {list(OUTLIER_POLICIES)}",
                         argument="outliers")
    return outliers


def shift_frames(frame: np.ndarray, *, path: Path) -> tuple[np.ndarray, int]:
    """``frame`` moved so that it starts at 0 when it starts below 0 (logged), and the shift."""
    if frame.size == 0 or frame.min() >= 0:
        return frame, 0
    shift = -int(frame.min())
    log.warning("%s: frame numbers start at %d; shifted by +%d so that they start at 0 (t = "
                "frame / fps moves by %d frames too)", path, -shift, shift, shift)
    return frame + shift, shift


def implausible_rows(agent_id: np.ndarray, frame: np.ndarray, x: np.ndarray, y: np.ndarray, *,
                     fps: float, vx: np.ndarray | None = None,
                     vy: np.ndarray | None = None) -> np.ndarray:
    """Boolean mask of the implausible rows (module docstring); arrays sorted by (agent, frame)."""
    with np.errstate(over="ignore", invalid="ignore"):
        bad = ~((np.abs(x) <= MAX_ABS_COORDINATE_M) & (np.abs(y) <= MAX_ABS_COORDINATE_M))
        if vx is not None and vy is not None:
            bad |= np.hypot(vx, vy) > MAX_STEP_SPEED_MPS  # NaN (undefined) passes
        for _ in range(_SPIKE_PASSES):
            idx = np.flatnonzero(~bad)
            fast, same = _fast_steps(agent_id[idx], frame[idx], x[idx], y[idx], fps)
            if not fast.any():
                return bad
            before, after = np.r_[False, fast], np.r_[fast, False]
            first, last = ~np.r_[False, same], ~np.r_[same, False]
            spike = (before | first) & (after | last) & (before | after)
            if not spike.any():
                break
            bad[idx[spike]] = True
        idx = np.flatnonzero(~bad)
        fast, _ = _fast_steps(agent_id[idx], frame[idx], x[idx], y[idx], fps)
        walked: set[int] = set()
        for k in np.flatnonzero(fast):  # the rest of each such track, from its first fast step
            ref = int(idx[k])
            agent = int(agent_id[ref])
            if agent in walked:
                continue
            walked.add(agent)
            for j in range(ref + 1, agent_id.size):
                if agent_id[j] != agent:
                    break
                if bad[j]:
                    continue
                if not _speed(ref, j, frame, x, y, fps) <= MAX_STEP_SPEED_MPS:
                    bad[j] = True
                else:
                    ref = j
    return bad


def _fast_steps(agent_id, frame, x, y, fps) -> tuple[np.ndarray, np.ndarray]:
    """(step k -> k+1 faster than the limit, step within one agent), for consecutive rows."""
    same = agent_id[1:] == agent_id[:-1]
    dt = np.where(same, (frame[1:] - frame[:-1]) / fps, 1.0)
    speed = np.hypot(x[1:] - x[:-1], y[1:] - y[:-1]) / dt
    return same & ~(speed <= MAX_STEP_SPEED_MPS), same


def _speed(i: int, j: int, frame, x, y, fps) -> float:
    with np.errstate(over="ignore", invalid="ignore"):
        return float(np.hypot(x[j] - x[i], y[j] - y[i]) / ((frame[j] - frame[i]) / fps))


def why(i: int, bad: np.ndarray, agent_id, frame, x, y, *, fps: float, vx=None, vy=None,
        line_of: Callable[[int], int]) -> str:
    """Why row ``i`` of :func:`implausible_rows` is implausible, in words, with its values."""
    where = f"(x, y) = ({x[i]:.6g}, {y[i]:.6g}) m"
    if not (abs(x[i]) <= MAX_ABS_COORDINATE_M and abs(y[i]) <= MAX_ABS_COORDINATE_M):
        return f"{where} lies beyond +-{MAX_ABS_COORDINATE_M:g} m"
    if vx is not None and vy is not None and np.hypot(vx[i], vy[i]) > MAX_STEP_SPEED_MPS:
        return (f"the file's velocity ({vx[i]:.6g}, {vy[i]:.6g}) m/s is faster than "
                f"{MAX_STEP_SPEED_MPS:g} m/s")
    same = np.flatnonzero((agent_id == agent_id[i]) & ~bad)
    near = [j for j in (same[same < i][-1:].tolist() + same[same > i][:1].tolist())]
    steps = ", ".join(f"{_speed(min(i, j), max(i, j), frame, x, y, fps):.3g} m/s from its sample "
                      f"on line {line_of(j)}" for j in near) or "no plausible sample of its agent"
    return f"{where} is implausibly far from its agent's track ({steps}; limit " \
           f"{MAX_STEP_SPEED_MPS:g} m/s)"


def refuse_or_drop(bad: np.ndarray, *, outliers: str, path: Path, reason: Callable[[int], str],
                   line_of: Callable[[int], int]) -> int:
    """Raise at the first implausible row (by file line) for "error"; log and count for "drop"."""
    n = int(bad.sum())
    if n == 0:
        return 0
    rows = np.flatnonzero(bad)
    lines = np.array([line_of(int(i)) for i in rows])
    first = int(rows[np.argmin(lines)])
    if outliers == "error":
        raise TrajectoryFormatError(f"implausible row: {reason(first)} (outliers=drop drops such "
                                    "rows)", path=path, line=int(lines.min()))
    log.warning("%s: dropped %d implausible rows of %d (coordinates beyond +-%g m or steps "
                "faster than %g m/s); the first, line %d: %s", path, n, bad.size,
                MAX_ABS_COORDINATE_M, MAX_STEP_SPEED_MPS, int(lines.min()), reason(first))
    return n
