"""Subprocess for the interrupt test: stage A (real ingest) then stage B, which writes part of
its output, signals the parent through a marker file and waits to be killed."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from pipelines.dag import Runner
from tests.pipelines.test_dag import interrupt_stages

if __name__ == "__main__":
    cache, data_file = (Path(a) for a in sys.argv[1:3])
    Runner(cache, echo=lambda *_: None).run(interrupt_stages(data_file))
    time.sleep(60)
