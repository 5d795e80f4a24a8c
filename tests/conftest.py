"""Shared fixtures: the shipped data folder and Hydra configs composed into tmp_path."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "datasets"


@pytest.fixture(scope="session")
def data_dir() -> Path:
    return DATA


@pytest.fixture(scope="session")
def mlflow_uri(tmp_path_factory) -> str:
    """One SQLite store for the whole session (creating one runs migrations, ~2 s)."""
    return f"sqlite:///{tmp_path_factory.mktemp('mlflow') / 'mlflow.db'}"


@pytest.fixture
def compose(tmp_path, mlflow_uri):
    """compose(overrides) -> cfg with every output under tmp_path and the session store."""
    from hydra import compose as hydra_compose, initialize_config_dir

    from pipelines.config import CONF_DIR

    def _compose(overrides: list[str], *, out: Path | None = None):
        out = out or tmp_path / "out"
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = hydra_compose("config", overrides=[
                f"paths.output_dir={out}",
                f"paths.reports_dir={out / 'reports'}",
                f"mlflow.tracking_uri={mlflow_uri}",
                *overrides,
            ])
        if cfg.report.results_md and not any(o.startswith("report.results_md=") for o in overrides):
            cfg.report.results_md = str(out / "results.md")   # paper_figures: not docs/results.md
        return cfg

    return _compose
