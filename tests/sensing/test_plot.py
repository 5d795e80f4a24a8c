"""Figure 21: stacked bars whose heights are the summary's category fractions."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from crowdkit.errors import InputError
from crowdkit.sensing.occlusion import CATEGORIES, summarize_occlusion
from crowdkit.sensing.plot import plot_occlusion_severity


@pytest.fixture
def summary() -> pd.DataFrame:
    rng = np.random.default_rng(0)
    n = 400
    alone = rng.integers(1, 40, n)
    t = pd.DataFrame({
        "dataset": np.repeat(["eth", "zara01", "hermes_bo"], [100, 100, 200]),
        "distance_m": rng.uniform(0, 8, n),
        "alone_hits": alone,
        "hits": (alone * rng.uniform(0, 1, n)).astype(int),
    })
    t["in_range"] = True
    t["detected"] = t["hits"] > 0
    return summarize_occlusion(t)


def test_overall_bars_stack_the_category_fractions(summary, tmp_path):
    fig = plot_occlusion_severity(summary, order=["hermes_bo", "eth", "zara01"])
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    bars = ax.patches
    assert len(bars) == 4 * 3
    ov = summary[summary["scope"] == "overall"].set_index("dataset")
    for i, cat in enumerate(CATEGORIES):
        got = [bars[3 * i + j].get_height() for j in range(3)]
        want = ov.loc[["hermes_bo", "eth", "zara01"], cat].to_numpy() * 100
        np.testing.assert_allclose(got, want)
    # stacked: the top bar of each group ends at 100 %
    tops = [bars[9 + j].get_y() + bars[9 + j].get_height() for j in range(3)]
    np.testing.assert_allclose(tops, 100.0)
    assert [t.get_text().split("\n")[0] for t in ax.get_xticklabels()] == [
        "hermes_bo", "eth", "zara01"]
    fig.savefig(tmp_path / "fig21.png")
    assert (tmp_path / "fig21.png").stat().st_size > 1000


def test_per_distance_panels(summary):
    fig = plot_occlusion_severity(summary, per_distance=True)
    assert len(fig.axes) == 3
    n_bins = (summary[(summary["scope"] == "distance") & (summary["dataset"] == "eth")]
              .shape[0])
    assert len(fig.axes[0].patches) == 4 * n_bins


def test_bad_summary(summary):
    with pytest.raises(InputError, match="summarize_occlusion"):
        plot_occlusion_severity(summary.drop(columns=["fully_occluded"]))
    with pytest.raises(InputError, match="no overall row"):
        plot_occlusion_severity(summary, order=["eth", "sdd"])
