"""The figure functions return matplotlib Figures with the expected panels and save as PNG."""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from crowdkit.errors import InputError
from crowdkit.ties import RHO_EDGES_M, THETA_EDGES_RAD, TieHistograms, compute_ties
from crowdkit.ties.plot import plot_entropy_bars, plot_tie_frame, plot_tie_histograms
from tests.ties._synth import make_traj, walker


def _hist(seed):
    rng = np.random.default_rng(seed)
    return TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD, rng.integers(0, 9, (20, 36)),
                         np.zeros((20, 36)))


def test_figure_18(tmp_path):
    fig = plot_tie_histograms(histograms={"a": _hist(0), "b": _hist(1), "c": _hist(2)})
    assert isinstance(fig, Figure)
    polar = [ax for ax in fig.axes if ax.name == "polar"]
    assert len(polar) == 6
    assert all(math.isclose(ax.get_theta_offset(), math.pi / 2) for ax in polar)  # heading up
    assert "(empty)" in polar[1].get_title()
    fig.savefig(tmp_path / "f18.png")
    assert (tmp_path / "f18.png").stat().st_size > 1000
    with pytest.raises(InputError):
        plot_tie_histograms(histograms={})


def test_figure_22(tmp_path):
    fig = plot_entropy_bars(entropies={"eth": (0.8, 0.9), "hermes": (0.6, 0.7)})
    ax = fig.axes[0]
    heights = sorted(round(p.get_height(), 6) for p in ax.patches)
    assert heights == [0.6, 0.7, 0.8, 0.9]
    fig.savefig(tmp_path / "f22.png")


def test_figure_19_frame(tmp_path):
    n = 30
    traj = make_traj({1: walker(n, x0=0, y0=0, vx=1, vy=0, rate_hz=16),
                      2: walker(n, x0=0, y0=0.8, vx=1, vy=0, rate_hz=16),
                      3: walker(n, x0=4, y0=-1, vx=-1, vy=0, rate_hz=16)})
    ties = compute_ties(traj)
    fig = plot_tie_frame(traj=traj, ties=ties, frame=20)
    ax = fig.axes[0]
    assert "2 strong ties, 2 communities" in ax.get_title()
    green = [ln for ln in ax.lines if ln.get_color() == "tab:green"]
    assert len(green) == 2
    fig.savefig(tmp_path / "f19.png")
    with pytest.raises(InputError, match="no agent"):
        plot_tie_frame(traj=traj, ties=ties, frame=999)
