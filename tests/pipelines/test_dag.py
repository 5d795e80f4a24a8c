"""The stage graph: keys, cache hits, atomic commits, failure and interruption."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from crowdkit import io
from pipelines.dag import MANIFEST, Runner, Stage, StageContext, StageError, output_hashes

ROOT = Path(__file__).resolve().parents[2]


def _ingest(ctx: StageContext):
    traj = io.read_trajectories(ctx.files[0], format="hermes_txt")
    io.write_parquet(traj, ctx.out_dir / "trajectories.parquet")
    return {"rows": len(traj)}


def _speeds(ctx: StageContext):
    traj = io.read_parquet(ctx.input("traj") / "trajectories.parquet")
    speed = np.hypot(traj.vx, traj.vy).fillna(0.0)
    half = len(traj) // 2
    pd.DataFrame({"speed": speed[:half]}).to_parquet(ctx.out_dir / "part1.parquet")
    marker = os.environ.get(MARKER_ENV)
    if marker:  # interrupt test: signal the parent, then wait to be killed
        Path(marker).write_text("half written")
        time.sleep(60)
    pd.DataFrame({"speed": speed[half:]}).to_parquet(ctx.out_dir / "part2.parquet")
    return {"mean_speed": float(speed.mean())}


MARKER_ENV = "CROWDKIT_TEST_INTERRUPT_MARKER"


def interrupt_stages(data_file: Path) -> list[Stage]:
    return [
        Stage("ingest/small", _ingest, files=(data_file,)),
        Stage("speeds/small", _speeds, inputs={"traj": "ingest/small"}),
    ]


@pytest.fixture
def small_file(data_dir) -> Path:
    return data_dir / "hermes" / "corridor_unidirectional" / "uo-050-180-180.txt"


def test_rerun_is_all_cache_hits_and_same_outputs(tmp_path, small_file):
    first = Runner(tmp_path / "c", echo=lambda *_: None).run(interrupt_stages(small_file))
    assert not any(r.cached for r in first.values())
    second = Runner(tmp_path / "c", echo=lambda *_: None).run(interrupt_stages(small_file))
    assert all(r.cached for r in second.values())
    assert {k: r.key for k, r in first.items()} == {k: r.key for k, r in second.items()}
    assert second["speeds/small"].metrics == first["speeds/small"].metrics


def test_changed_input_file_reruns_it_and_its_dependents(tmp_path, small_file):
    f = tmp_path / "run.txt"
    f.write_bytes(small_file.read_bytes())
    Runner(tmp_path / "c", echo=lambda *_: None).run(interrupt_stages(f))
    lines = f.read_bytes().splitlines(keepends=True)
    f.write_bytes(b"".join(lines[:-50]))  # fewer samples: different content
    again = Runner(tmp_path / "c", echo=lambda *_: None).run(interrupt_stages(f))
    assert not again["ingest/small"].cached and not again["speeds/small"].cached


def test_param_change_reruns_only_that_stage(tmp_path, small_file):
    stages = interrupt_stages(small_file)
    Runner(tmp_path / "c", echo=lambda *_: None).run(stages)
    changed = [stages[0], Stage("speeds/small", _speeds, params={"note": 1},
                                inputs={"traj": "ingest/small"})]
    again = Runner(tmp_path / "c", echo=lambda *_: None).run(changed)
    assert again["ingest/small"].cached and not again["speeds/small"].cached


def test_corrupted_cache_entry_is_not_trusted(tmp_path, small_file):
    res = Runner(tmp_path / "c", echo=lambda *_: None).run(interrupt_stages(small_file))
    part = res["speeds/small"].out_dir / "part1.parquet"
    part.write_bytes(part.read_bytes()[:-10])
    again = Runner(tmp_path / "c", echo=lambda *_: None).run(interrupt_stages(small_file))
    assert again["ingest/small"].cached and not again["speeds/small"].cached
    assert output_hashes(again["speeds/small"].out_dir) == json.loads(
        (again["speeds/small"].out_dir / MANIFEST).read_text())["outputs"]


def test_failing_stage_leaves_nothing_and_keeps_earlier_outputs(tmp_path, small_file):
    def boom(ctx):
        (ctx.out_dir / "partial.parquet").write_bytes(b"half")
        raise RuntimeError("bad input")

    good = Runner(tmp_path / "c", echo=lambda *_: None).run(interrupt_stages(small_file))
    before = output_hashes(good["ingest/small"].out_dir)
    stages = [interrupt_stages(small_file)[0],
              Stage("boom/small", boom, inputs={"traj": "ingest/small"})]
    with pytest.raises(RuntimeError, match="bad input"):
        Runner(tmp_path / "c", echo=lambda *_: None).run(stages)
    assert list((tmp_path / "c" / "boom" / "small").iterdir()) == []
    assert output_hashes(good["ingest/small"].out_dir) == before


def test_graph_errors_are_named():
    noop = lambda ctx: {}  # noqa: E731
    with pytest.raises(StageError, match="unknown stage 'missing'"):
        Runner(Path("/nonexistent")).plan([Stage("a", noop, inputs={"x": "missing"})])
    with pytest.raises(StageError, match="duplicate"):
        Runner(Path("/nonexistent")).plan([Stage("a", noop), Stage("a", noop)])
    with pytest.raises(StageError, match="cycle"):
        Runner(Path("/nonexistent")).plan([Stage("a", noop, inputs={"x": "b"}),
                                           Stage("b", noop, inputs={"x": "a"})])


def test_killed_run_resumes_to_byte_identical_outputs(tmp_path, small_file):
    reference = Runner(tmp_path / "ref", echo=lambda *_: None).run(
        interrupt_stages(small_file))

    marker = tmp_path / "marker"
    proc = subprocess.Popen([sys.executable, "-m", "tests.pipelines._interrupt_job",
                             str(tmp_path / "c"), str(small_file)], cwd=ROOT,
                            env={**os.environ, "PYTHONPATH": str(ROOT), MARKER_ENV: str(marker)})
    deadline = time.time() + 60
    while not marker.exists():
        assert proc.poll() is None, "interrupt job exited early"
        assert time.time() < deadline, "interrupt job never reached the middle of its stage"
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    # The killed stage left only a temporary folder; the finished one is committed.
    speeds_dir = tmp_path / "c" / "speeds" / "small"
    leftovers = [p.name for p in speeds_dir.iterdir()]
    assert len(leftovers) == 1 and leftovers[0].startswith(".tmp-")

    resumed = Runner(tmp_path / "c", echo=lambda *_: None).run(interrupt_stages(small_file))
    assert resumed["ingest/small"].cached
    assert not resumed["speeds/small"].cached
    assert leftovers[0].startswith(f".tmp-{resumed['speeds/small'].key}-")
    assert [p.name for p in speeds_dir.iterdir()] == [resumed["speeds/small"].key]
    for name in ("ingest/small", "speeds/small"):
        assert output_hashes(resumed[name].out_dir) == output_hashes(reference[name].out_dir)


def test_two_jobs_sharing_an_upstream_stage_both_finish_with_identical_outputs(tmp_path):
    """The second job to commit a key keeps the first's entry (which the first job's downstream
    stage is reading at that moment) and discards its own copy."""
    sync = tmp_path / "sync"
    sync.mkdir()
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    jobs = [subprocess.Popen([sys.executable, "-m", "tests.pipelines._shared_cache_job",
                              str(tmp_path / "c"), str(sync), role], cwd=ROOT, env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for role in ("first", "second")]
    outs = [job.communicate(timeout=120) for job in jobs]
    for job, (_out, err) in zip(jobs, outs):
        assert job.returncode == 0, err[-3000:]
    (key1, passes), (key2, _) = (out.split() for out, _ in outs)
    assert key1 == key2 and int(float(passes)) >= 1  # one key, read while the second committed
    entries = [p for p in (tmp_path / "c" / "upstream" / "shared").iterdir()]
    assert [p.name for p in entries] == [key1]  # one entry, no leftovers
    totals = {(tmp_path / "c" / "downstream").joinpath(role).glob("*/total.txt").__next__()
              .read_text() for role in ("first", "second")}
    assert totals == {f"{sum(range(200))}\n"}


def test_commit_onto_a_valid_entry_keeps_it_and_onto_a_broken_one_replaces_it(tmp_path, small_file):
    runner = Runner(tmp_path / "c", echo=lambda *_: None)
    final = runner.run(interrupt_stages(small_file))["ingest/small"].out_dir
    inode = final.stat().st_ino
    copy = final.parent / ".tmp-copy-1"
    shutil.copytree(final, copy)
    runner._commit(copy, final)  # a sibling job's copy of the same key
    assert final.stat().st_ino == inode and not copy.exists()
    assert runner.load_manifest(final) is not None
    shutil.copytree(final, copy)
    (final / "trajectories.parquet").write_bytes(b"broken")
    runner._commit(copy, final)
    assert runner.load_manifest(final) is not None and not copy.exists()
    assert sorted(p.name for p in final.parent.iterdir()) == [final.name]


def test_code_digest_ignores_documentation_not_code():
    from pipelines.dag import code_digest

    src = 'def f(x):\n    return x + 1\n'
    documented = ('"""A module."""\n# a comment\n\ndef f(x):\n    """Add one."""\n\n'
                  '    return x + 1  # one\n')
    assert code_digest(documented) == code_digest(src)
    assert code_digest('def f(x):\n    """Only a docstring."""\n') == code_digest(
        'def f(x):\n    pass\n')
    assert code_digest(src.replace("+ 1", "+ 2")) != code_digest(src)
    assert code_digest(src.replace("x + 1", "'x' + 1")) != code_digest(src)  # strings count
