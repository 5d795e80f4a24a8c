"""A tiny stand-in for crowdkit.ties.histogram.TieHistograms: polar bins, hand-set pdfs, pad 1."""

from __future__ import annotations

import numpy as np
import pytest

RHO_EDGES = np.arange(0.0, 5.0 + 1e-9, 0.25)
THETA_EDGES = np.deg2rad(np.arange(-180.0, 180.0 + 1e-9, 10.0))


class PolarHistograms:
    """lookup(kind, dx, dy): pdf[kind][rho bin, theta bin] in the agent's frame, 1 beyond 5 m."""

    def __init__(self, strong: np.ndarray, absent: np.ndarray):
        self.rho_edges, self.theta_edges = RHO_EDGES, THETA_EDGES
        self.pdf = {"strong": np.asarray(strong, float), "absent": np.asarray(absent, float)}

    def lookup(self, kind, dx, dy):
        dx, dy = np.asarray(dx, float), np.asarray(dy, float)
        rho = np.hypot(dx, dy)
        th = np.arctan2(dy, dx)
        ir = np.minimum((rho / 0.25).astype(np.int64), len(RHO_EDGES) - 2)
        it = np.clip(((th + np.pi) / np.deg2rad(10.0)).astype(np.int64), 0, len(THETA_EDGES) - 2)
        out = self.pdf[kind][ir, it]
        return np.where(rho < RHO_EDGES[-1], out, 1.0)


def shape_pdf():
    return (len(RHO_EDGES) - 1, len(THETA_EDGES) - 1)


@pytest.fixture
def flat_histograms():
    return PolarHistograms(np.ones(shape_pdf()), np.ones(shape_pdf()))


def lane_histograms():
    """Strong ties: people in line ahead/behind at 0.5-1.5 m; absent ties: mild, none < 0.5 m."""
    strong = np.full(shape_pdf(), 0.2)
    absent = np.full(shape_pdf(), 0.8)
    centres = 0.5 * (THETA_EDGES[:-1] + THETA_EDGES[1:])
    ahead = (np.abs(centres) < np.deg2rad(25)) | (np.abs(centres) > np.deg2rad(155))
    strong[2:6, ahead] = 3.0
    strong[:2], absent[:2] = 0.0, 0.0
    return PolarHistograms(strong, absent)


@pytest.fixture
def lane():
    return lane_histograms()
