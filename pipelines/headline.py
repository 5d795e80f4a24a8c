"""The result an invocation prints last: headline tables, where the figures are,
how to see the runs.

A stage module may define ``headline(cfg, results) -> list[Table]`` (the impute stage prints
its MSE table this way); a module without one gets a table of its ``summarize`` metrics, and a
module with neither a table of each of its stages' metrics. :func:`result_block` joins the
tables, the folders the figures were published to and the ``mlflow ui`` command that opens the
runs.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

MAX_ROWS = 24  # a fallback table lists at most this many metrics per stage kind


@dataclass(frozen=True)
class Table:
    """A small text table: a title line, a header row and rows of strings or numbers."""

    title: str
    header: tuple[str, ...]
    rows: tuple[tuple, ...]

    def render(self) -> str:
        cells = [list(self.header)] + [[_fmt(v) for v in row] for row in self.rows]
        widths = [max(len(r[i]) for r in cells) for i in range(len(self.header))]

        def line(r):
            return "  ".join(c.ljust(w) if i == 0 else c.rjust(w)
                             for i, (c, w) in enumerate(zip(r, widths))).rstrip()
        rule = "-" * len(line(cells[0]))
        return "\n".join([self.title, line(cells[0]), rule, *(line(r) for r in cells[1:])])


def _fmt(v) -> str:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return str(v)
    if isinstance(v, int) or (math.isfinite(v) and float(v).is_integer() and abs(v) < 1e9):
        return f"{int(v)}"
    return f"{v:.4g}"


def percent(x: float) -> str:
    """A signed percentage, e.g. ``-38.5 %`` (NaN as ``n/a``)."""
    return "n/a" if not math.isfinite(x) else f"{100.0 * x:+.1f} %"


def metrics_table(title: str, metrics: Mapping[str, float],
                  max_rows: int | None = MAX_ROWS) -> Table:
    """The metrics sorted by name, at most ``max_rows`` of them (None: all)."""
    items = sorted(metrics.items())
    rows = tuple((k, v) for k, v in items[:max_rows])
    more = len(items) - len(rows)
    return Table(title + (f" (first {max_rows} of {len(items)} metrics)" if more else ""),
                 ("metric", "value"), rows)


def mlflow_ui_lines(tracking_uri: str, ui_url: str, experiment: str) -> list[str]:
    """How to open the runs: ``mlflow ui`` on a local store, or the tracking server's address."""
    if tracking_uri.startswith(("http://", "https://")):
        return [f"open {tracking_uri} (experiment '{experiment}')"]
    if tracking_uri.startswith("sqlite:///"):
        tracking_uri = "sqlite:///" + str(shown(Path(tracking_uri[len("sqlite:///"):])))
    exe = shown(Path(sys.executable).parent / "mlflow")
    return [f"{exe if exe.is_file() else 'mlflow'} ui --backend-store-uri {tracking_uri}",
            f"then open {ui_url} (experiment '{experiment}')"]


def shown(path: Path) -> Path:
    """``path`` relative to the working directory where it lies below it (shorter to read)."""
    try:
        return path.resolve().relative_to(Path.cwd())
    except ValueError:
        return path


def result_block(tables: Iterable[Table], *, figure_dirs: Sequence[Path], tracking_uri: str,
                 ui_url: str, experiment: str) -> str:
    parts = [t.render() for t in tables]
    if figure_dirs:
        parts.append("figures: " + "\n         ".join(str(shown(d)) for d in figure_dirs))
    parts.append("runs:    "
                 + "\n         ".join(mlflow_ui_lines(tracking_uri, ui_url, experiment)))
    return "\n\n".join(parts)
