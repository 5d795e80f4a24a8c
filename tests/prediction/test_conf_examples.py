"""Every documented ``prediction.*`` override example (conf/ comments and README) composes, builds
the Social-Ways stages and trains one iteration of the model it configures."""

from __future__ import annotations

import re

import numpy as np
import pytest
import torch

from pipelines.config import CONF_DIR, PROJECT_ROOT

DOCS = [CONF_DIR / "prediction" / "default.yaml", *sorted((CONF_DIR / "experiment").glob("*.yaml")),
        *sorted((CONF_DIR / "protocol").glob("*.yaml")), PROJECT_ROOT / "README.md",
        PROJECT_ROOT / "docs" / "prediction.md"]
# key=value up to a space or backquote; braces/brackets kept whole.
PATTERN = re.compile(r"(\+{0,2}prediction\.[a-z_]+)=(\{[^}]*\}|\[[^\]]*\]|[^\s`|\\)]+)")


def documented_examples() -> list[str]:
    found = set()
    for path in DOCS:
        for key, value in PATTERN.findall(path.read_text()):
            if not value.startswith(("{", "[")):
                value = value.split(",")[0]  # a multirun sweep: its first value
            found.add(f"{key}={value.rstrip('.')}")
    return sorted(found)


def test_the_examples_are_found():
    ex = documented_examples()
    assert "prediction.recipe=gan" in ex
    assert "++prediction.model_overrides={l2_weight:0.5,unroll_steps:5}" in ex


@pytest.mark.parametrize("override", documented_examples())
def test_documented_override_runs(override, compose, hotel):
    from pipelines.stages import prediction as P

    from crowdkit.prediction.socialways import SocialWays
    from crowdkit.prediction.train import FrameTensors, make_optimizers, train_step

    cfg = compose(["+experiment=eth_socialways", override])
    stages = P.build(cfg)
    train = next((s for s in stages if s.name.startswith("train/")), None)
    if train is None:  # a pretrained model: the stage checked that the file loads
        return
    model_cfg = P.model_config(train.params)
    torch.manual_seed(0)
    model = SocialWays(model_cfg)
    obs, fut, nbr, _ = FrameTensors(hotel.train, torch.device("cpu")).batch(np.arange(16))
    logs = train_step(model, *make_optimizers(model), obs, fut, nbr, torch.Generator().manual_seed(0))
    assert all(np.isfinite(v) for v in logs.values())
