"""Property-based fuzzing of every reader (hypothesis): arbitrary bytes, and arbitrary mutations
of small real files, give a valid table or the project's input error naming the file, never
another exception. A returned table passes the reader's own plausibility checks again, so no
later stage meets a value the reader would refuse. The example budget is fixed and the runs
derandomised, so CI is fast and repeatable."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from crowdkit import schema as S
from crowdkit.errors import InputError, ScenarioError, TrajectoryFormatError
from crowdkit.io import read_trajectories
from crowdkit.io.plausibility import implausible_rows
from crowdkit.sim import load_scenario

from .conftest import DATA

BUDGET = settings(max_examples=40, deadline=None, derandomize=True, database=None,
                  suppress_health_check=[HealthCheck.too_slow])
INPUT_ERRORS = (TrajectoryFormatError, InputError)  # UnitError is a TrajectoryFormatError

NUMBERS = [b"1e300", b"-1e300", b"nan", b"inf", b"-0", b"1e-300", b"99999999999999999999", b"-5",
           b"0", b"2.5", b"1e9", b"-1", b"123456789012345", b"", b"x", b"\x00", b"\xff\xfe"]


def _head(path: Path, n: int) -> bytes:
    return b"".join(path.read_bytes().splitlines(keepends=True)[:n])


def _vsp_seed() -> bytes:
    """The first three splines of zara01's vsp, with the spline count rewritten."""
    lines = (DATA / "ucy" / "zara01" / "annotation.vsp").read_bytes().splitlines(keepends=True)
    out, pos = [b"3 - the number of splines\r\n"], 1
    for _ in range(3):
        k = int(lines[pos].split()[0])
        out += lines[pos:pos + k + 1]
        pos += k + 1
    return b"".join(out)


SEEDS = {  # format: (file name, seed bytes, read options)
    "hermes_txt": ("run.txt", _head(DATA / "hermes/corridor_unidirectional/uo-050-180-180.txt", 80),
                   {}),
    "eth_obsmat": ("obsmat.txt", _head(DATA / "eth/seq_eth/obsmat.txt", 80), {}),
    "sgan_txt": ("crowds_zara01.txt", _head(DATA / "eth_ucy_sgan/all_data/crowds_zara01.txt", 80),
                 {}),
    "petrack_txt": ("juelich.txt", _head(DATA / "hermes/juelich_25fps/040_c_56_h-.txt", 120), {}),
    "ucy_vsp": ("annotation.vsp", _vsp_seed(), {}),
}


@st.composite
def mutations(draw, seed: bytes) -> bytes:
    """``seed`` after a few edits: bytes replaced, inserted, deleted, lines duplicated or
    dropped, numeric tokens swapped for extreme ones, the end cut off."""
    data = bytearray(seed)
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["byte", "insert", "delete", "line", "token", "cut"]))
        i = draw(st.integers(0, max(len(data) - 1, 0)))
        if op == "byte" and data:
            data[i] = draw(st.integers(0, 255))
        elif op == "insert":
            data[i:i] = draw(st.binary(min_size=1, max_size=8))
        elif op == "delete":
            del data[i:i + draw(st.integers(1, 40))]
        elif op == "line":
            lines = bytes(data).splitlines(keepends=True) or [b""]
            j = draw(st.integers(0, len(lines) - 1))
            lines.insert(j, lines[j]) if draw(st.booleans()) else lines.pop(j)
            data = bytearray(b"".join(lines))
        elif op == "token":
            tokens = bytes(data).split(b" ")
            j = draw(st.integers(0, len(tokens) - 1))
            tokens[j] = draw(st.sampled_from(NUMBERS))
            data = bytearray(b" ".join(tokens))
        else:
            del data[i:]
    return bytes(data)


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """A scratch folder laid out as the readers expect (UCY's H.txt in ../students03)."""
    root = tmp_path_factory.mktemp("fuzz")
    (root / "students03").mkdir()
    (root / "students03" / "H.txt").write_bytes((DATA / "ucy/students03/H.txt").read_bytes())
    (root / "scene").mkdir()
    return root / "scene"


def _read_or_refuse(folder: Path, fmt: str, data: bytes) -> None:
    name, _, options = SEEDS[fmt]
    path = folder / name
    path.write_bytes(data)
    try:
        df = read_trajectories(path, format=fmt, **options)
    except INPUT_ERRORS as exc:
        assert str(path) in str(exc)
        return
    S.validate_trajectories(df)
    assert len(df) and (df[S.FRAME] >= 0).all() and np.isfinite(df[S.T]).all()
    a, f = df[S.AGENT_ID].to_numpy(), df[S.FRAME].to_numpy()
    assert not implausible_rows(a, f, df[S.X].to_numpy(), df[S.Y].to_numpy(),
                                fps=df.attrs[S.META_FPS]).any()


def test_every_seed_reads(folder):
    for fmt, (_, seed, _) in SEEDS.items():
        _read_or_refuse(folder, fmt, seed)
        assert len(read_trajectories(folder / SEEDS[fmt][0], format=fmt))


@pytest.mark.parametrize("fmt", sorted(SEEDS))
@BUDGET
@given(data=st.binary(max_size=600))
def test_arbitrary_bytes_give_a_table_or_an_input_error(folder, fmt, data):
    _read_or_refuse(folder, fmt, data)


@pytest.mark.parametrize("fmt", sorted(SEEDS))
@BUDGET
@given(data=st.data())
def test_mutated_real_files_give_a_table_or_an_input_error(folder, fmt, data):
    _read_or_refuse(folder, fmt, data.draw(mutations(SEEDS[fmt][1])))


SCENARIO = b"""<?xml version="1.0"?>
<Simulation delta_time="0.1" end_time="2">
  <World type="Toric" width="10" height="8" />
  <Policies>
    <Policy id="0" OptimizationMethod="global" RelaxationTime="0">
      <costfunction name="ORCA" range="5" timeHorizon="5" />
    </Policy>
    <Policy id="1" OptimizationMethod="sampling" SamplingType="regular" SpeedSamples="3">
      <costfunction name="Karamouzas" coeff="1" />
      <costfunction name="GoalReachingForce" coeff="0.5" />
    </Policy>
  </Policies>
  <Agents>
    <Agent id="1" rad="0.3" pref_speed="1.3" max_speed="1.6"><pos x="-2" y="0"/><goal x="2" y="0"/><Policy id="0"/></Agent>
    <Agent id="2" rad="0.25" max_acceleration="4"><pos x="2" y="0.1"/><goal x="-2" y="0"/><Policy id="1"/></Agent>
  </Agents>
</Simulation>
"""  # noqa: E501 (the fuzzing seed's bytes)


def _load_or_refuse(folder: Path, data: bytes) -> None:
    path = folder / "scenario.xml"
    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # UMANS-tolerance notes
        try:
            sim = load_scenario(path, allow_outside_includes=False)
        except ScenarioError as exc:
            assert str(path) in str(exc)
            return
    assert np.isfinite(sim.pos).all() and (sim.rad > 0).all() and (sim.max_speed >= 0).all()


def test_the_scenario_seed_loads(folder):
    _load_or_refuse(folder, SCENARIO)
    assert load_scenario(folder / "scenario.xml").pos.shape == (2, 2)


@BUDGET
@given(data=st.binary(max_size=600))
def test_arbitrary_bytes_give_a_scenario_or_a_scenario_error(folder, data):
    _load_or_refuse(folder, data)


@BUDGET
@given(data=st.data())
def test_mutated_scenarios_give_a_scenario_or_a_scenario_error(folder, data):
    _load_or_refuse(folder, data.draw(mutations(SCENARIO)))
