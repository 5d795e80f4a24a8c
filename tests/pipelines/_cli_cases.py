"""Subprocess for the command-line error tests: ``python -m pipelines.run`` once per case, in one
interpreter (the imports are paid once), with stderr and the exit status as a user sees them.

Usage: ``python -m tests.pipelines._cli_cases cases.json results.json``; cases.json is a list of
argument lists, results.json gets ``[{"code": int, "stderr": str}, ...]`` in the same order.
"""

from __future__ import annotations

import contextlib
import io
import json
import runpy
import sys
import traceback


def run_cli(args: list[str]) -> dict:
    """``python -m pipelines.run *args`` in this process: its exit status and stderr."""
    sys.argv = ["pipelines/run.py", *args]
    err, code = io.StringIO(), 0
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            runpy.run_module("pipelines.run", run_name="__main__", alter_sys=True)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
        except BaseException:  # what the interpreter would print for an uncaught exception
            traceback.print_exc()
            code = 1
    return {"code": code, "stderr": err.getvalue()}


if __name__ == "__main__":
    cases_file, results_file = sys.argv[1:3]
    with open(cases_file) as f:
        cases = json.load(f)
    results = [run_cli(args) for args in cases]
    with open(results_file, "w") as f:
        json.dump(results, f)
