"""Plausibility at ingest, row by row: a glitched row is an error naming its line and value, or
dropped (logged); negative frames are shifted (logged); every reader applies the same rules."""

from __future__ import annotations

import logging

import numpy as np
import pytest

from crowdkit import schema as S
from crowdkit.errors import InputError, TrajectoryFormatError
from crowdkit.io import read_trajectories
from crowdkit.io.plausibility import MAX_ABS_COORDINATE_M, MAX_STEP_SPEED_MPS, implausible_rows

from .conftest import DATA

HERMES = DATA / "hermes" / "corridor_unidirectional" / "uo-050-180-180.txt"  # cm, CRLF


def _edit(tmp_path, line: int, field: int, value: str, src=HERMES, name="run.txt"):
    """A copy of ``src`` with field ``field`` (0-based) of file line ``line`` set to ``value``."""
    lines = src.read_bytes().split(b"\n")
    fields = lines[line - 1].split()
    fields[field] = value.encode()
    lines[line - 1] = b" ".join(fields) + (b"\r" if lines[line - 1].endswith(b"\r") else b"")
    out = tmp_path / name
    out.write_bytes(b"\n".join(lines))
    return out


@pytest.mark.parametrize("value, why", [("1e8", "lies beyond"), ("1e300", "lies beyond"),
                                        ("5000", "m/s from its sample on line")])
def test_one_glitched_row_is_an_error_naming_its_line_and_value(tmp_path, value, why):
    path = _edit(tmp_path, 2000, 2, value)  # x of one row, in cm
    with pytest.raises(TrajectoryFormatError, match=f"{path}:2000: implausible row") as exc:
        read_trajectories(path, format="hermes_txt")
    assert why in str(exc.value) and "outliers=drop" in str(exc.value)


def test_drop_removes_exactly_the_glitched_row_and_logs_it(tmp_path, caplog):
    clean = read_trajectories(HERMES, format="hermes_txt")
    path = _edit(tmp_path, 2000, 2, "1e8")
    with caplog.at_level(logging.WARNING, logger="crowdkit.io"):
        dropped = read_trajectories(path, format="hermes_txt", outliers="drop")
    assert f"{path}: dropped 1 implausible rows" in caplog.text and "line 2000" in caplog.text
    assert dropped.attrs["rows_dropped"] == 1 and len(dropped) == len(clean) - 1
    gone = clean.merge(dropped[[S.AGENT_ID, S.FRAME]], how="left", indicator=True)
    gone = gone[gone["_merge"] == "left_only"]
    assert len(gone) == 1
    raw = HERMES.read_bytes().split(b"\n")[1999].split()
    assert (gone[S.AGENT_ID].item(), gone[S.FRAME].item()) == (int(raw[0]), int(raw[1]))


def test_a_tracks_first_sample_is_the_outlier_not_its_second():
    agent = np.array([1, 1, 1, 1])
    frame = np.array([0, 1, 2, 3])
    x = np.array([500.0, 0.0, 0.1, 0.2])
    y = np.zeros(4)
    assert implausible_rows(agent, frame, x, y, fps=10.0).tolist() == [True, False, False, False]


def test_a_jump_drops_the_rest_of_the_track_and_gaps_count_at_their_duration():
    agent = np.array([1, 1, 1, 1, 1, 2, 2])
    frame = np.array([0, 1, 2, 3, 4, 0, 100])  # agent 2: 10 s gap, 50 m: 5 m/s
    x = np.array([0.0, 0.1, 50.0, 50.1, 50.2, 0.0, 50.0])
    bad = implausible_rows(agent, frame, x, np.zeros(7), fps=10.0)
    assert bad.tolist() == [False, False, True, True, True, False, False]


def test_file_velocities_and_limits_count_per_row():
    agent, frame, y = np.array([1, 1]), np.array([0, 1]), np.zeros(2)
    x = np.array([0.0, MAX_STEP_SPEED_MPS / 10 * 0.99])
    assert not implausible_rows(agent, frame, x, y, fps=10.0).any()
    vx = np.array([np.nan, MAX_STEP_SPEED_MPS * 1.01])
    assert implausible_rows(agent, frame, x, y, fps=10.0, vx=vx, vy=np.zeros(2)).tolist() == \
        [False, True]
    assert implausible_rows(np.array([1]), np.array([0]), np.array([MAX_ABS_COORDINATE_M * 2]),
                            np.zeros(1), fps=10.0).tolist() == [True]


def test_negative_frames_are_shifted_to_start_at_zero_with_a_note(tmp_path, caplog):
    lines = HERMES.read_bytes().split(b"\r\n")
    shifted = []
    for ln in lines:
        f = ln.split()
        if f:
            f[1] = str(int(f[1]) - 1000).encode()
        shifted.append(b" ".join(f))
    path = tmp_path / "neg.txt"
    path.write_bytes(b"\r\n".join(shifted))
    with caplog.at_level(logging.WARNING, logger="crowdkit.io"):
        df = read_trajectories(path, format="hermes_txt")
    clean = read_trajectories(HERMES, format="hermes_txt")
    assert "frame numbers start at" in caplog.text and df[S.FRAME].min() == 0
    assert df.attrs["frame_shift"] == 1000 - clean[S.FRAME].min()
    np.testing.assert_array_equal(df[S.FRAME] - df[S.FRAME].min(),
                                  clean[S.FRAME] - clean[S.FRAME].min())


CASES = {  # format: (a shipped file, a data line, the x field)
    "sgan_txt": (DATA / "eth_ucy_sgan" / "all_data" / "biwi_hotel.txt", 500, 2),
    "eth_obsmat": (DATA / "eth" / "seq_hotel" / "obsmat.txt", 500, 2),
    "petrack_txt": (DATA / "hermes" / "juelich_25fps" / "040_c_56_h-.txt", 500, 2),
}


@pytest.mark.parametrize("fmt", sorted(CASES))
def test_every_columnar_reader_refuses_a_glitched_row(tmp_path, fmt):
    src, line, field = CASES[fmt]
    path = _edit(tmp_path, line, field, "1e7", src=src, name=src.name)
    with pytest.raises(TrajectoryFormatError, match=f"{path}:{line}: implausible row"):
        read_trajectories(path, format=fmt)


def test_vsp_reader_refuses_a_glitched_control_point(tmp_path):
    src = DATA / "ucy" / "zara01" / "annotation.vsp"
    (tmp_path / "zara01").mkdir()
    (tmp_path / "students03").mkdir()
    (tmp_path / "students03" / "H.txt").write_bytes(
        (DATA / "ucy" / "students03" / "H.txt").read_bytes())
    lines = src.read_bytes().split(b"\n")
    k = next(i for i, ln in enumerate(lines) if i > 100 and len(ln.split(b" - ")[0].split()) == 4)
    f = lines[k].split(b" - ")
    lines[k] = b"1e9 " + b" ".join(f[0].split()[1:]) + b" - " + f[1]
    path = tmp_path / "zara01" / "annotation.vsp"
    path.write_bytes(b"\n".join(lines))
    with pytest.raises(TrajectoryFormatError, match="implausible row"):
        read_trajectories(path, format="ucy_vsp")


def test_unknown_outlier_policy_names_the_argument():
    with pytest.raises(InputError, match="outliers='sometimes'") as exc:
        read_trajectories(HERMES, format="hermes_txt", outliers="sometimes")
    assert exc.value.argument == "outliers"
