"""crowdkit: a reproducible toolkit for crowd-robot research (CrowdBot D4.3).

The library is pure numpy/pandas/torch; orchestration (Hydra, MLflow) lives in
the sibling package ``pipelines`` and is never imported from here.
"""

__version__ = "0.1.0"
