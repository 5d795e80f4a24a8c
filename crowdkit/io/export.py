"""Export of a canonical trajectory table to PedPy and to JuPedSim's SQLite trajectory file.

    td = to_pedpy(traj)                                   # pedpy.TrajectoryData
    write_jupedsim_sqlite(traj, "run.sqlite")             # for load_trajectory_from_jupedsim_sqlite
    v = individual_speed(traj, frame_step=5)              # = pedpy.compute_individual_speed

Any canonical table works, recorded (``crowdkit.io.read_trajectories``) or simulated
(``crowdkit.sim``), one (dataset, scene) at a time (``scene=``). Positions in m, times in s.
``frames="samples"`` (default) numbers PedPy frames by annotated sample,
k = round((t - t0) / dt_s) at ``frame_rate = 1/dt_s``; ``frames="native"`` keeps crowdkit's
``frame`` at ``attrs["fps"]``. The SQLite file is JuPedSim's version-2 layout (the newest that
PedPy 1.5's loaders accept). ``individual_speed`` is PedPy's BORDER_EXCLUDE speed,
v_i = |X_{i+n} - X_{i-n}| / (t_{i+n} - t_{i-n}) (m/s) over n = ``frame_step`` rows of one
agent, computed without pedpy: a centred difference, never a model input. pedpy and shapely are
imported inside the functions that need them (pedpy is a test-only dependency). Frame
numbering, orientation and geometry hash, with their reasons: docs/pedpy.md.
"""

from __future__ import annotations

import hashlib
import os
import sqlite3
from pathlib import Path

import numpy as np
import pandas as pd

from crowdkit import schema as S
from crowdkit.errors import CrowdkitError, InputError

JUPEDSIM_SQLITE_VERSION = 2
FRAMES = ("samples", "native")
HULL_BUFFER_M = 1.0
SPEED = "speed"
_GRID_TOL = 1e-6  # samples: how far t/dt_s may sit from an integer (float noise of t = Σ dt)


def to_pedpy(traj: pd.DataFrame, *, scene: str | tuple[str, str] | None = None,
             frames: str = "samples"):
    """The positions of one (dataset, scene) of ``traj`` as a ``pedpy.TrajectoryData``.

    Rows are sorted by (id, frame); ``frames`` sets PedPy's frame numbers and frame rate (module
    docstring: with the default, PedPy's time = ``t`` when ``t`` lies on multiples of dt_s).
    """
    pedpy = _import_pedpy()
    df = _select(traj, scene=scene)
    k, fps = _pedpy_frames(df, frames=frames)
    data = pd.DataFrame({"id": df[S.AGENT_ID].to_numpy(), "frame": k,
                         "x": df[S.X].to_numpy(), "y": df[S.Y].to_numpy()})
    return pedpy.TrajectoryData(data=data, frame_rate=fps)


def write_jupedsim_sqlite(traj: pd.DataFrame, path: str | Path, *,
                          scene: str | tuple[str, str] | None = None,
                          geometry_wkt: str | None = None, frames: str = "samples",
                          overwrite: bool = False) -> Path:
    """Write one (dataset, scene) of ``traj`` as a JuPedSim SQLite trajectory file (version 2).

    ``geometry_wkt``: the walkable area, one valid POLYGON in metres; default the convex hull of
    all positions buffered by 1 m. The file is built in a temporary sibling and renamed into
    place; an existing ``path`` is refused unless ``overwrite=True``. Returns the path.
    """
    p = Path(path)
    if p.exists() and not overwrite:
        raise InputError(f"{p}: file exists; pass overwrite=True to replace it")
    if not p.parent.is_dir():
        raise InputError(f"{p}: folder {p.parent} does not exist")
    df = _select(traj, scene=scene)
    k, fps = _pedpy_frames(df, frames=frames)
    wkt, bounds = _walkable_wkt(df, geometry_wkt)
    ori = _orientation(df)
    # Frame-major rows, as JuPedSim writes them; each agent's rows stay in frame order, which
    # PedPy's speeds (a shift within each id, in row order) rely on.
    order = np.lexsort((df[S.AGENT_ID].to_numpy(), k))
    rows = zip(k[order].tolist(), df[S.AGENT_ID].to_numpy()[order].tolist(),
               df[S.X].to_numpy()[order].tolist(), df[S.Y].to_numpy()[order].tolist(),
               ori[order, 0].tolist(), ori[order, 1].tolist())
    geo_hash = int.from_bytes(hashlib.sha256(wkt.encode()).digest()[:8], "big", signed=True)
    meta = [("version", str(JUPEDSIM_SQLITE_VERSION)), ("fps", repr(fps)),
            ("xmin", repr(bounds[0])), ("ymin", repr(bounds[1])),
            ("xmax", repr(bounds[2])), ("ymax", repr(bounds[3]))]
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    try:
        if tmp.exists():
            tmp.unlink()
        con = sqlite3.connect(tmp)
        try:
            with con:  # one transaction: committed on success, rolled back on error
                _create_tables(con)
                con.executemany("INSERT INTO metadata VALUES(?, ?)", meta)
                con.execute("INSERT INTO geometry VALUES(?, ?)", (geo_hash, wkt))
                con.executemany("INSERT INTO frame_data VALUES(?, ?)",
                                ((f, geo_hash) for f in range(min(0, int(k.min())),
                                                              int(k.max()) + 1)))
                con.executemany("INSERT INTO trajectory_data VALUES(?, ?, ?, ?, ?, ?)", rows)
        finally:
            con.close()
        os.replace(tmp, p)
    except sqlite3.Error as exc:
        raise CrowdkitError(f"{p}: cannot write the SQLite file ({exc})") from exc
    finally:
        if tmp.exists():
            tmp.unlink()
    return p


def individual_speed(traj: pd.DataFrame, *, frame_step: int) -> pd.DataFrame:
    """PedPy's BORDER_EXCLUDE individual speed: ``|X_{i+n} - X_{i-n}| / (t_{i+n} - t_{i-n})``.

    n = ``frame_step`` samples of the same agent (in frame order, across gaps); every scene of
    ``traj`` is handled. Returns dataset, scene, agent_id, frame, t, ``speed`` and the centred
    velocity vx, vy (m/s) for the rows with n samples on both sides. A centred difference: a
    descriptive statistic, not a model input.
    """
    if isinstance(frame_step, bool) or not isinstance(frame_step, (int, np.integer)) \
            or frame_step < 1:
        raise InputError(f"frame_step must be an integer ≥ 1, got {frame_step!r}")
    n = int(frame_step)
    _check_table(traj)
    df = traj.sort_values([S.DATASET, S.SCENE, S.AGENT_ID, S.FRAME], kind="stable")
    group = df.groupby([S.DATASET, S.SCENE, S.AGENT_ID], sort=False).ngroup().to_numpy()
    x, y, t = (df[c].to_numpy(dtype=np.float64) for c in (S.X, S.Y, S.T))
    i = np.arange(n, len(df) - n)
    i = i[(group[i - n] == group[i]) & (group[i + n] == group[i])]
    dt = t[i + n] - t[i - n]
    vx = (x[i + n] - x[i - n]) / dt
    vy = (y[i + n] - y[i - n]) / dt
    out = df.iloc[i][[S.DATASET, S.SCENE, S.AGENT_ID, S.FRAME, S.T]].reset_index(drop=True)
    out[SPEED] = np.hypot(x[i + n] - x[i - n], y[i + n] - y[i - n]) / dt
    out[S.VX] = vx
    out[S.VY] = vy
    out.attrs = dict(traj.attrs)
    return out


# --------------------------------------------------------------------------------------------

def _import_pedpy():
    try:
        import pedpy
    except ImportError:
        raise CrowdkitError("PedPy export needs the pedpy package: pip install pedpy "
                            "(it is in crowdkit's 'test' extra)") from None
    return pedpy


def _check_table(traj) -> None:
    if not isinstance(traj, pd.DataFrame):
        raise InputError("traj must be a canonical trajectory DataFrame, "
                         f"got {type(traj).__name__}")
    if traj.empty:
        raise InputError("trajectory table is empty: nothing to export")
    S.validate_trajectories(traj)


def _select(traj: pd.DataFrame, *, scene) -> pd.DataFrame:
    """The rows of one (dataset, scene), sorted by (agent_id, frame), attrs kept."""
    _check_table(traj)
    pairs = sorted(set(zip(traj[S.DATASET].astype(str), traj[S.SCENE].astype(str))))
    if scene is None:
        if len(pairs) > 1:
            raise InputError(f"table holds {len(pairs)} scenes {pairs}; pick one with scene="
                             " (a scene name, or a (dataset, scene) pair)")
        chosen = pairs[0]
    else:
        if isinstance(scene, tuple):
            hits = [pr for pr in pairs if pr == tuple(map(str, scene))]
        else:
            hits = [pr for pr in pairs if pr[1] == str(scene)]
        if not hits:
            raise InputError(f"scene={scene!r} not in the table; it holds {pairs}")
        if len(hits) > 1:
            raise InputError(f"scene={scene!r} is in several datasets {hits}; pass a "
                             "(dataset, scene) pair")
        chosen = hits[0]
    mask = (traj[S.DATASET].astype(str) == chosen[0]) & (traj[S.SCENE].astype(str) == chosen[1])
    df = traj.loc[mask].sort_values([S.AGENT_ID, S.FRAME], kind="stable").reset_index(drop=True)
    df.attrs = dict(traj.attrs)
    return df


def _pedpy_frames(df: pd.DataFrame, *, frames: str) -> tuple[np.ndarray, float]:
    """PedPy frame numbers (int64, aligned with ``df``) and frame rate (module docstring)."""
    if frames not in FRAMES:
        raise InputError(f"frames must be one of {FRAMES}, got {frames!r}")
    t = df[S.T].to_numpy()
    if frames == "native":
        fps = _positive_attr(df, S.META_FPS)
        k = df[S.FRAME].to_numpy()
        bad = np.abs(k / fps - t) > _GRID_TOL / fps
        if bad.any():
            j = int(np.argmax(bad))
            raise InputError(f"frames='native' needs t = frame / fps; agent "
                             f"{df[S.AGENT_ID].iat[j]} frame {k[j]} has t = {t[j]!r} s "
                             f"at fps = {fps!r}")
        return k.astype(np.int64), fps
    dt = _positive_attr(df, S.META_DT)
    q0 = float(t.min()) / dt
    t0 = 0.0 if abs(q0 - round(q0)) <= _GRID_TOL else float(t.min()) - dt * np.floor(q0)
    q = (t - t0) / dt
    k = np.round(q)
    off = np.abs(q - k) > _GRID_TOL
    if off.any():
        j = int(np.argmax(off))
        raise InputError(f"agent {df[S.AGENT_ID].iat[j]} frame {df[S.FRAME].iat[j]} "
                         f"(t = {t[j]!r} s) is off the dt_s = {dt!r} s sampling grid of the "
                         "scene; export with frames='native'")
    k = k.astype(np.int64)
    ids = df[S.AGENT_ID].to_numpy()
    if (np.diff(k)[ids[1:] == ids[:-1]] <= 0).any():
        raise InputError("two samples of one agent fall on the same dt_s step; "
                         "export with frames='native'")
    return k, 1.0 / dt


def _positive_attr(df: pd.DataFrame, key: str) -> float:
    try:
        v = float(df.attrs[key])
    except (KeyError, TypeError, ValueError):
        raise InputError(f"trajectory table has no numeric attrs[{key!r}]; "
                         "read it with crowdkit.io or crowdkit.sim") from None
    if not np.isfinite(v) or v <= 0:
        raise InputError(f"attrs[{key!r}] must be a positive number, got {v!r}")
    return v


def _walkable_wkt(df: pd.DataFrame, geometry_wkt: str | None) -> tuple[str, tuple]:
    try:
        import shapely
    except ImportError:
        raise CrowdkitError("the JuPedSim geometry needs the shapely package: pip install pedpy "
                            "(which brings shapely) or pip install shapely") from None

    if geometry_wkt is None:
        pts = shapely.multipoints(df[[S.X, S.Y]].to_numpy())
        # 16 chords per quarter circle: the boundary stays within ~2 mm of the 1 m offset.
        poly = shapely.convex_hull(pts).buffer(HULL_BUFFER_M, quad_segs=16)
    else:
        try:
            poly = shapely.from_wkt(geometry_wkt)
        except (shapely.errors.ShapelyError, TypeError) as exc:
            raise InputError(f"geometry_wkt is not valid WKT ({exc})") from None
        if poly.geom_type != "Polygon" or not poly.is_valid or poly.area <= 0:
            raise InputError("geometry_wkt must be one valid POLYGON of non-zero area (PedPy's "
                             f"WalkableArea), got a {poly.geom_type}"
                             + ("" if poly.is_valid else " that is not valid"))
    return shapely.to_wkt(poly, rounding_precision=-1), tuple(float(b) for b in poly.bounds)


def _orientation(df: pd.DataFrame) -> np.ndarray:
    """Unit heading per row: dir_x/dir_y if present, else the velocity; gaps filled per agent."""
    cols = ("dir_x", "dir_y") if {"dir_x", "dir_y"} <= set(df.columns) else (S.VX, S.VY)
    d = df[list(cols)].to_numpy(dtype=np.float64)
    norm = np.hypot(d[:, 0], d[:, 1])
    ok = np.isfinite(norm) & (norm > 0)
    u = np.full_like(d, np.nan)
    u[ok] = d[ok] / norm[ok, None]
    g = pd.DataFrame(u).groupby(df[S.AGENT_ID].to_numpy(), sort=False)
    out = g.ffill().fillna(g.bfill()).to_numpy(copy=True)
    out[np.isnan(out[:, 0])] = (1.0, 0.0)
    return out


def _create_tables(con: sqlite3.Connection) -> None:
    con.execute("CREATE TABLE trajectory_data (frame INTEGER NOT NULL, id INTEGER NOT NULL, "
                "pos_x REAL NOT NULL, pos_y REAL NOT NULL, ori_x REAL NOT NULL, "
                "ori_y REAL NOT NULL)")
    con.execute("CREATE TABLE metadata(key TEXT NOT NULL UNIQUE PRIMARY KEY, "
                "value TEXT NOT NULL)")
    con.execute("CREATE TABLE geometry(hash INTEGER NOT NULL, wkt TEXT NOT NULL)")
    con.execute("CREATE UNIQUE INDEX geometry_hash ON geometry(hash)")
    con.execute("CREATE TABLE frame_data(frame INTEGER NOT NULL, geometry_hash INTEGER NOT NULL)")
    con.execute("CREATE INDEX frame_id_idx ON trajectory_data(frame, id)")
