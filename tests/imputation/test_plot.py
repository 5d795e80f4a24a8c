import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from crowdkit.errors import InputError
from crowdkit.grid import Grid
from crowdkit.imputation.plot import ImputationFrame, plot_imputation_frames, plot_mse_vs_density


def test_figure23_one_panel_per_dataset_with_trend_lines():
    rows = []
    for ds in ("hermes", "eth"):
        for robot in range(4):
            for method, scale in (("ours", 1.0), ("pcf", 1.5), ("vanilla_mot", 2.0)):
                for frame in range(3):
                    rows.append(dict(dataset=ds, robot_id=robot, method=method,
                                     mse=scale * (robot + 1) * 0.01 + 0.001 * frame,
                                     density=0.1 * robot + 0.01 * frame))
    fig = plot_mse_vs_density(pd.DataFrame(rows))
    assert isinstance(fig, Figure)
    axes = fig.get_axes()
    assert [a.get_title() for a in axes] == ["hermes", "eth"]
    ax = axes[0]
    assert len(ax.collections) == 3 and len(ax.lines) == 3    # 3 scatters, 3 linear trends
    # each point is one robot's mean: 4 robots, x = mean density 0.1 r + 0.01
    assert np.allclose(np.sort(ax.collections[0].get_offsets()[:, 0]), 0.1 * np.arange(4) + 0.01)
    # the "ours" trend is exact: mean mse = 0.01 (r + 1) + 0.001 = 0.1 * mean density + 0.010
    x, y = ax.lines[0].get_data()
    assert np.allclose(y, 0.1 * np.asarray(x) + 0.010)
    with pytest.raises(InputError, match="columns"):
        plot_mse_vs_density(pd.DataFrame({"mse": [1.0]}))


def test_figure24_draws_each_frame(tmp_path):
    grid = Grid(-2.0, -2.0, 32, 32)
    X, _ = grid.centers()
    blind = X > 0.5
    frame = ImputationFrame(grid=grid, robot_xy=np.zeros(2), truth_xy=[[1, 1], [-1, 0], [1.5, -1]],
                            detected_xy=[[-1, 0]], blind=blind, q=np.where(blind, 0.7, 0.0),
                            imputed_xy=[[1.2, 0.8]], title="frame 10")
    fig = plot_imputation_frames([frame, frame])
    assert len([a for a in fig.get_axes() if a.get_title() == "frame 10"]) == 2
    fig.savefig(tmp_path / "fig24.png")
    assert (tmp_path / "fig24.png").stat().st_size > 0
    with pytest.raises(InputError):
        plot_imputation_frames([])
