"""Polar histograms p(delta | tau=S, H) and p(delta | tau=A, H) of social ties (D4.3 2.2.5.1).

Bins (D4.3 2.2.6.2): rho in [0, 5) m by 0.25 m (20 bins) x phi in [-180, 180) deg by 10 deg
(36 bins), phi in the agent's frame (0 = heading, +90 deg = left); constant padding p = 1 for
any displacement outside 0-5 m. Counts are stored as (n_rho, n_theta) arrays.

``pdf(kind, style="d43")`` (default) is

    p^{r,theta} = (N^{r,theta} / N) / A^{r,theta} * A_disk,    A_disk = pi R^2,

the tie density per m^2 (A: the bin's annular-sector area) scaled so that its area-weighted
mean over the disk is 1: p = 1 means "no information", as the padding. ``style="reference"`` is
the reference code's post-processing on the same grid. A kind with no ties has p = 1 everywhere
and ``is_empty(kind)`` True. ``learn_histograms`` learns on the first ``train_fraction`` (70 %)
of each (dataset, scene)'s distinct frame numbers. Both styles' steps and choices: docs/ties.md.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.ndimage import gaussian_filter

from crowdkit import schema
from crowdkit.errors import InputError
from crowdkit.ties.ties import TieParams, compute_ties

KINDS = ("strong", "absent")
STYLES = ("d43", "reference")
NPZ_FORMAT_VERSION = 1
HISTOGRAMS_NPZ = "histograms.npz"  # the file name under which a pipeline stores them

RHO_EDGES_M = np.linspace(0.0, 5.0, 21)
THETA_EDGES_RAD = np.deg2rad(np.linspace(-180.0, 180.0, 37))


def bin_areas(*, rho_edges: np.ndarray, theta_edges: np.ndarray) -> np.ndarray:
    """Areas A^{r,theta} = (theta_2 - theta_1)/2 * (r_2^2 - r_1^2) of the annular sectors, m^2."""
    r = np.asarray(rho_edges, dtype=float)
    t = np.asarray(theta_edges, dtype=float)
    return 0.5 * np.outer(np.diff(r ** 2), np.diff(t))


def _check_edges(rho_edges: np.ndarray, theta_edges: np.ndarray) -> None:
    r, t = np.asarray(rho_edges, float), np.asarray(theta_edges, float)
    if (r.ndim != 1 or r.size < 2 or not np.all(np.isfinite(r)) or r[0] < 0
            or np.any(np.diff(r) <= 0)):
        raise InputError("rho_edges must be increasing, finite, >= 0, with at least 2 edges")
    if (t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0)
            or not math.isclose(t[-1] - t[0], 2 * np.pi, rel_tol=0, abs_tol=1e-9)):
        raise InputError("theta_edges must be increasing and cover exactly one turn (2 pi rad)")


@dataclass(frozen=True, eq=False)
class TieHistograms:
    """Counts of strong and absent ties on a polar grid (rho_edges m, theta_edges rad)."""

    rho_edges: np.ndarray
    theta_edges: np.ndarray
    strong_counts: np.ndarray
    absent_counts: np.ndarray

    def __post_init__(self) -> None:
        _check_edges(self.rho_edges, self.theta_edges)
        shape = (len(self.rho_edges) - 1, len(self.theta_edges) - 1)
        for name in ("rho_edges", "theta_edges", "strong_counts", "absent_counts"):
            arr = np.array(getattr(self, name), dtype=float)  # own, read-only copy
            if name.endswith("counts"):
                if arr.shape != shape:
                    raise InputError(f"{name} has shape {arr.shape}, expected {shape} from the "
                                     "edges")
                if not np.all(np.isfinite(arr)) or np.any(arr < 0):
                    raise InputError(f"{name} must be finite and >= 0")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "_pdfs", {})   # pdf(kind, style), computed once (read-only)

    # ------------------------------------------------------------------ basics
    @property
    def r_max_m(self) -> float:
        return float(self.rho_edges[-1])

    @property
    def areas(self) -> np.ndarray:
        return bin_areas(rho_edges=self.rho_edges, theta_edges=self.theta_edges)

    def counts(self, kind: str) -> np.ndarray:
        if kind not in KINDS:
            raise InputError(f"kind must be 'strong' or 'absent', got {kind!r}")
        return self.strong_counts if kind == "strong" else self.absent_counts

    @property
    def n_strong(self) -> int:
        return int(round(self.strong_counts.sum()))

    @property
    def n_absent(self) -> int:
        return int(round(self.absent_counts.sum()))

    def is_empty(self, kind: str) -> bool:
        return not self.counts(kind).sum() > 0

    def merge(self, other: TieHistograms) -> TieHistograms:
        """Sum of the counts of two histograms on the same grid."""
        if not (np.array_equal(self.rho_edges, other.rho_edges)
                and np.array_equal(self.theta_edges, other.theta_edges)):
            raise InputError("cannot merge histograms with different edges")
        return TieHistograms(self.rho_edges, self.theta_edges,
                             self.strong_counts + other.strong_counts,
                             self.absent_counts + other.absent_counts)

    # ------------------------------------------------------------------ pdf
    def pdf(self, kind: str, style: str = "d43") -> np.ndarray:
        """p(delta | tau=kind, H) on the (n_rho, n_theta) grid, normalisation per the module doc."""
        if style not in STYLES:
            raise InputError(f"style must be 'd43' or 'reference', got {style!r}")
        if (kind, style) not in self._pdfs:
            n = self.counts(kind)
            if self.is_empty(kind):
                p = np.ones_like(n)
            elif style == "d43":
                a = self.areas
                p = (n / n.sum()) / a * a.sum()
            else:
                p = _reference_pdf(n, self.rho_edges)
            p.setflags(write=False)
            self._pdfs[kind, style] = p
        return self._pdfs[kind, style]

    @property
    def strong_pdf(self) -> np.ndarray:
        return self.pdf("strong")

    @property
    def absent_pdf(self) -> np.ndarray:
        return self.pdf("absent")

    def lookup(self, kind: str, dx, dy, *, style: str = "d43") -> np.ndarray:
        """p(delta) at displacements (dx, dy) in the agent's frame (m), any shape; 1 outside R."""
        dx = np.asarray(dx, dtype=float)
        dy = np.asarray(dy, dtype=float)
        try:
            dx, dy = np.broadcast_arrays(dx, dy)
        except ValueError as exc:
            raise InputError(f"dx and dy shapes {dx.shape} and {dy.shape} do not "
                             "broadcast") from exc
        p = self.pdf(kind, style)
        rho = np.hypot(dx, dy)
        phi = np.mod(np.arctan2(dy, dx) - self.theta_edges[0], 2 * np.pi) + self.theta_edges[0]
        ir = np.searchsorted(self.rho_edges, rho, side="right") - 1
        it = np.clip(np.searchsorted(self.theta_edges, phi, side="right") - 1, 0, p.shape[1] - 1)
        inside = np.isfinite(rho) & (ir >= 0) & (ir < p.shape[0])
        out = np.ones(dx.shape, dtype=float)
        out[inside] = p[ir[inside], it[inside]]
        return out

    def lookup_world(self, kind: str, *, agent_xy, heading_rad: float, x, y,
                     style: str = "d43") -> np.ndarray:
        """p(delta | tau) at world points (x, y) for an agent at agent_xy with heading theta_i:
        delta = R_i^T ((x, y) - x_i), the factor F_i(x) of q(x) (padding 1 beyond R)."""
        ax, ay = (float(v) for v in np.asarray(agent_xy, dtype=float).ravel()[:2])
        if not (np.isfinite([ax, ay, heading_rad]).all()):
            raise InputError(f"agent_xy {agent_xy} and heading_rad {heading_rad} must be finite")
        gx = np.asarray(x, dtype=float) - ax
        gy = np.asarray(y, dtype=float) - ay
        c, s = math.cos(heading_rad), math.sin(heading_rad)
        return self.lookup(kind, c * gx + s * gy, -s * gx + c * gy, style=style)

    def entropy(self, kind: str) -> float:
        """Normalised entropy H-bar of this kind's histogram (crowdkit.ties.entropy)."""
        from crowdkit.ties.entropy import normalised_entropy
        return normalised_entropy(counts=self.counts(kind), rho_edges=self.rho_edges,
                                  theta_edges=self.theta_edges)

    # ------------------------------------------------------------------ storage
    def to_npz(self, path: str | Path, *, meta: dict | None = None) -> None:
        """Write edges and counts (and an optional JSON-able ``meta``) to an npz, no pickle."""
        np.savez(Path(path), rho_edges=self.rho_edges, theta_edges=self.theta_edges,
                 strong_counts=self.strong_counts, absent_counts=self.absent_counts,
                 format_version=np.int64(NPZ_FORMAT_VERSION),
                 meta_json=np.array(json.dumps(meta or {}, sort_keys=True)))

    @classmethod
    def from_npz(cls, path: str | Path) -> TieHistograms:
        p = Path(path)
        if not p.is_file():
            raise InputError(f"tie histogram file not found: {p}")
        try:
            z = np.load(p, allow_pickle=False)
        except (ValueError, OSError, EOFError) as exc:
            raise InputError(f"{p}: not a readable tie histogram npz ({exc})") from exc
        if not isinstance(z, np.lib.npyio.NpzFile):
            raise InputError(f"{p}: a single .npy array, not a tie histogram npz")
        with z:
            missing = [k for k in ("rho_edges", "theta_edges", "strong_counts", "absent_counts")
                       if k not in z.files]
            if missing:
                raise InputError(f"{p}: tie histogram npz lacks keys {missing}")
            try:
                arrays = [z[k] for k in ("rho_edges", "theta_edges", "strong_counts",
                                         "absent_counts")]
            except ValueError as exc:  # e.g. an object array, refused without pickle
                raise InputError(f"{p}: not a readable tie histogram npz ({exc})") from exc
        return cls(*arrays)

    @staticmethod
    def read_meta(path: str | Path) -> dict:
        """The ``meta`` dict stored by ``to_npz`` (empty if none)."""
        with np.load(Path(path), allow_pickle=False) as z:
            return json.loads(str(z["meta_json"])) if "meta_json" in z.files else {}


def _reference_pdf(n: np.ndarray, rho_edges: np.ndarray) -> np.ndarray:
    p = n / n.sum()
    p = p / p.mean()
    centres = 0.5 * (rho_edges[1:] + rho_edges[:-1])
    p[centres < 0.5, :] = 0.0
    p = gaussian_filter(p, sigma=1.0)
    p = 5.0 * np.tanh(p / 2.0)
    r_out = float(rho_edges[-1])
    fade_from = min(2.5, r_out)
    w = np.clip((centres - fade_from) / max(r_out - fade_from, 1e-12), 0.0, 1.0)[:, None]
    p = (1.0 - w) * p + w * 1.0
    p = gaussian_filter(p, sigma=1.0)
    return np.clip(np.clip(p, 0.0, 1000.0) ** 0.25, 0.0, 1.05)


def histogram_ties(ties: pd.DataFrame, *, rho_edges=RHO_EDGES_M,
                   theta_edges=THETA_EDGES_RAD) -> TieHistograms:
    """Counts of the ties table (columns rho_m, phi_rad, tie) on the polar grid."""
    missing = [c for c in ("rho_m", "phi_rad", "tie") if c not in ties.columns]
    if missing:
        raise InputError(f"ties table lacks columns {missing}; make it with compute_ties")
    _check_edges(rho_edges, theta_edges)
    rho_edges = np.asarray(rho_edges, float)
    theta_edges = np.asarray(theta_edges, float)
    nr, nt = len(rho_edges) - 1, len(theta_edges) - 1
    rho = ties["rho_m"].to_numpy(float)
    phi = np.mod(ties["phi_rad"].to_numpy(float) - theta_edges[0], 2 * np.pi) + theta_edges[0]
    ir = np.searchsorted(rho_edges, rho, side="right") - 1
    it = np.clip(np.searchsorted(theta_edges, phi, side="right") - 1, 0, nt - 1)
    ok = np.isfinite(rho) & np.isfinite(phi) & (ir >= 0) & (ir < nr)
    tie = ties["tie"]
    if isinstance(tie.dtype, pd.CategoricalDtype):  # fast path: compare codes, not strings
        codes = tie.cat.codes.to_numpy()
        is_kind = {k: codes == (list(tie.cat.categories).index(k) if k in tie.cat.categories else
                                -2)
                   for k in KINDS}
    else:
        tie = tie.astype(str).to_numpy()
        is_kind = {k: tie == k for k in KINDS}
    flat = ir * nt + it
    out = []
    for kind in KINDS:
        m = ok & is_kind[kind]
        out.append(np.bincount(flat[m], minlength=nr * nt).reshape(nr, nt).astype(float))
    return TieHistograms(rho_edges, theta_edges, out[0], out[1])


def training_frames(frames: np.ndarray, *, train_fraction: float = 0.7) -> np.ndarray:
    """The first round(train_fraction * n) distinct frame numbers, sorted."""
    if not (isinstance(train_fraction, (int, float)) and 0 < train_fraction <= 1):
        raise InputError(f"train_fraction must be in (0, 1], got {train_fraction!r}")
    u = np.unique(np.asarray(frames, dtype=np.int64))
    return u[: int(round(train_fraction * u.size))]


def learn_histograms(traj_or_ties: pd.DataFrame, *, train_fraction: float = 0.7,
                     params: TieParams = TieParams(), rho_edges=RHO_EDGES_M,
                     theta_edges=THETA_EDGES_RAD, rate_hz: float | None = None,
                     train_frames=None) -> TieHistograms:
    """Learn p(delta|tau=S,H), p(delta|tau=A,H) from the first train_fraction of the frames.

    Accepts a canonical trajectory table (ties are computed with ``params``; the split is over
    the recording's frames) or a ties table from ``compute_ties`` (``params`` unused; the split
    is over the frames present in it). The split is per (dataset, scene). ``train_frames``
    (frame numbers) replaces the split when given, e.g. the trajectory split for a ties table.
    """
    if not isinstance(traj_or_ties, pd.DataFrame):
        raise InputError(f"expected a DataFrame, got {type(traj_or_ties).__name__}")
    df = traj_or_ties
    is_traj = schema.X in df.columns and schema.AGENT_ID in df.columns
    if schema.FRAME not in df.columns:
        raise InputError("table lacks a 'frame' column")
    keys = [c for c in (schema.DATASET, schema.SCENE) if c in df.columns]
    groups = df.groupby(keys, sort=True, observed=True) if keys else [((), df)]
    hist = histogram_ties(_no_ties(), rho_edges=rho_edges, theta_edges=theta_edges)
    for _, g in groups:
        f = g[schema.FRAME].to_numpy(np.int64)
        train = (training_frames(f, train_fraction=train_fraction) if train_frames is None
                 else np.unique(np.asarray(train_frames, dtype=np.int64)))
        part = g[np.isin(f, train)]
        if len(part) == 0:
            continue
        if is_traj:
            part = part.copy()
            part.attrs = dict(df.attrs)
            part = compute_ties(part, params=params, rate_hz=rate_hz)
        hist = hist.merge(histogram_ties(part, rho_edges=rho_edges, theta_edges=theta_edges))
    return hist


def _no_ties() -> pd.DataFrame:
    return pd.DataFrame({"rho_m": np.empty(0), "phi_rad": np.empty(0),
                         "tie": pd.Categorical([], categories=KINDS)})
