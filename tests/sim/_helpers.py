"""Build a StepContext by hand for cost-function tests."""

from __future__ import annotations

import numpy as np

from crowdkit.geometry import obstacle_vertices, polygon_edges
from crowdkit.sim.context import StepContext
from crowdkit.sim.neighbours import neighbour_csr


def make_ctx(pos, vel, vpref, *, rad=0.3, goal=None, segs=None, polygons=None, dt=0.1, tau=0.5,
             vmax=1.6, pref=1.3, radius=10.0, seed=0):
    """``polygons``: obstacle polygons (their edges replace ``segs``)."""
    pos = np.asarray(pos, float).reshape(-1, 2)
    n = len(pos)
    vel = np.asarray(vel, float).reshape(n, 2)
    vpref = np.asarray(vpref, float).reshape(n, 2)
    indptr, nbr, rel = neighbour_csr(pos, radius)
    return StepContext(pos=pos, vel=vel, vpref=vpref,
                       goal=pos + 10 * vpref if goal is None
                       else np.asarray(goal, float).reshape(n, 2),
                       view=np.tile([1.0, 0.0], (n, 1)), rad=np.full(n, rad),
                       pref_speed=np.full(n, pref), max_speed=np.full(n, vmax),
                       max_acc=np.full(n, 5.0), indptr=indptr, nbr=nbr, rel=rel,
                       segs=polygon_edges(polygons) if polygons is not None else
                       np.zeros((0, 4)) if segs is None else np.asarray(segs, float).reshape(-1, 4),
                       dt=dt, rng=np.random.default_rng(seed), tau=tau,
                       obstacles=None if polygons is None else obstacle_vertices(polygons))


SEL0 = np.array([0])


def cand(*vs):
    return np.asarray(vs, float).reshape(1, -1, 2)
