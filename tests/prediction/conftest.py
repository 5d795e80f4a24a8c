from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from crowdkit import schema

DATA = Path(__file__).resolve().parents[2] / "datasets" / "eth_ucy_sgan"


def make_table(rows, *, dt_s=0.4, scene="toy"):
    """Canonical table from (frame_index, agent_id, x, y) rows, t = frame_index * dt_s."""
    a = np.asarray(rows, dtype=np.float64)
    df = pd.DataFrame({
        schema.DATASET: pd.array(["toy"] * len(a), dtype="string"),
        schema.SCENE: pd.array([scene] * len(a), dtype="string"),
        schema.FRAME: a[:, 0].astype(np.int64),
        schema.T: a[:, 0] * dt_s,
        schema.AGENT_ID: a[:, 1].astype(np.int64),
        schema.X: a[:, 2], schema.Y: a[:, 3],
        schema.VX: np.nan, schema.VY: np.nan,
    })
    df.attrs[schema.META_DT] = dt_s
    df.attrs[schema.META_FPS] = 1.0 / dt_s
    return df


@pytest.fixture(scope="session")
def hotel():
    from crowdkit.prediction.windows import build_benchmark

    return build_benchmark("hotel", data_dir=DATA)


@pytest.fixture(scope="session")
def all_benchmarks():
    from crowdkit.prediction.windows import BENCHMARKS, build_benchmark

    return {name: build_benchmark(name, data_dir=DATA) for name in BENCHMARKS}
