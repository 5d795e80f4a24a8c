"""crowdkit.io.plot (one line per track, capped, metres, equal axes) and the reader layout table."""

from __future__ import annotations

import numpy as np

from crowdkit.io import read_trajectories
from crowdkit.io.plot import plot_scene


def test_plot_scene_draws_each_track_once(data_dir):
    import matplotlib.pyplot as plt

    traj = read_trajectories(data_dir / "eth" / "seq_eth" / "obsmat.txt", format="eth_obsmat")
    fig = plot_scene(traj, title="eth")
    ax = fig.axes[0]
    n = traj["agent_id"].nunique()
    assert len(ax.lines) == n and ax.get_title() == f"eth: {n} agents"
    first = traj[traj["agent_id"] == traj["agent_id"].min()]
    np.testing.assert_array_equal(ax.lines[0].get_xdata(), first["x"].to_numpy())
    assert ax.get_aspect() == 1.0 and ax.get_xlabel() == "x [m]"
    plt.close(fig)
    capped = plot_scene(traj, title="eth", max_agents=5)
    assert len(capped.axes[0].lines) == 5
    plt.close(capped)


def test_read_columns_follows_the_layout_table(tmp_path):
    from crowdkit.io._common import LAYOUTS, ColumnLayout, read_columns

    assert set(LAYOUTS) == {"eth_obsmat", "sgan_txt", "hermes_txt", "petrack_txt"}
    # a made-up format "x y id frame" in centimetres at 10 fps
    rows = [(10.0 * k, 50.0, 7, k) for k in range(12)] + [(0.0, 12.0 * k, 3, k) for k in range(12)]
    path = tmp_path / "made_up.txt"
    path.write_text("".join(f"{x} {y} {i} {f}\n" for x, y, i, f in rows))
    LAYOUTS["made_up"] = ColumnLayout(4, frame=3, agent_id=2, x=0, y=1,
                                      what="columns (x y id frame)")
    try:
        df = read_columns(path, format="made_up", rate=lambda p, data: (10.0, "cm"),
                          dataset="test", scene=None, reader_version="made_up/1")
    finally:
        del LAYOUTS["made_up"]
    assert df["agent_id"].tolist()[:2] == [3, 3] and df["scene"].iloc[0] == "made_up"
    walker = df[df["agent_id"] == 7]
    np.testing.assert_allclose(walker["x"], 0.1 * np.arange(12.0))
    np.testing.assert_allclose(walker["vx"].iloc[1:], 1.0)   # 10 cm per 0.1 s
    assert np.isnan(walker["vx"].iloc[0]) and df.attrs["fps"] == 10.0
