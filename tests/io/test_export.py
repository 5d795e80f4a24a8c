"""Export to PedPy and to JuPedSim SQLite, checked with pedpy itself (a test-only dependency)."""

from __future__ import annotations

import sqlite3
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pedpy
import pytest
import shapely

import crowdkit.sim
from crowdkit import schema as S
from crowdkit.errors import CrowdkitError, InputError
from crowdkit.io import read_trajectories
from crowdkit.io.export import individual_speed, to_pedpy, write_jupedsim_sqlite
from crowdkit.sim import load_scenario

from .conftest import DATA

SCENARIOS = Path(crowdkit.sim.__file__).resolve().parent / "scenarios"
EXCLUDE = pedpy.SpeedCalculation.BORDER_EXCLUDE


@pytest.fixture(scope="module")
def hermes() -> pd.DataFrame:
    return read_trajectories(DATA / "hermes/corridor_unidirectional/uo-050-180-180.txt",
                             format="hermes_txt")


@pytest.fixture(scope="module")
def simulated() -> pd.DataFrame:
    return load_scenario(SCENARIOS / "Corridor-SocialForces.xml").run(n_steps=80).trajectories


def table(frames, ids, xs, ys, *, fps, step=1, scene="s", dataset="d") -> pd.DataFrame:
    """A small canonical table; t = frame / fps, dt_s = step / fps."""
    n = len(frames)
    df = pd.DataFrame({
        S.DATASET: pd.array([dataset] * n, dtype="string"),
        S.SCENE: pd.array([scene] * n, dtype="string"),
        S.FRAME: np.asarray(frames, dtype=np.int64),
        S.T: np.asarray(frames, dtype=np.float64) / fps,
        S.AGENT_ID: np.asarray(ids, dtype=np.int64),
        S.X: np.asarray(xs, dtype=np.float64), S.Y: np.asarray(ys, dtype=np.float64),
        S.VX: np.full(n, np.nan), S.VY: np.full(n, np.nan),
    })
    df.attrs = {S.META_FPS: float(fps), S.META_DT: step / fps}
    return df


def pedpy_speed(td, frame_step: int) -> pd.DataFrame:
    out = pedpy.compute_individual_speed(traj_data=td, frame_step=frame_step,
                                         compute_velocity=True, speed_calculation=EXCLUDE)
    return out.sort_values(["id", "frame"]).reset_index(drop=True)


def assert_same_speeds(ours: pd.DataFrame, theirs: pd.DataFrame, *, frame_rate: float,
                       t0: float = 0.0) -> None:
    """Same rows (id, PedPy time = t - t0) and the same speed and velocity within 1e-9."""
    assert len(ours) == len(theirs) > 0
    assert np.array_equal(ours[S.AGENT_ID].to_numpy(), theirs["id"].to_numpy())
    assert np.abs(theirs["frame"].to_numpy() / frame_rate - (ours[S.T].to_numpy() - t0)).max() \
        <= 1e-9
    assert np.abs(ours["speed"].to_numpy() - theirs["speed"].to_numpy()).max() <= 1e-9
    assert np.abs(ours[S.VX].to_numpy() - theirs["v_x"].to_numpy()).max() <= 1e-9
    assert np.abs(ours[S.VY].to_numpy() - theirs["v_y"].to_numpy()).max() <= 1e-9


# --- PedPy's TrajectoryData -------------------------------------------------------------------

@pytest.mark.parametrize("which,frame_step", [("hermes", 5), ("hermes", 1), ("simulated", 3)])
def test_pedpy_speeds_equal_ours(request, which, frame_step):
    traj = request.getfixturevalue(which)
    td = to_pedpy(traj)
    assert td.frame_rate == 1.0 / traj.attrs[S.META_DT]
    assert len(td.data) == len(traj)
    # t lies on multiples of dt_s here, so PedPy's time frame / frame_rate is crowdkit's t.
    ref = traj.sort_values([S.AGENT_ID, S.FRAME])
    assert np.abs(td.data["frame"] / td.frame_rate - ref[S.T].to_numpy()).max() <= 1e-9
    assert np.array_equal(td.data["x"], ref[S.X]) and np.array_equal(td.data["y"], ref[S.Y])
    assert_same_speeds(individual_speed(traj, frame_step=frame_step),
                       pedpy_speed(td, frame_step), frame_rate=td.frame_rate)


def test_native_frames_keep_the_counter():
    """seq_eth: counter step 6 at 15 fps, some tracks on frames 3 mod 6: off the 0.4 s grid."""
    traj = read_trajectories(DATA / "eth/seq_eth/obsmat.txt", format="eth_obsmat")
    with pytest.raises(InputError, match="off the dt_s = 0.4 s sampling grid.*native"):
        to_pedpy(traj)
    td = to_pedpy(traj, frames="native")
    assert td.frame_rate == 15.0
    ref = traj.sort_values([S.AGENT_ID, S.FRAME])
    assert np.array_equal(td.data["frame"], ref[S.FRAME])
    ours = individual_speed(traj, frame_step=2)
    assert len(ours) == sum(max(0, len(g) - 4) for _, g in ref.groupby(S.AGENT_ID))
    assert_same_speeds(ours, pedpy_speed(td, 2), frame_rate=15.0)


def test_grid_phase_of_a_recording():
    """seq_hotel: counter step 10 at 25 fps from frame 1, so PedPy's time is t - 0.04 s."""
    traj = read_trajectories(DATA / "eth/seq_hotel/obsmat.txt", format="eth_obsmat")
    td = to_pedpy(traj)
    assert td.frame_rate == 2.5 and td.data["frame"].min() == 0
    assert_same_speeds(individual_speed(traj, frame_step=1), pedpy_speed(td, 1),
                       frame_rate=2.5, t0=0.04)


def test_samples_frames_renumber_by_dt():
    # Counter step 10 at 25 fps, starting at frame 3: t = 0.12, 0.52, 0.92 (grid phase 0.12 s).
    shifted = table([3, 13, 23], [1, 1, 1], [0, 1, 3], [0, 0, 0], fps=25, step=10)
    td = to_pedpy(shifted)
    assert td.frame_rate == 2.5
    assert td.data["frame"].tolist() == [0, 1, 2]
    # Aligned grid (t = 0.4, 0.8, 1.6): PedPy frame = t / dt_s, a gap stays a gap.
    aligned = table([10, 20, 40], [1, 1, 1], [0, 1, 3], [0, 0, 0], fps=25, step=10)
    assert to_pedpy(aligned).data["frame"].tolist() == [1, 2, 4]
    # PedPy's window spans the gap (frames 1..4, 1.2 s), and so does ours.
    sp = pedpy_speed(to_pedpy(aligned), 1)
    assert sp["frame"].tolist() == [2] and sp["speed"].iloc[0] == pytest.approx(3 / 1.2)
    assert individual_speed(aligned, frame_step=1)["speed"].tolist() == \
        pytest.approx([3 / 1.2], abs=1e-12)


def test_individual_speed_by_hand():
    # Agent 1: x = 0, 1, 3, 6 at t = 0..3 s; agent 2: y = 0, 2, 8 at t = 0, 1, 3 s (a gap).
    df = table([0, 1, 2, 3, 0, 1, 3], [1, 1, 1, 1, 2, 2, 2], [0, 1, 3, 6, 5, 5, 5],
               [0, 0, 0, 0, 0, 2, 8], fps=1)
    v = individual_speed(df.iloc[::-1], frame_step=1)  # row order must not matter
    assert v[S.AGENT_ID].tolist() == [1, 1, 2] and v[S.FRAME].tolist() == [1, 2, 1]
    np.testing.assert_allclose(v["speed"], [3 / 2, 5 / 2, 8 / 3], rtol=0, atol=1e-15)
    np.testing.assert_allclose(v[S.VX], [1.5, 2.5, 0.0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(v[S.VY], [0.0, 0.0, 8 / 3], rtol=0, atol=1e-15)
    assert len(individual_speed(df, frame_step=2)) == 0  # no sample has 2 on both sides
    five = table(range(5), [1] * 5, [0, 1, 2, 4, 8], [0] * 5, fps=1)
    assert individual_speed(five, frame_step=2)["speed"].tolist() == [2.0]


# --- JuPedSim SQLite --------------------------------------------------------------------------

@pytest.mark.parametrize("which", ["hermes", "simulated"])
def test_sqlite_loads_in_pedpy_with_same_data_and_speeds(request, tmp_path, which):
    traj = request.getfixturevalue(which)
    path = write_jupedsim_sqlite(traj, tmp_path / "run.sqlite")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.sqlite"]  # no temp file left
    td = pedpy.load_trajectory_from_jupedsim_sqlite(trajectory_file=path)
    direct = to_pedpy(traj)
    assert td.frame_rate == direct.frame_rate
    got = td.data.sort_values(["id", "frame"]).reset_index(drop=True)
    assert np.array_equal(got["id"], direct.data["id"])
    assert np.array_equal(got["frame"], direct.data["frame"])
    assert np.abs(got["x"] - direct.data["x"]).max() <= 1e-9
    assert np.abs(got["y"] - direct.data["y"]).max() <= 1e-9
    assert_same_speeds(individual_speed(traj, frame_step=4), pedpy_speed(td, 4),
                       frame_rate=td.frame_rate)
    # Default walkable area: convex hull of the positions buffered by 1 m, covering them all.
    area = pedpy.load_walkable_area_from_jupedsim_sqlite(trajectory_file=path)
    pts = shapely.multipoints(traj[[S.X, S.Y]].to_numpy())
    assert area.polygon.covers(pts)
    # GEOS draws the round corners as chords (16 per quarter circle): a few mm inside 1 m.
    gap = shapely.distance(area.polygon.exterior, pts)
    assert 1.0 - 5e-3 < gap <= 1.0 + 1e-12
    with sqlite3.connect(path) as con:
        meta = dict(con.execute("SELECT key, value FROM metadata"))
    assert meta["version"] == "2"
    assert [float(meta[k]) for k in ("xmin", "ymin", "xmax", "ymax")] == \
        pytest.approx(area.bounds, abs=1e-12)


def test_sqlite_geometry_and_orientation(tmp_path, simulated):
    corridor = "POLYGON ((-20 -3, 20 -3, 20 3, -20 3, -20 -3))"
    path = write_jupedsim_sqlite(simulated, tmp_path / "c.sqlite", geometry_wkt=corridor)
    area = pedpy.load_walkable_area_from_jupedsim_sqlite(trajectory_file=path)
    assert area.polygon.equals(shapely.from_wkt(corridor))
    with sqlite3.connect(path) as con:
        ori = pd.read_sql_query("SELECT frame, id, ori_x, ori_y FROM trajectory_data", con)
    ori = ori.sort_values(["id", "frame"]).reset_index(drop=True)
    ref = simulated.sort_values([S.AGENT_ID, S.FRAME]).reset_index(drop=True)
    d = ref[["dir_x", "dir_y"]].to_numpy()
    np.testing.assert_allclose(ori[["ori_x", "ori_y"]], d / np.hypot(*d.T)[:, None], atol=1e-12)


def test_orientation_without_direction_columns(tmp_path):
    # Agent 1 still, then moving +y; agent 2 never moves.
    df = table([0, 1, 2, 0, 1], [1, 1, 1, 2, 2], [0, 0, 0, 4, 4], [0, 0, 1, 0, 0], fps=1)
    df = S.backward_velocities(df)
    path = write_jupedsim_sqlite(df, tmp_path / "o.sqlite")
    with sqlite3.connect(path) as con:
        rows = con.execute("SELECT id, frame, ori_x, ori_y FROM trajectory_data "
                           "ORDER BY id, frame").fetchall()
    assert rows == [(1, 0, 0.0, 1.0), (1, 1, 0.0, 1.0), (1, 2, 0.0, 1.0),
                    (2, 0, 1.0, 0.0), (2, 1, 1.0, 0.0)]


def test_overwrite_is_refused_unless_asked(tmp_path, hermes):
    path = tmp_path / "x.sqlite"
    path.write_bytes(b"keep me")
    with pytest.raises(InputError, match="exists.*overwrite=True"):
        write_jupedsim_sqlite(hermes, path)
    assert path.read_bytes() == b"keep me"
    write_jupedsim_sqlite(hermes, path, overwrite=True)
    assert pedpy.load_trajectory_from_jupedsim_sqlite(trajectory_file=path).frame_rate == 16.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.sqlite"]


# --- bad input --------------------------------------------------------------------------------

def test_scene_selection(hermes, tmp_path):
    other = hermes.copy()
    other[S.SCENE] = pd.array(["copy"] * len(other), dtype="string")
    other[S.X] = other[S.X] + 100.0
    both = pd.concat([hermes, other], ignore_index=True)
    both.attrs = dict(hermes.attrs)
    with pytest.raises(InputError, match="2 scenes.*scene="):
        to_pedpy(both)
    with pytest.raises(InputError, match="2 scenes"):
        write_jupedsim_sqlite(both, tmp_path / "b.sqlite")
    assert not (tmp_path / "b.sqlite").exists()
    td = to_pedpy(both, scene="copy")
    assert len(td.data) == len(hermes) and td.data["x"].min() > 90
    assert len(to_pedpy(both, scene=("hermes", "uo-050-180-180")).data) == len(hermes)
    with pytest.raises(InputError, match="not in the table"):
        to_pedpy(both, scene="nope")
    # individual_speed handles every scene at once.
    v = individual_speed(both, frame_step=2)
    assert len(v) == 2 * len(individual_speed(hermes, frame_step=2))


def test_bad_tables_and_arguments(hermes, tmp_path):
    with pytest.raises(InputError, match="empty"):
        to_pedpy(hermes.iloc[:0])
    with pytest.raises(InputError, match="empty"):
        write_jupedsim_sqlite(hermes.iloc[:0], tmp_path / "e.sqlite")
    nan = hermes.copy()
    nan.loc[5, S.X] = np.nan
    with pytest.raises(InputError, match="NaN"):
        to_pedpy(nan)
    with pytest.raises(InputError, match="NaN"):
        individual_speed(nan, frame_step=1)
    with pytest.raises(InputError, match="lacks columns"):
        to_pedpy(hermes.drop(columns=[S.T]))
    no_dt = hermes.copy()
    no_dt.attrs = {}
    with pytest.raises(InputError, match="dt_s"):
        to_pedpy(no_dt)
    with pytest.raises(InputError, match="frames must be one of"):
        to_pedpy(hermes, frames="video")
    for bad in (0, -1, 1.5, True):
        with pytest.raises(InputError, match="frame_step"):
            individual_speed(hermes, frame_step=bad)
    with pytest.raises(InputError, match="not valid WKT"):
        write_jupedsim_sqlite(hermes, tmp_path / "g.sqlite", geometry_wkt="POLYGON ((0 0, 1")
    with pytest.raises(InputError, match="one valid POLYGON.*LineString"):
        write_jupedsim_sqlite(hermes, tmp_path / "g.sqlite", geometry_wkt="LINESTRING (0 0, 1 1)")
    with pytest.raises(InputError, match="does not exist"):
        write_jupedsim_sqlite(hermes, tmp_path / "missing" / "g.sqlite")
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_missing_pedpy_is_a_clear_error(hermes, monkeypatch):
    monkeypatch.setitem(sys.modules, "pedpy", None)  # makes `import pedpy` raise ImportError
    with pytest.raises(CrowdkitError, match="pip install pedpy"):
        to_pedpy(hermes)
