"""Observation/prediction windows and the ETH/UCY leave-one-out benchmarks.

A window is L = n_obs + n_pred samples spaced ``step_s`` apart (defaults 8 + 12 at 0.4 s:
3.2 s observed, 4.8 s predicted). Durations are in seconds and converted with the table's
``dt_s``; ``step_s`` must be an integer multiple r of ``dt_s`` (every r-th sample is taken,
nothing is interpolated), otherwise an InputError is raised.

Windowing (``WindowSpec``, Social-GAN's ``TrajectoryDataset`` convention): a window starts at
every annotated frame; its agents are those present at all L sample times, and they are each
other's neighbours. Windows are L consecutive *times* (S-GAN: L consecutive rows of its
unique-frame list), so a window never spans a gap in the frame counter. ``min_agents`` (default
1, lone pedestrians kept as the Social-Ways code does; S-GAN's loader is ``min_agents=2``) drops
windows with fewer agents; the test-set sizes of both: docs/prediction.md.

Splits: ``build_benchmark(name)``, the Social-GAN leave-one-out protocol as Trajectron++ lays it
out (test = the scene's ``all_data`` file(s), train/val = the ``_train``/``_val`` files of every
other sequence; datasets/MANIFEST.md, F-SGAN4); ``build_temporal_benchmark(sequence)``, the
Social-Ways code's split (the first 4/5 of one scene's windows in time for training, the rest
for testing, the last ``val_fraction`` of training held out for validation, AC-VRNN's choice).
Time bases of the leave-one-out files (``time``: published, physical, matched, the default of
conf/prediction): ``build_benchmark``; biwi_eth.txt's samples are 0.667 s apart (``time_scale``).
Model inputs use observed positions only (``observed_states``: backward differences, v_0 := v_1
as the reference ``get_traj_4d``); which agents enter a window still depends on their presence
during the prediction horizon (as in S-GAN and the Social-Ways code).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
import pandas as pd

from crowdkit import schema
from crowdkit.errors import InputError

BENCHMARKS: dict[str, tuple[str, ...]] = {
    "eth": ("biwi_eth",),
    "hotel": ("biwi_hotel",),
    "univ": ("students001", "students003"),
    "zara1": ("crowds_zara01",),
    "zara2": ("crowds_zara02",),
}
SEQUENCES: tuple[str, ...] = (
    "biwi_eth", "biwi_hotel", "crowds_zara01", "crowds_zara02", "crowds_zara03",
    "students001", "students003", "uni_examples",
)
PLACES: dict[str, tuple[str, ...]] = {  # the sequences filmed at one place
    "eth": ("biwi_eth",),
    "hotel": ("biwi_hotel",),
    "univ": ("students001", "students003", "uni_examples"),
    "zara": ("crowds_zara01", "crowds_zara02", "crowds_zara03"),
}
_TOL = 1e-6


@dataclass(frozen=True)
class WindowSpec:
    """Window lengths in seconds, the sample step in seconds and the agent-count filter."""

    obs_s: float = 3.2
    pred_s: float = 4.8
    step_s: float = 0.4
    min_agents: int = 1

    def steps(self) -> tuple[int, int]:
        """(n_obs, n_pred): the number of observed and predicted samples."""
        n_obs, n_pred = _int_ratio(self.obs_s, self.step_s,
                                   "obs_s"), _int_ratio(self.pred_s, self.step_s, "pred_s")
        if n_obs < 2 or n_pred < 1:
            raise InputError(f"need at least 2 observed and 1 predicted step, got {n_obs} and "
                             f"{n_pred}")
        return n_obs, n_pred


def _int_ratio(num: float, den: float, name: str) -> int:
    if not (np.isfinite(num) and np.isfinite(den) and num > 0 and den > 0):
        raise InputError(f"{name}={num} and step {den} must be positive")
    r = num / den
    k = int(round(r))
    if k < 1 or abs(r - k) > _TOL * max(1.0, r):
        raise InputError(f"{name}={num} s is not an integer multiple of {den} s")
    return k


@dataclass(frozen=True, eq=False)
class WindowSet:
    """Windows of many agents, sorted by window (``group``), agents of one window contiguous.

    obs (N, n_obs, 2) and fut (N, n_pred, 2) are world positions in metres; ``group`` (N,) the
    window id (agents sharing it are neighbours); ``t_last_obs_s`` the time of the last observed
    sample; ``scene`` the sequence name; ``dt_s`` the window step.
    """

    obs: np.ndarray
    fut: np.ndarray
    group: np.ndarray
    agent_id: np.ndarray
    t_last_obs_s: np.ndarray
    scene: np.ndarray
    dt_s: float

    def __len__(self) -> int:
        return int(self.obs.shape[0])

    @property
    def n_windows(self) -> int:
        return int(np.unique(self.group).size)

    def subset(self, mask: np.ndarray) -> WindowSet:
        """The agents where ``mask`` is true (keep whole windows to keep neighbourhoods intact)."""
        return WindowSet(self.obs[mask], self.fut[mask], self.group[mask], self.agent_id[mask],
                         self.t_last_obs_s[mask], self.scene[mask], self.dt_s)

    def to_arrays(self, prefix: str = "") -> dict[str, np.ndarray]:
        """Plain arrays (fixed-width unicode for scene) for ``np.savez``; no pickled objects."""
        out = {prefix + f.name: np.asarray(getattr(self, f.name)) for f in fields(self)}
        out[prefix + "scene"] = out[prefix + "scene"].astype(str)
        out[prefix + "dt_s"] = np.asarray(self.dt_s, dtype=np.float64)
        return out

    @classmethod
    def from_arrays(cls, arrays, prefix: str = "") -> WindowSet:
        try:
            return cls(
                obs=np.asarray(arrays[prefix + "obs"], dtype=np.float64),
                fut=np.asarray(arrays[prefix + "fut"], dtype=np.float64),
                group=np.asarray(arrays[prefix + "group"], dtype=np.int64),
                agent_id=np.asarray(arrays[prefix + "agent_id"], dtype=np.int64),
                t_last_obs_s=np.asarray(arrays[prefix + "t_last_obs_s"], dtype=np.float64),
                scene=np.asarray(arrays[prefix + "scene"]).astype(str),
                dt_s=float(arrays[prefix + "dt_s"]),
            )
        except KeyError as exc:
            raise InputError(f"window arrays lack key {exc.args[0]!r}") from None

    def to_npz(self, path: str | Path) -> None:
        np.savez(path, **self.to_arrays())

    @classmethod
    def from_npz(cls, path: str | Path) -> WindowSet:
        with np.load(path, allow_pickle=False) as z:
            return cls.from_arrays(z)


def _empty(n_obs: int, n_pred: int, dt_s: float) -> WindowSet:
    return WindowSet(np.zeros((0, n_obs, 2)), np.zeros((0, n_pred, 2)), np.zeros(0, np.int64),
                     np.zeros(0, np.int64), np.zeros(0), np.zeros(0, dtype="<U1"), dt_s)


def build_windows(table: pd.DataFrame, *, spec: WindowSpec = WindowSpec(), scene: str
                  | None = None) -> WindowSet:
    """All windows of one scene's canonical table (see the module docstring for the convention)."""
    for col in (schema.T, schema.AGENT_ID, schema.X, schema.Y):
        if col not in table.columns:
            raise InputError(f"trajectory table lacks column {col!r}")
    if schema.META_DT not in table.attrs:
        raise InputError("trajectory table has no 'dt_s' in attrs; read it with crowdkit.io")
    dt = float(table.attrs[schema.META_DT])
    n_obs, n_pred = spec.steps()
    stride = _int_ratio(spec.step_s, dt, "step_s")
    if spec.min_agents < 1:
        raise InputError(f"min_agents={spec.min_agents} must be >= 1")
    name = scene if scene is not None else (str(table[schema.SCENE].iloc[0]) if len(table) else "")
    if len(table) == 0:
        return _empty(n_obs, n_pred, spec.step_s)

    t = table[schema.T].to_numpy(np.float64)
    runs = _grid_runs(t, dt, name)
    if len(runs) > 1:  # each stretch on its own grid; no window spans the gap between two
        return concat_windows([build_windows(table[(t >= lo) & (t <= hi)], spec=spec, scene=name)
                               for lo, hi in runs])
    k = np.rint((t - t.min()) / dt).astype(np.int64)
    ids, agent_idx = np.unique(table[schema.AGENT_ID].to_numpy(), return_inverse=True)
    n_frames = int(k.max()) + 1
    # Dense (agent, frame) grids: ETH/UCY scenes are at most a few hundred x ~2000 cells.
    pos = np.full((ids.size, n_frames, 2), np.nan)
    pos[agent_idx, k] = table[[schema.X, schema.Y]].to_numpy(np.float64)
    present = ~np.isnan(pos[..., 0])

    length = n_obs + n_pred
    offsets = stride * np.arange(length)
    starts = np.unique(k)
    starts = starts[starts + offsets[-1] < n_frames]
    if starts.size == 0:
        return _empty(n_obs, n_pred, spec.step_s)
    full = present[:, starts[:, None] + offsets[None, :]].all(axis=2)  # (A, S)
    keep = full.sum(axis=0) >= spec.min_agents
    starts, full = starts[keep], full[:, keep]
    win, ag = np.nonzero(full.T)  # sorted by window, then agent index (= agent_id order)
    traj = pos[ag[:, None], starts[win][:, None] + offsets[None, :]]  # (N, L, 2)
    t_last = (starts[win] + offsets[n_obs - 1]) * dt + table[schema.T].min()
    return WindowSet(
        obs=traj[:, :n_obs].copy(), fut=traj[:, n_obs:].copy(), group=win.astype(np.int64),
        agent_id=ids[ag].astype(np.int64), t_last_obs_s=t_last.astype(np.float64),
        scene=np.full(win.size, name), dt_s=spec.step_s,
    )


def _grid_runs(t: np.ndarray, dt: float, name: str) -> list[tuple[float, float]]:
    """(first, last) time of each stretch of the times ``t`` (s) on one grid of step ``dt`` (s).
    The grid's phase may change only across a gap, a step of more than 1.5 dt, i.e. at least one
    sample missing (seq_eth's obsmat: its frames are 0, 5 and 3 mod 6 in three stretches of the
    recording); otherwise InputError."""
    u = np.unique(t)
    k = (u - u[0]) / dt
    phase = np.diff(k - np.rint(k))
    change = np.abs(phase - np.rint(phase)) > 1e-3
    bad = change & (np.diff(u) <= 1.5 * dt)
    if bad.any():
        raise InputError(f"scene {name!r}: times are not on a {dt} s grid (t = "
                         f"{u[1:][bad][0]:.3f} s)")
    return [(r[0], r[-1]) for r in np.split(u, np.flatnonzero(change) + 1)]


def windows_from_arrays(obs: np.ndarray, fut: np.ndarray, *, dt_s: float, group: np.ndarray
                        | None = None, scene: str = "synthetic") -> WindowSet:
    """A WindowSet of given observed/future positions (e.g. the toy benchmark).

    ``group`` (N,) window ids (sorted); default: every agent alone in its window (no neighbours).
    """
    obs = np.asarray(obs, dtype=np.float64)
    fut = np.asarray(fut, dtype=np.float64)
    if (obs.ndim != 3 or fut.ndim != 3 or obs.shape[0] != fut.shape[0] or obs.shape[-1] != 2
            or fut.shape[-1] != 2):
        raise InputError(f"obs (N, n_obs, 2) and fut (N, n_pred, 2) do not match: {obs.shape}, "
                         f"{fut.shape}")
    if not (np.isfinite(obs).all() and np.isfinite(fut).all()):
        raise InputError("obs/fut contain NaN or inf")
    n = obs.shape[0]
    g = np.arange(n, dtype=np.int64) if group is None else np.asarray(group, dtype=np.int64)
    if g.shape != (n,) or np.any(np.diff(g) < 0):
        raise InputError("group must hold one sorted window id per agent")
    t = np.arange(n, dtype=np.float64) * dt_s
    return WindowSet(obs, fut, g, np.arange(n, dtype=np.int64), t, np.full(n, scene), float(dt_s))


def concat_windows(sets: list[WindowSet]) -> WindowSet:
    """One WindowSet of several, with window ids renumbered so that they stay distinct."""
    sets = [s for s in sets if len(s)] or sets[:1]
    if not sets:
        raise InputError("concat_windows needs at least one WindowSet")
    if len({round(s.dt_s, 9) for s in sets}) > 1:
        raise InputError("cannot concatenate windows with different dt_s")
    groups, off = [], 0
    for s in sets:
        _, g = np.unique(s.group, return_inverse=True)
        groups.append(g + off)
        off += int(g.max()) + 1 if g.size else 0
    cat = lambda name: np.concatenate([getattr(s, name) for s in sets])  # noqa: E731
    return WindowSet(cat("obs"), cat("fut"), np.concatenate(groups).astype(np.int64),
                     cat("agent_id"), cat("t_last_obs_s"), cat("scene").astype(str), sets[0].dt_s)


def neighbour_index(group: np.ndarray) -> np.ndarray:
    """(N, M) indices of each agent's neighbours (same window, not itself), padded with -1.

    ``group`` must be sorted (agents of a window contiguous), as in every WindowSet and batch.
    M = (largest window size) - 1; the padding mask is ``index >= 0``.
    """
    group = np.asarray(group)
    n = group.size
    if n == 0:
        return np.zeros((0, 0), np.int64)
    if np.any(np.diff(group) < 0):
        raise InputError("neighbour_index needs agents sorted by window (group)")
    _, start, size = np.unique(group, return_index=True, return_counts=True)
    inv = np.repeat(np.arange(start.size), size)
    m = int(size.max())
    cand = start[inv][:, None] + np.arange(m)[None, :]
    valid = (np.arange(m)[None, :] < size[inv][:, None]) & (cand != np.arange(n)[:, None])
    order = np.argsort(~valid, axis=1, kind="stable")  # valid entries first, in index order
    idx = np.where(valid, cand, -1)
    idx = np.take_along_axis(idx, order, axis=1)[:, : m - 1]
    return idx.astype(np.int64)


def _group_ranges(group: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if np.any(np.diff(group) < 0):
        raise InputError("WindowSet agents must be sorted by window (group)")
    _, start, size = np.unique(group, return_index=True, return_counts=True)
    return start, size


def batch_indices(ws: WindowSet, *, batch_size: int, rng: np.random.Generator
                  | None) -> list[np.ndarray]:
    """Agent indices of each batch: whole windows, shuffled by ``rng`` (None: time order), packed
    up to ``batch_size`` agents (a larger window is a batch of its own)."""
    start, size = _group_ranges(ws.group)
    order = rng.permutation(start.size) if rng is not None else np.arange(start.size)
    batches, cur, n_cur = [], [], 0
    for g in order:
        if cur and n_cur + size[g] > batch_size:
            batches.append(np.concatenate(cur))
            cur, n_cur = [], 0
        cur.append(np.arange(start[g], start[g] + size[g]))
        n_cur += int(size[g])
    if cur:
        batches.append(np.concatenate(cur))
    return batches


def observed_states(obs: np.ndarray, *, dt_s: float) -> np.ndarray:
    """[x, y, vx, vy] (m, m/s) of observed positions (..., n_obs, 2) by backward differences.

    v_k = (p_k - p_{k-1}) / dt_s for k >= 1 and v_0 := v_1: only observed samples are used.
    """
    obs = np.asarray(obs)
    if obs.shape[-2] < 2:
        raise InputError("observed_states needs at least two observed positions")
    v = np.diff(obs, axis=-2) / dt_s
    v = np.concatenate([v[..., :1, :], v], axis=-2)
    return np.concatenate([obs, v], axis=-1)


# --------------------------------------------------------------------------- benchmarks

@dataclass(frozen=True, eq=False)
class Benchmark:
    """A named train/val/test split of windows (``name`` e.g. ``"eth"`` or ``"hotel-temporal"``)."""

    name: str
    train: WindowSet
    val: WindowSet
    test: WindowSet

    def to_npz(self, path: str | Path) -> None:
        arrays = {"name": np.asarray(self.name)}
        for part in ("train", "val", "test"):
            arrays.update(getattr(self, part).to_arrays(prefix=part + "/"))
        np.savez(path, **arrays)

    @classmethod
    def from_npz(cls, path: str | Path) -> Benchmark:
        with np.load(path, allow_pickle=False) as z:
            return cls(str(z["name"]), *(WindowSet.from_arrays(z, prefix=p + "/")
                                         for p in ("train", "val", "test")))


ETH_OBSMAT = Path("eth") / "seq_eth" / "obsmat.txt"  # seq_eth's own annotation, datasets/-relative
TIMES = ("published", "physical", "matched")


def time_scale(sequence: str) -> float:
    """Physical seconds per nominal second of a sequence's published file: 25/15 for biwi_eth
    (10 frames of a 15 fps video, 0.667 s, read as 0.4 s: datasets/MANIFEST.md, F-SGAN4), else 1."""
    from crowdkit.io import sgan_txt

    return sgan_txt.NOMINAL_FPS / sgan_txt.physical_fps(Path(f"{sequence}.txt"))


def stretch(table: pd.DataFrame, factor: float) -> pd.DataFrame:
    """``table`` sampled every ``factor`` dt of its time and read dt apart, as biwi_eth.txt's
    0.667 s samples are read as 0.4 s (``factor`` 25/15): positions linearly interpolated within
    each agent's track (a step of more than 1.5 dt ends a track), on one grid from the table's
    first time. Columns scene, frame (the source's, interpolated and rounded), t, agent_id, x, y;
    ``attrs`` kept."""
    if not (np.isfinite(factor) and factor > 0):
        raise InputError(f"stretch factor {factor} must be positive")
    dt = float(table.attrs[schema.META_DT])
    t0, step = float(table[schema.T].min()), dt * factor
    parts = []
    for aid, g in table.sort_values(schema.T).groupby(schema.AGENT_ID, sort=True):
        t = g[schema.T].to_numpy(np.float64)
        cols = {c: g[c].to_numpy(np.float64) for c in (schema.X, schema.Y, schema.FRAME)}
        for track in np.split(np.arange(t.size), np.flatnonzero(np.diff(t) > 1.5 * dt) + 1):
            ts = t[track]
            j = np.arange(np.ceil((ts[0] - t0) / step - 1e-9),
                          np.floor((ts[-1] - t0) / step + 1e-9) + 1)
            at = {c: np.interp(t0 + j * step, ts, v[track]) for c, v in cols.items()}
            parts.append(pd.DataFrame({
                schema.FRAME: np.rint(at[schema.FRAME]).astype(np.int64), schema.T: t0 + j * dt,
                schema.AGENT_ID: aid, schema.X: at[schema.X], schema.Y: at[schema.Y]}))
    out = (pd.concat(parts, ignore_index=True) if parts else
           pd.DataFrame(columns=[schema.FRAME, schema.T, schema.AGENT_ID, schema.X, schema.Y]))
    out = out.sort_values([schema.T, schema.AGENT_ID], kind="stable").reset_index(drop=True)
    out.insert(0, schema.SCENE, table[schema.SCENE].iloc[0] if len(table) else "")
    out.attrs = dict(table.attrs)
    return out


def _read_sequence(path: Path, scene: str, time: str) -> pd.DataFrame:
    from crowdkit.io import read_trajectories  # io is a sibling feature; import on use

    return read_trajectories(path, format="sgan_txt", scene=scene, time=time)


def _physical_eth(root: Path, folder: str, eth_obsmat: Path) -> pd.DataFrame:
    """biwi_eth's rows of ``folder`` (all_data, train or val) from seq_eth's obsmat, 0.4 s apart
    in physical time: the frames up to the last of biwi_eth_train.txt for train, the later ones
    for val (the same cut in the same frame counter), all for all_data."""
    from crowdkit.io import read_trajectories

    table = read_trajectories(eth_obsmat, format="eth_obsmat", scene="biwi_eth")
    if folder == "all_data":
        return table
    cut = _read_sequence(root / "train" / "biwi_eth_train.txt", "biwi_eth", "published")
    keep = table[schema.FRAME] <= cut[schema.FRAME].max()
    return table[keep if folder == "train" else ~keep]


def build_benchmark(name: str, *, data_dir: str | Path, spec: WindowSpec = WindowSpec(),
                    time: str = "published", eth_obsmat: str | Path | None = None) -> Benchmark:
    """Leave-one-out benchmark ``name`` (eth, hotel, univ, zara1, zara2) from ``data_dir``.

    ``data_dir`` is the ``eth_ucy_sgan`` folder (with all_data/, train/, val/). ``time``:

    - "published": every file read at 0.4 s steps, as the published tables, though biwi_eth's
      samples are really 0.667 s apart (``time_scale``);
    - "physical": biwi_eth from seq_eth's obsmat, ``eth_obsmat`` (default
      ``data_dir/../eth/seq_eth/obsmat.txt``), at its own 0.4 s annotation rate, test included;
    - "matched": the published test; training and validation at the test file's sampling
      interval (``time_scale``), so that their windows span the same physical time as the
      test's. Training holds the published windows and, of each sequence sampled otherwise, its
      windows resampled at the test's interval; validation holds the latter in place of the
      published. eth: the other sequences ``stretch``-ed by 25/15; the others: biwi_eth from the
      obsmat as under "physical".
    """
    if name not in BENCHMARKS:
        raise InputError(f"unknown benchmark {name!r}; known: {sorted(BENCHMARKS)}")
    if time not in TIMES:
        raise InputError(f"unknown time {time!r}; known: {TIMES}", argument="time")
    root = Path(data_dir)
    obsmat = Path(eth_obsmat) if eth_obsmat is not None else root.parent / ETH_OBSMAT
    test_seqs = BENCHMARKS[name]
    others = [s for s in SEQUENCES if s not in test_seqs]

    def table(folder: str, s: str, suffix: str) -> pd.DataFrame:
        if time == "physical" and s == "biwi_eth":
            return _physical_eth(root, folder, obsmat)
        return _read_sequence(root / folder / f"{s}{suffix}.txt", s,
                              "physical" if time == "physical" else "published")

    def at_test_rate(folder: str, s: str, suffix: str) -> pd.DataFrame | None:
        """Sequence ``s`` at the test file's sampling interval; None where it is so already."""
        scale, test_scale = time_scale(s), time_scale(test_seqs[0])
        if scale == test_scale:
            return None
        if s == "biwi_eth":  # the test is at 0.4 s: seq_eth's own annotation
            return _physical_eth(root, folder, obsmat)
        return stretch(table(folder, s, suffix), test_scale / scale)

    def part(folder: str, seqs, suffix: str, published: bool = True, matched: bool = False):
        resampled = {s: at_test_rate(folder, s, suffix) for s in seqs} if matched else {}
        tables = [(s, table(folder, s, suffix)) for s in seqs  # the published, then the resampled
                  if published or resampled.get(s) is None]
        tables += [(s, t) for s, t in resampled.items() if t is not None]
        return concat_windows([build_windows(t, spec=spec, scene=s) for s, t in tables])

    m = time == "matched"
    return Benchmark(name=name, train=part("train", others, "_train", matched=m),
                     val=part("val", others, "_val", published=not m, matched=m),
                     test=part("all_data", test_seqs, ""))


def _held_out(b: Benchmark, label: str, seqs) -> Benchmark:
    """``b`` trained without the sequences ``seqs``, validated on all their windows (train and
    val files), with an empty test: the fold ``<b.name>/-<label>``."""
    held_train, held_val = np.isin(b.train.scene, seqs), np.isin(b.val.scene, seqs)
    return Benchmark(name=f"{b.name}/-{label}", train=b.train.subset(~held_train),
                     val=concat_windows([b.train.subset(held_train), b.val.subset(held_val)]),
                     test=b.test.subset(np.zeros(len(b.test), dtype=bool)))


def unseen_place_folds(b: Benchmark) -> list[Benchmark]:
    """Validation on a place the model has not seen, from ``b``'s training data only: for each
    place with sequences in ``b.train`` (``PLACES``), a fold that trains on ``b.train`` without
    that place and validates on all its windows (train and val files), as the leave-one-out test
    meets a new place; ``b.test`` is never used (each fold's test is empty). Named
    ``<b.name>/-<place>``."""
    return [_held_out(b, place, seqs) for place, seqs in PLACES.items()
            if np.isin(b.train.scene, seqs).any() or np.isin(b.val.scene, seqs).any()]


def unseen_recording_folds(b: Benchmark) -> list[Benchmark]:
    """Validation on a new recording of a place seen in training, from ``b``'s training data
    only: for each sequence of ``b.train`` whose place has another sequence there, a fold that
    trains without that sequence and validates on all its windows. Named
    ``<b.name>/-<sequence>``."""
    present = set(b.train.scene)
    return [_held_out(b, s, (s,)) for seqs in PLACES.values() for s in seqs
            if s in present and len(present & set(seqs)) > 1]


def folds_like_test(b: Benchmark) -> list[Benchmark]:
    """The folds of ``b``'s test condition: ``unseen_recording_folds`` where the place of
    ``b.test`` has a sequence in ``b.train`` (univ: uni_examples; zara1, zara2: the other zara
    recordings), else ``unseen_place_folds`` (eth, hotel)."""
    test_places = {p for p, seqs in PLACES.items() if set(seqs) & set(b.test.scene)}
    seen = any(set(PLACES[p]) & set(b.train.scene) for p in test_places)
    return unseen_recording_folds(b) if seen else unseen_place_folds(b)


def matched_folds(make_folds, name: str, *, data_dir: str | Path, spec: WindowSpec = WindowSpec(),
                  eth_obsmat: str | Path | None = None) -> list[Benchmark]:
    """``make_folds`` (e.g. ``folds_like_test``) of benchmark ``name`` at the matched time base,
    as ``build_benchmark(time="matched")`` trains and validates: each fold of the published
    split trains on the matched training split without its held-out sequences and validates on
    all their windows at the test file's sampling interval (of a sequence sampled otherwise, its
    resampled windows only: hotel's fold without eth validates on biwi_eth from the obsmat)."""
    published = build_benchmark(name, data_dir=data_dir, spec=spec)
    matched = build_benchmark(name, data_dir=data_dir, spec=spec, time="matched",
                              eth_obsmat=eth_obsmat)
    resampled = np.arange(len(matched.train)) >= len(published.train)  # after the published
    at_rate = resampled | ~np.isin(matched.train.scene, np.unique(matched.train.scene[resampled]))
    folds = []
    for f in make_folds(published):
        held = np.unique(f.val.scene)
        out = np.isin(matched.train.scene, held)
        folds.append(Benchmark(name=f.name, train=matched.train.subset(~out), test=f.test,
                               val=concat_windows([matched.train.subset(out & at_rate),
                                                   matched.val.subset(np.isin(matched.val.scene,
                                                                              held))])))
    return folds


def temporal_split(ws: WindowSet, *, train_fraction: float = 0.8) -> tuple[WindowSet, WindowSet]:
    """The first ``train_fraction`` of the windows (in time order) and the rest."""
    if not 0.0 < train_fraction < 1.0:
        raise InputError(f"train_fraction={train_fraction} must be in (0, 1)")
    g = np.unique(ws.group)
    t_of_g = np.array([ws.t_last_obs_s[ws.group == x][0] for x in g]) if g.size else np.zeros(0)
    ordered = g[np.argsort(t_of_g, kind="stable")]
    cut = int(np.floor(train_fraction * ordered.size))
    first = np.isin(ws.group, ordered[:cut])
    return ws.subset(first), ws.subset(~first)


def build_temporal_benchmark(sequence: str, *, data_dir: str | Path,
                             spec: WindowSpec = WindowSpec(),
                             train_fraction: float = 0.8, val_fraction: float = 0.2,
                             time: str = "published") -> Benchmark:
    """The Social-Ways code's within-scene split of one sequence's ``all_data`` file."""
    if sequence not in SEQUENCES:
        raise InputError(f"unknown sequence {sequence!r}; known: {SEQUENCES}")
    ws = build_windows(
        _read_sequence(Path(data_dir) / "all_data" / f"{sequence}.txt", sequence, time),
        spec=spec, scene=sequence)
    train, test = temporal_split(ws, train_fraction=train_fraction)
    train, val = temporal_split(train, train_fraction=1.0 - val_fraction)
    return Benchmark(name=f"{sequence}-temporal", train=train, val=val, test=test)
