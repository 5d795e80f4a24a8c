"""Progress bars for long stages: a tqdm bar on a terminal, nothing in CI logs.

``progress(total=..., desc=..., unit=...)`` is a tqdm bar (use ``bar.update(n)``) when stderr
is a terminal, else a silent stand-in with the same methods. ``CROWDKIT_PROGRESS=1`` forces the
bar on, ``=0`` off.
"""

from __future__ import annotations

import os
import sys

from tqdm.auto import tqdm


def enabled() -> bool:
    forced = os.environ.get("CROWDKIT_PROGRESS")
    if forced is not None:
        return forced not in ("", "0", "false")
    return bool(getattr(sys.stderr, "isatty", lambda: False)())


def progress(*, total: int | None = None, desc: str = "", unit: str = "it") -> tqdm:
    """A tqdm bar (a context manager) that is disabled when the output is not a terminal."""
    return tqdm(total=total, desc=desc, unit=unit, disable=not enabled(), leave=False,
                dynamic_ncols=True)
