"""The printed result: text tables, the mlflow ui line, and progress bars only on a terminal."""

from __future__ import annotations

import io
import sys

from pipelines.headline import Table, metrics_table, mlflow_ui_lines, percent, result_block
from pipelines.progress import enabled, progress


def test_table_aligns_columns_and_formats_numbers():
    text = Table("t", ("method", "MSE", "gain"), (("ours", 0.012345, percent(0.4)),
                                                  ("Vanilla-MOT", 3.0, ""))).render()
    lines = text.splitlines()
    assert lines[0] == "t" and set(lines[2]) == {"-"}
    assert lines[3].split() == ["ours", "0.01235", "+40.0", "%"]
    assert lines[4].split() == ["Vanilla-MOT", "3"]
    assert len({len(lines[1]), len(lines[3])}) == 1     # right-aligned to one width
    assert percent(float("nan")) == "n/a" and percent(-0.1234) == "-12.3 %"


def test_metrics_table_is_sorted_and_capped():
    t = metrics_table("ingest/x", {f"m{i:02d}": float(i) for i in range(30)})
    assert [r[0] for r in t.rows][:2] == ["m00", "m01"] and len(t.rows) == 24
    assert "first 24 of 30" in t.title


def test_result_block_names_figures_and_runs(tmp_path):
    block = result_block([Table("a", ("k",), (("v",),))], figure_dirs=[tmp_path / "figs"],
                         tracking_uri="http://host:5000", ui_url="http://127.0.0.1:5000",
                         experiment="e")
    assert block.splitlines()[-1] == "runs:    open http://host:5000 (experiment 'e')"
    assert f"figures: {tmp_path / 'figs'}" in block
    local = mlflow_ui_lines(f"sqlite:///{tmp_path}/mlflow.db", "http://127.0.0.1:5000", "e")
    assert local[0].endswith(f"ui --backend-store-uri sqlite:///{tmp_path}/mlflow.db")
    assert local[1] == "then open http://127.0.0.1:5000 (experiment 'e')"


def test_progress_bar_only_on_a_terminal(monkeypatch):
    class Tty(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.delenv("CROWDKIT_PROGRESS", raising=False)
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    assert not enabled()
    with progress(total=3, desc="x") as bar:
        bar.update(3)
    assert sys.stderr.getvalue() == ""                   # CI logs stay quiet
    tty = Tty()
    monkeypatch.setattr(sys, "stderr", tty)
    assert enabled()
    with progress(total=3, desc="robot-frames") as bar:
        bar.update(3)
    assert "robot-frames" in tty.getvalue()
    monkeypatch.setenv("CROWDKIT_PROGRESS", "0")
    assert not enabled()
