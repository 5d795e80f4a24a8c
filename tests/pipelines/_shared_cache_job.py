"""Subprocess for the shared-cache test: two of these run at once on one cache folder.

Both compute stage ``upstream/shared`` (the same key: both wait until the other has started
it); ``first`` commits it and its downstream stage reads the committed files over and over
until ``second`` has committed its own copy of the same key and started its downstream stage.
Usage: ``python -m tests.pipelines._shared_cache_job <cache> <sync folder> first|second``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from pipelines.dag import Runner, Stage, StageContext

N_FILES = 200


def _wait_for(path: Path, timeout_s: float = 60.0) -> None:
    deadline = time.time() + timeout_s
    while not path.exists():
        if time.time() > deadline:
            raise TimeoutError(f"{path} never appeared")
        time.sleep(0.01)


def _upstream(ctx: StageContext):
    sync, role = Path(ctx.params["sync"]), sys.argv[3]
    (sync / f"started-{role}").touch()
    _wait_for(sync / f"started-{'second' if role == 'first' else 'first'}")
    if role == "second":  # commit only while the first job's downstream stage reads the entry
        _wait_for(sync / "reading")
    for i in range(N_FILES):
        (ctx.out_dir / f"part{i:03d}.txt").write_text(f"{i}\n")
    return {"files": N_FILES}


def _downstream(ctx: StageContext):
    sync, role, up = Path(ctx.params["sync"]), sys.argv[3], ctx.input("up")
    total, passes = 0, 0
    if role == "first":
        (sync / "reading").touch()
        deadline = time.time() + 60
        while not (sync / "second-reading").exists() and time.time() < deadline:
            total = sum(int((up / f"part{i:03d}.txt").read_text()) for i in range(N_FILES))
            passes += 1
    else:
        (sync / "second-reading").touch()
    total = sum(int((up / f"part{i:03d}.txt").read_text()) for i in range(N_FILES))
    (ctx.out_dir / "total.txt").write_text(f"{total}\n")
    return {"total": total, "passes": passes}


if __name__ == "__main__":
    cache, sync = Path(sys.argv[1]), Path(sys.argv[2])
    stages = [Stage("upstream/shared", _upstream, params={"sync": str(sync)}),
              Stage(f"downstream/{sys.argv[3]}", _downstream, params={"sync": str(sync)},
                    inputs={"up": "upstream/shared"})]
    results = Runner(cache, echo=lambda *_: None).run(stages)
    print(results["upstream/shared"].key, results[f"downstream/{sys.argv[3]}"].metrics["passes"])
