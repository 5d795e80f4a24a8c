"""The Jülich 25 fps files against PedPy's own loader (pedpy is a test-only dependency)."""

from __future__ import annotations

import numpy as np
import pedpy
import pytest
from pedpy.io.helper import TrajectoryUnit

from crowdkit import schema
from crowdkit.io import read_trajectories

from .conftest import DATA

# file, what crowdkit needs, what PedPy needs (UNI_CORR states 25 fps but no unit; PedPy's
# header scan stops at its blank line, so it also needs the frame rate).
CASES = [
    ("040_c_56_h-.txt", {}, {}),
    ("bi_corr_400_b_03.txt", {}, {}),
    ("traj_UNI_CORR_500_01.txt", {"unit": "m"},
     {"default_frame_rate": 25.0, "default_unit": TrajectoryUnit.METER}),
]


@pytest.mark.parametrize("name,ours_kw,pedpy_kw", CASES, ids=[c[0] for c in CASES])
def test_agrees_with_pedpy(name, ours_kw, pedpy_kw):
    path = DATA / "hermes" / "juelich_25fps" / name
    ours = read_trajectories(path, format="petrack_txt", **ours_kw)
    ref = pedpy.load_trajectory(trajectory_file=path, **pedpy_kw)
    theirs = ref.data.sort_values(["id", "frame"]).reset_index(drop=True)
    assert ours.attrs[schema.META_FPS] == ref.frame_rate == 25.0
    assert len(ours) == len(theirs)
    assert np.array_equal(ours[schema.AGENT_ID].to_numpy(), theirs["id"].to_numpy())
    assert np.array_equal(ours[schema.FRAME].to_numpy(), theirs["frame"].to_numpy())
    assert np.abs(ours[schema.X].to_numpy() - theirs["x"].to_numpy()).max() <= 1e-9
    assert np.abs(ours[schema.Y].to_numpy() - theirs["y"].to_numpy()).max() <= 1e-9
