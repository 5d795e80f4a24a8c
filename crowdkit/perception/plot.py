"""Figures of the perception chain: detector quality by distance, tracking quality by density.

Built on :class:`matplotlib.figure.Figure` directly (no pyplot, no global state).
"""

from __future__ import annotations

from collections.abc import Mapping

import pandas as pd
from matplotlib.figure import Figure


def plot_detector_by_distance(tables: Mapping[str, pd.DataFrame]) -> Figure:
    """Precision, recall (all in range and visible only) and centre error per distance bin;
    ``tables``: dataset -> :func:`~crowdkit.perception.evaluation.summarize_detections`."""
    fig = Figure(figsize=(15, 3.4), layout="constrained")
    axes = fig.subplots(1, 4)
    cols = (("precision", "precision"), ("recall", "recall (in range)"),
            ("recall_visible", "recall (visible)"), ("centre_error_m", "centre error (m)"))
    for name, t in tables.items():
        b = t[t["bin"] != "overall"]
        mid = 0.5 * (b["lo_m"] + b["hi_m"])
        for ax, (c, _) in zip(axes, cols):
            ax.plot(mid, b[c], marker="o", label=name)
    for ax, (c, title) in zip(axes, cols):
        ax.set_xlabel("distance to the robot (m)")
        ax.set_title(title)
        if c != "centre_error_m":
            ax.set_ylim(0, 1.02)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Leg detector against ground truth")
    return fig


def plot_mot_by_density(tables: Mapping[str, pd.DataFrame]) -> Figure:
    """MOTA and IDF1 per local-density bin (bars), one group per dataset and counting;
    ``tables``: dataset -> rows with columns counting, scope ("overall" or a density bin
    label), mota, idf1."""
    fig = Figure(figsize=(11, 3.4), layout="constrained")
    axes = fig.subplots(1, 2)
    groups = [(name, c, g) for name, t in tables.items()
              for c, g in t.groupby("counting", sort=False)]
    width = 0.8 / max(len(groups), 1)
    for k, (name, counting, t) in enumerate(groups):
        b = t[t["scope"] != "overall"].reset_index(drop=True)
        for ax, c in zip(axes, ("mota", "idf1")):
            ax.bar(b.index + k * width, b[c], width=width, label=f"{name} ({counting})")
            ax.set_xticks(b.index + 0.4 - width / 2, b["scope"], rotation=20, fontsize=8)
    for ax, c in zip(axes, ("MOTA", "IDF1")):
        ax.set_title(c)
        ax.set_xlabel("local density at the robot (1/m²)")
        ax.axhline(0, color="k", lw=0.5)
        ax.grid(alpha=0.3, axis="y")
    axes[0].legend(fontsize=8)
    fig.suptitle("Tracker (CLEAR-MOT) by crowd density")
    return fig
