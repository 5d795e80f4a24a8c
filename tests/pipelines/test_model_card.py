"""models/socialways/README.md is written by `python -m pipelines.model_card`: its training table is
what the shipped checkpoints hold, and the card is regenerated identically from given results."""

import re

import numpy as np
import pandas as pd
import pytest

from pipelines.compare import to_markdown
from pipelines.config import PROJECT_ROOT
from pipelines.model_card import card, training_table

MODELS = PROJECT_ROOT / "models" / "socialways"


def test_readme_training_table_is_the_checkpoints():
    readme = (MODELS / "README.md").read_text()
    assert to_markdown(training_table(MODELS)) in readme
    assert "Written by `python -m pipelines.model_card`" in readme


def fake_results() -> dict[str, pd.DataFrame]:
    rows = []
    for protocol in ("socialways", "sgan"):
        for method, ade in (("socialways", 0.2), ("cv", 0.5), ("cv_k", 0.4), ("anchors_k20", 0.25)):
            for reduce in ("best_of_k", "best_of_k_window", "mean_of_k"):
                rows.append({"protocol": protocol, "method": method, "reduce": reduce,
                             "scene": "all", "ade": ade, "fde": 2 * ade, "nll": np.nan,
                             "agents": 900, "samples": 20})
            rows.append({"protocol": protocol, "method": method, "reduce": "kde_nll",
                         "scene": "all", "ade": np.nan, "fde": np.nan, "nll": 10 * ade,
                         "agents": 501, "samples": 2000})
    return {b: pd.DataFrame(rows) for b in ("eth", "hotel", "univ", "zara1", "zara2")}


def test_card_tables_come_from_the_results():
    results = fake_results()
    text = card(MODELS, results)
    assert re.search(r"\| socialways +\|( 0\.20/0\.40 \|){6}", text)  # five benchmarks and avg
    assert ("(2000 samples per agent, anchors_k20 its 20 members; agents of whole test windows: "
            "eth 501," in text)
    assert text == card(MODELS, results)
    with pytest.raises(KeyError):
        card(MODELS, {b: t[t["method"] != "cv"] for b, t in results.items()})


def test_results_md_prediction_section_has_the_cards_tables(tmp_path):
    from pipelines.dag import StageResult
    from pipelines.results import markdown, prediction_summary

    stages = {}
    for bench, table in fake_results().items():
        folder = tmp_path / bench
        folder.mkdir()
        table.to_csv(folder / "results.csv", index=False)
        stages[f"evaluate/{bench}"] = StageResult(f"evaluate/{bench}", "k", folder, True, {}, 0.0)
    stages["windows/eth"] = StageResult("windows/eth", "k", tmp_path, True, {}, 0.0)
    tables = prediction_summary(stages)
    assert [t.title.split("**")[1] for t in tables[:4]] == [
        "best of 20 per agent (Trajectron++'s and AgentFormer's counting)",
        "best of 20 per window (Social-GAN's counting)",
        "mean of 20 (the mean over the 20 samples, then over agents)",
        "KDE-NLL (nats; Trajectron++'s)"]
    best = markdown(tables[0])
    assert ("| socialways | 0.20/0.40 | 0.20/0.40 | 0.20/0.40 | 0.20/0.40 | 0.20/0.40 "
            "| 0.20/0.40 |" in best)
    assert tables[4].title.startswith("Goals") and tables[5].title.startswith("Published numbers")


@pytest.mark.parametrize("time", ["physical", "published"])
def test_the_card_refuses_another_time_base(time):
    """The card counts the published test files with the shipped weights' time base (matched):
    another is refused before anything is run or written (benchmarks/eth_time_base.py counts
    the others)."""
    from pipelines.model_card import main

    before = (MODELS / "README.md").read_text()
    with pytest.raises(SystemExit, match="prediction.time=matched"):
        main([f"prediction.time={time}"])
    assert (MODELS / "README.md").read_text() == before
