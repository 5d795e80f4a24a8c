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
    from crowdkit.prediction.socialways import SocialWays
    from crowdkit.prediction.train import FrameTensors, make_optimizers, train_step
    from pipelines.stages import prediction as P

    cfg = compose(["+experiment=eth_socialways", override])
    stages = P.build(cfg)
    train = next((s for s in stages if s.name.startswith("train/")), None)
    if train is None:  # a pretrained model: the stage checked that the file loads
        return
    model_cfg = P.model_config(train.params)
    torch.manual_seed(0)
    model = SocialWays(model_cfg)
    obs, fut, nbr, _ = FrameTensors(hotel.train, torch.device("cpu")).batch(np.arange(16))
    logs = train_step(model, *make_optimizers(model), obs, fut, nbr,
                      torch.Generator().manual_seed(0))
    assert all(np.isfinite(v) for v in logs.values())


def test_pretrained_weights_take_the_sampling_overrides(compose, tmp_path):
    """``model_overrides`` reach a shipped checkpoint (e.g. anchor_mix) and its cache key; one
    that changes the architecture is refused, naming the key."""
    from crowdkit.errors import ConfigError
    from crowdkit.prediction.train import load_model
    from pipelines.dag import StageContext
    from pipelines.stages import prediction as P

    def run(changes):
        cfg = compose(["+experiment=eth_socialways_pretrained", "prediction.benchmark=hotel",
                       f"++prediction.model_overrides={changes}"])
        stage = next(s for s in P.build(cfg) if s.name.startswith("pretrained/"))
        out = tmp_path / changes
        out.mkdir()
        stage.run(StageContext(stage.name, stage.params, out, {}, stage.files))
        return stage.params, load_model(out / P.BEST).cfg

    shipped, mixed = run("{}"), run("{anchor_mix:1.0}")
    assert shipped[0] != mixed[0]  # the stage's cache key, and so the evaluation's, changes
    assert mixed[1] == shipped[1].with_(anchor_mix=1.0)
    # the checkpoint holds the sampling its training config resolves to for hotel
    trained = P.model_config(next(s for s in P.build(compose(["+experiment=eth_socialways",
                                                             "prediction.benchmark=hotel"]))
                                  if s.name.startswith("train/")).params)
    assert shipped[1] == trained and shipped[1].anchor_select == "cover"
    assert run("{anchor_select:quantile}")[1] == shipped[1].with_(anchor_select="quantile")
    with pytest.raises(ConfigError, match="prediction.model_overrides"):
        run("{encoder_size:64}")


def fold_choices(doc: str) -> dict[str, dict]:
    """The last table of ``docs/<doc>`` (benchmarks/tune_socialways.py --test-like): per benchmark,
    the fields of the lowest candidate ("<recipe>[:field=value,...] [field=value,...]": the
    candidate trained, its sampling)."""
    import json

    text = (PROJECT_ROOT / "docs" / doc).read_text()
    chosen = {}
    for line in text[text.rindex("| benchmark | folds |"):].splitlines()[2:]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        candidate, _, sampling = cells[-1].partition(" ")
        recipe, _, trained = candidate.partition(":")
        assert recipe == "anchors", cells[0]
        chosen[cells[0]] = {k: json.loads(v) for k, _, v in
                            (item.partition("=") for item in
                             filter(None, f"{trained},{sampling}".split(",")))}
    return chosen


def test_the_per_benchmark_sampling_is_the_choice_of_the_folds_like_the_test(compose):
    """conf's ``by_benchmark`` (the candidate's ``anchor_neighbours`` and the sampling) is what
    the folds like each benchmark's test chose (benchmarks/tune_socialways.py --test-like): at the
    matched time base (docs/socialways_folds_matched.md) for hotel, univ, zara1 and zara2; for
    eth the published one's (docs/socialways_folds.md) but its ``anchor_mix`` and the time base,
    chosen on eth's folds at the test file's interval (docs/prediction.md, by
    benchmarks/eth_time_base.py): typed values drift."""
    import re

    from crowdkit.prediction import BENCHMARKS
    from pipelines.stages import prediction as P

    chosen = fold_choices("socialways_folds.md")
    matched = fold_choices("socialways_folds_matched.md")
    assert set(matched) == set(BENCHMARKS) - {"eth"}
    chosen.update(matched)
    assert set(chosen) == set(BENCHMARKS)
    doc = (PROJECT_ROOT / "docs" / "prediction.md").read_text()
    section = doc[doc.index("<!-- eth_time_base: begin -->"):
                  doc.index("<!-- eth_time_base: end -->")]
    time, mix = re.search(r"Lowest: (\w+), anchor_mix=([0-9.]+)\.", section).groups()
    assert compose(["+experiment=eth_socialways"]).prediction.time == time
    chosen["eth"]["anchor_mix"] = float(mix)
    for bench, changes in chosen.items():
        stage = next(s for s in P.build(compose(["+experiment=eth_socialways",
                                                 f"prediction.benchmark={bench}"]))
                     if s.name.startswith("train/"))
        cfg = P.model_config(stage.params)
        assert set(changes) <= {"anchor_mix", "anchor_mix_to", "slow_residual",
                                "anchor_neighbours"}, bench
        assert cfg.anchor_neighbours == changes.get("anchor_neighbours", 0), bench
        assert cfg.anchor_mix == changes.get("anchor_mix", 0.0), bench
        assert cfg.anchor_mix == 0.0 or cfg.anchor_mix_to == changes["anchor_mix_to"], bench
        assert cfg.slow_residual == changes.get("slow_residual", True), bench


@pytest.mark.parametrize("time, name", [(None, "eth"), ("matched", "eth"),
                                        ("published", "eth-published")])
def test_stages_are_named_by_time_base(compose, time, name):
    """The default time base (matched, the shipped weights') keeps the plain benchmark name; the
    others are named apart, so that their figures and runs never overwrite the shipped ones'."""
    from pipelines.stages import prediction as P

    cfg = compose(["+experiment=eth_socialways_pretrained",
                   *([f"prediction.time={time}"] if time else [])])
    assert {s.name for s in P.build(cfg)} == {f"windows/{name}", f"pretrained/{name}",
                                              f"evaluate/{name}"}


def test_physical_time_reads_seq_eth_obsmat_under_its_own_name(compose, tmp_path):
    """``prediction.time=physical``: the windows stage reads seq_eth's obsmat (a file of its cache
    key) and its stages and figures are ``<benchmark>-physical``, apart from the published ones;
    the benchmark's shipped weights serve it."""
    from crowdkit.prediction import Benchmark
    from pipelines.dag import StageContext
    from pipelines.stages import prediction as P

    cfg = compose(["+experiment=eth_socialways_pretrained", "prediction.time=physical"])
    stages = {s.name.split("/")[0]: s for s in P.build(cfg)}
    assert {s.name for s in stages.values()} == {"windows/eth-physical", "pretrained/eth-physical",
                                                 "evaluate/eth-physical"}
    assert stages["pretrained"].files[0].name == "eth.pt"
    windows = stages["windows"]
    assert any(f.name == "obsmat.txt" and f.parent.name == "seq_eth" for f in windows.files)
    windows.run(StageContext(windows.name, windows.params, tmp_path, {}, windows.files))
    test = Benchmark.from_npz(tmp_path / P.BENCHMARK).test
    assert test.dt_s == 0.4 and np.unique(test.agent_id).size > 250  # published: 44
