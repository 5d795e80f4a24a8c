"""Bad input: each case gives a TrajectoryFormatError whose message names the file and the line."""

from __future__ import annotations

import pytest

from crowdkit.errors import InputError, TrajectoryFormatError, UnitError
from crowdkit.io import FORMATS, read_trajectories

from .conftest import DATA, write

N_FRAMES = 6


def _rows(fmt: str) -> tuple[list[str], list[str], str, dict]:
    """(header lines, data lines, newline, read kwargs) of a small valid file: 2 agents x 6."""
    rows = []
    for aid in (1, 2):
        for k in range(N_FRAMES):
            if fmt == "hermes_txt":  # cm, 16 fps: 8 cm per frame = 1.28 m/s
                rows.append(f"{aid} {k + 1} {100 + 8 * k + aid}.5 {50 * aid}.25 175.0")
            elif fmt == "sgan_txt":  # m, 10 frames = 0.4 s: 0.5 m per step = 1.25 m/s
                rows.append(f"{10 * k}\t{aid}.0\t{0.5 * k + aid}\t{aid * 2.0}")
            elif fmt == "eth_obsmat":  # step 6 -> 15 fps, 0.4 s
                rows.append(f"  {780 + 6 * k:.7e}  {aid:.7e}  {0.5 * k:.7e}  0.0000000e+00"
                            f"  {aid * 2.0:.7e}  1.2500000e+00  0.0000000e+00  0.0000000e+00")
            elif fmt == "petrack_txt":  # m, 25 fps: 5 cm per frame = 1.25 m/s
                rows.append(f"{aid}\t{k}\t{0.05 * k:.4f}\t{aid * 1.0:.4f}\t1.76")
    header = ["# framerate: 25 fps", "# id frame x/m y/m z/m"] if fmt == "petrack_txt" else []
    newline = "\r\n" if fmt in ("hermes_txt", "eth_obsmat") else "\n"
    return header, rows, newline, {}


TABLE_FORMATS = ["hermes_txt", "sgan_txt", "eth_obsmat", "petrack_txt"]
X_FIELD = {"hermes_txt": 2, "sgan_txt": 2, "eth_obsmat": 2, "petrack_txt": 2}


def _write(tmp_path, fmt, header, rows, newline, *, final_newline=True):
    text = "\n".join(header + rows) + ("\n" if final_newline else "")
    return write(tmp_path, f"bad_{fmt}.txt", text, newline=newline)


def _expect(path, fmt, line, match, **kw):
    with pytest.raises(TrajectoryFormatError, match=match) as info:
        read_trajectories(path, format=fmt, **kw)
    err = info.value
    assert err.path == str(path)
    assert err.line == line
    assert f"{path}:{line}:" in str(err)
    return err


@pytest.mark.parametrize("fmt", TABLE_FORMATS)
def test_valid_fixture_reads(tmp_path, fmt):
    header, rows, nl, kw = _rows(fmt)
    df = read_trajectories(_write(tmp_path, fmt, header, rows, nl), format=fmt, **kw)
    assert len(df) == 2 * N_FRAMES


@pytest.mark.parametrize("fmt", TABLE_FORMATS + ["ucy_vsp"])
def test_empty_file(tmp_path, fmt):
    path = write(tmp_path, "empty.txt", "")
    _expect(path, fmt, 1, "empty file")


@pytest.mark.parametrize("fmt", TABLE_FORMATS)
def test_truncated_last_line(tmp_path, fmt):
    header, rows, nl, kw = _rows(fmt)
    rows[-1] = " ".join(rows[-1].split()[:3])
    path = _write(tmp_path, fmt, header, rows, nl, final_newline=False)
    _expect(path, fmt, len(header) + len(rows), "truncated last line", **kw)


@pytest.mark.parametrize("fmt", TABLE_FORMATS)
def test_non_numeric_field(tmp_path, fmt):
    header, rows, nl, kw = _rows(fmt)
    f = rows[2].split()
    f[X_FIELD[fmt]] = "12.3x"
    rows[2] = " ".join(f)
    path = _write(tmp_path, fmt, header, rows, nl)
    _expect(path, fmt, len(header) + 3, "non-numeric field 3: '12.3x'", **kw)


@pytest.mark.parametrize("fmt", TABLE_FORMATS)
def test_nan_coordinate(tmp_path, fmt):
    header, rows, nl, kw = _rows(fmt)
    f = rows[3].split()
    f[X_FIELD[fmt]] = "NaN"
    rows[3] = " ".join(f)
    path = _write(tmp_path, fmt, header, rows, nl)
    _expect(path, fmt, len(header) + 4, "NaN", **kw)


@pytest.mark.parametrize("fmt", TABLE_FORMATS)
def test_duplicate_frame_id(tmp_path, fmt):
    header, rows, nl, kw = _rows(fmt)
    rows.append(rows[1])  # the same (frame, id) again, at the end of the file
    path = _write(tmp_path, fmt, header, rows, nl)
    err = _expect(path, fmt, len(header) + len(rows), "duplicate \\(frame, id\\)", **kw)
    assert f"also on line {len(header) + 2}" in str(err)


@pytest.mark.parametrize("fmt", TABLE_FORMATS)
@pytest.mark.parametrize("change", ["extra", "missing"])
def test_wrong_column_count(tmp_path, fmt, change):
    header, rows, nl, kw = _rows(fmt)
    f = rows[4].split()
    rows[4] = " ".join(f + ["7.0"] if change == "extra" else f[:-1])
    path = _write(tmp_path, fmt, header, rows, nl)
    _expect(path, fmt, len(header) + 5, "wrong column count", **kw)


@pytest.mark.parametrize("fmt", TABLE_FORMATS)
def test_wrong_count_on_first_line(tmp_path, fmt):
    header, rows, nl, kw = _rows(fmt)
    rows[0] = rows[0] + " 9.0"
    if fmt == "petrack_txt":  # 4 or 5 columns are both valid PeTrack widths: use 6
        rows[0] = rows[0] + " 9.0"
    path = _write(tmp_path, fmt, header, rows, nl)
    _expect(path, fmt, len(header) + 1, "wrong column count", **kw)


@pytest.mark.parametrize("frame", ["6.5", "99999999999999999999"])
def test_non_integer_frame(tmp_path, frame):
    header, rows, nl, kw = _rows("hermes_txt")
    f = rows[5].split()
    f[1] = frame
    rows[5] = " ".join(f)
    path = _write(tmp_path, "hermes_txt", header, rows, nl)
    _expect(path, "hermes_txt", 6, "frame must be an integer")


@pytest.mark.parametrize("fmt", list(FORMATS))
def test_missing_file(tmp_path, fmt):
    path = tmp_path / "nope" / "missing.txt"
    with pytest.raises(TrajectoryFormatError, match="not found") as info:
        read_trajectories(path, format=fmt)
    assert str(path) in str(info.value)


def test_unknown_format():
    with pytest.raises(InputError) as info:  # the library names its argument, not a config key
        read_trajectories(DATA / "eth" / "seq_eth" / "obsmat.txt", format="obsmat")
    assert info.value.argument == "format"
    for name in FORMATS:
        assert name in str(info.value)


def test_cm_file_read_as_metres_is_a_unit_error():
    path = DATA / "hermes" / "corridor_unidirectional" / "uo-050-180-180.txt"
    with pytest.raises(UnitError, match="probably in 'cm'") as info:
        read_trajectories(path, format="hermes_txt", unit="m")
    assert str(path) in str(info.value)
    assert "unit='cm'" in str(info.value)


def test_wrong_fps_is_a_unit_error_naming_the_rate():
    path = DATA / "eth_ucy_sgan" / "all_data" / "biwi_hotel.txt"
    with pytest.raises(UnitError, match="frame rate is probably lower than fps=250 "
                                        "\\(fps=25 ") as info:
        read_trajectories(path, format="sgan_txt", fps=250)
    assert str(path) in str(info.value)


def test_metre_file_read_as_mm_is_a_unit_error():
    path = DATA / "eth_ucy_sgan" / "all_data" / "crowds_zara01.txt"
    with pytest.raises(UnitError, match="far below walking speed.*probably in 'm'"):
        read_trajectories(path, format="sgan_txt", unit="mm")


# --------------------------------------------------------------------------- vsp

VSP_OK = [
    "2 - the number of splines",
    "3 - Num of control points",
    "100.000000 -20.000000 0 90.0 - (2D point, m_id)",
    "80.000000 -20.000000 25 90.0 - (2D point, m_id)",
    "60.000000 -21.000000 50 90.0 - (2D point, m_id)",
    "2 - Num of control points",
    "-100.000000 20.000000 5 270.0 - (2D point, m_id)",
    "-60.000000 20.000000 55 270.0 - (2D point, m_id)",
]


def _vsp(tmp_path, lines, *, final_newline=True):
    return write(tmp_path, "annotation.vsp", "\n".join(lines) + ("\n" if final_newline else ""),
                 newline="\r\n")


def test_vsp_fixture_reads(tmp_path):
    h = [[0.02, 0.0, 7.5], [0.0, 0.02, 7.0], [0.0, 0.0, 1.0]]
    df = read_trajectories(_vsp(tmp_path, VSP_OK), format="ucy_vsp", homography=h)
    # spline 1: frames 0..50 -> samples 0,10,...,50; spline 2: 5..55 -> 10,...,50
    assert df.groupby("agent_id")["frame"].apply(list).to_dict() == {
        1: [0, 10, 20, 30, 40, 50], 2: [10, 20, 30, 40, 50]}
    # spline 1 at frame 10: x_px = 100 - 20 * 10/25 = 92 -> 0.02 * 92 + 7.5 = 9.34 m
    row = df[(df.agent_id == 1) & (df.frame == 10)].iloc[0]
    assert row.x == pytest.approx(9.34) and row.y == pytest.approx(0.02 * -20 + 7.0)


@pytest.mark.parametrize("case,line,match", [
    ("truncated", 8, "truncated"),
    ("non_numeric", 4, "non-numeric"),
    ("nan", 4, "NaN"),
    ("duplicate", 4, "duplicate \\(frame, id\\)"),
    ("wrong_count", 7, "wrong column count"),
    ("truncated_last_line", 8, "truncated last line"),
])
def test_vsp_bad_input(tmp_path, case, line, match):
    lines = list(VSP_OK)
    if case == "truncated":
        lines[5] = "3 - Num of control points"  # announces 3, file holds 2
    elif case == "non_numeric":
        lines[3] = "80.0 -20.0 2x5 90.0 - (2D point, m_id)"
    elif case == "nan":
        lines[3] = "nan -20.0 25 90.0 - (2D point, m_id)"
    elif case == "duplicate":
        lines[3] = "80.0 -20.0 0 90.0 - (2D point, m_id)"
    elif case == "wrong_count":
        lines[6] = "-100.0 20.0 5 - (2D point, m_id)"
    elif case == "truncated_last_line":
        lines[7] = "-60.000000 20.0"
    path = _vsp(tmp_path, lines, final_newline=case != "truncated_last_line")
    _expect(path, "ucy_vsp", line, match, homography=[[1, 0, 0], [0, 1, 0], [0, 0, 1]],
            check_units=False)


def test_vsp_arxiepiskopi_refused():
    path = DATA / "ucy" / "arxiepiskopi" / "annotation.vsp"
    with pytest.raises(TrajectoryFormatError, match="arxiepiskopi") as info:
        read_trajectories(path, format="ucy_vsp")
    assert str(path) in str(info.value)
    assert "homography=" in str(info.value)


def test_vsp_unit_argument_refused():
    with pytest.raises(Exception, match="centred pixels"):
        read_trajectories(DATA / "ucy" / "zara01" / "annotation.vsp", format="ucy_vsp",
                          unit="m")
