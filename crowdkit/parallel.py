"""One map over processes for the per-robot work of the perception and imputation stages.

``parallel_map(fn, items, workers=...)`` returns ``[fn(x) for x in items]`` in order, on
``workers`` processes (0: one per core; 1: in this process) with joblib's loky backend. The
per-robot functions seed each robot-frame from (seed, robot id, frame), so the results do not
depend on the number of workers (the tests compare 1 and 2 workers byte for byte).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable

import numpy as np

from crowdkit.errors import InputError


def check_workers(workers) -> int:
    """The number of processes ``workers`` asks for: 0 -> every core; must be an int >= 0."""
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 0:
        raise InputError(f"workers must be an integer >= 0 (0: every core), got {workers!r}",
                         argument="workers")
    return int(workers) or os.cpu_count() or 1


def parallel_map(fn: Callable, items: Iterable, *, workers: int = 1,
                 done: Callable[[int], None] | None = None) -> list:
    """``[fn(x) for x in items]`` on ``workers`` processes; ``done(1)`` after each item."""
    items = list(items)
    n = min(len(items), check_workers(workers))
    if n <= 1:
        out = []
        for x in items:
            out.append(fn(x))
            if done:
                done(1)
        return out
    from joblib import Parallel, delayed

    out = []
    for res in Parallel(n_jobs=n, return_as="generator")(delayed(fn)(x) for x in items):
        out.append(res)
        if done:
            done(1)
    return out
