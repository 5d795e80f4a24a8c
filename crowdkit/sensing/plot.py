"""Figure 21 of D4.3: occlusion severity, stacked bars of the four categories per dataset.

Figures are built on :class:`matplotlib.figure.Figure` directly (no pyplot, no global state, no
window); ``fig.savefig`` renders with Agg.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from crowdkit.errors import InputError
from crowdkit.sensing.occlusion import CATEGORIES

LABELS = {
    "fully_visible": "Fully visible (0-15%)",
    "partially_occluded": "Partially occluded (15-50%)",
    "largely_occluded": "Largely occluded (50-85%)",
    "fully_occluded": "Fully occluded (85-100%)",
}
COLORS = {
    "fully_visible": "#4daf4a",
    "partially_occluded": "#ffd92f",
    "largely_occluded": "#ff7f00",
    "fully_occluded": "#e41a1c",
}


def _stack(ax, x: np.ndarray, fractions: pd.DataFrame, *, width: float, legend: bool) -> None:
    bottom = np.zeros(len(x))
    for c in CATEGORIES:
        v = fractions[c].fillna(0.0).to_numpy(dtype=float) * 100.0
        ax.bar(x, v, width=width, bottom=bottom, color=COLORS[c],
               label=LABELS[c] if legend else None, edgecolor="white", linewidth=0.5)
        bottom += v
    ax.set_ylim(0, 100)
    ax.set_ylabel("pedestrians in range (%)")


def plot_occlusion_severity(summary: pd.DataFrame, *, by: str = "dataset",
                            per_distance: bool = False, order: Sequence[str] | None = None,
                            max_distance_m: float | None = 8.0) -> Figure:
    """Stacked bars of the D4.3 occlusion categories per ``by`` group (Figure 21).

    ``summary`` is the output of :func:`~crowdkit.sensing.occlusion.summarize_occlusion`.
    With ``per_distance`` one panel per group shows the bars per 1 m distance bin (up to
    ``max_distance_m``). ``order`` fixes the group order (default: as they appear).
    """
    need = [by, "scope", "distance_lo_m", "n_in_range", *CATEGORIES]
    missing = [c for c in need if c not in summary.columns]
    if missing:
        raise InputError(f"summary lacks columns {missing}; use summarize_occlusion")
    groups = list(order) if order is not None else list(pd.unique(summary[by].astype(str)))
    if not groups:
        raise InputError("summary has no groups to plot")
    key = summary[by].astype(str)
    if not per_distance:
        s = summary[summary["scope"] == "overall"].assign(_k=key).set_index("_k")
        absent = [g for g in groups if g not in s.index]
        if absent:
            raise InputError(f"summary has no overall row for {absent}")
        s = s.loc[groups]
        fig = Figure(figsize=(1.2 * len(groups) + 3.0, 4.0), layout="constrained")
        ax = fig.add_subplot()
        x = np.arange(len(groups))
        _stack(ax, x, s, width=0.7, legend=True)
        ax.set_xticks(x, [f"{g}\n(n={int(n)})" for g, n in zip(groups, s["n_in_range"])],
                      rotation=20, ha="right", fontsize=8)
        ax.set_title("Occlusion severity")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
        return fig
    s = summary[summary["scope"] == "distance"].assign(_k=key)
    if max_distance_m is not None:
        s = s[s["distance_lo_m"] < max_distance_m]
    fig = Figure(figsize=(4.0 * len(groups) + 2.5, 3.8), layout="constrained")
    axes = fig.subplots(1, len(groups), sharey=True, squeeze=False)[0]
    for i, (ax, g) in enumerate(zip(axes, groups)):
        sg = s[s["_k"] == g].sort_values("distance_lo_m")
        step = float(np.diff(sg["distance_lo_m"]).min()) if len(sg) > 1 else 1.0
        x = sg["distance_lo_m"].to_numpy(dtype=float) + 0.5 * step
        _stack(ax, x, sg, width=0.85 * step, legend=i == 0)
        ax.set_xlabel("distance to robot (m)")
        ax.set_title(g)
        if i:
            ax.set_ylabel("")
    fig.legend(loc="outside right upper", fontsize="small")
    fig.suptitle("Occlusion severity per distance")
    return fig
