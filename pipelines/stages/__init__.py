"""One module per stage kind; each exposes ``build(cfg) -> list[Stage]``.

An experiment's ``pipeline`` lists stage kinds; their builders are called in that order and
their stages joined into one graph (inputs refer to earlier stages by name).
"""

from __future__ import annotations

import importlib

from crowdkit.errors import ConfigError

KINDS = ("ingest", "occlusion", "perception", "ties", "impute", "prediction", "simulate", "toy",
         "challenge")


def module(kind: str):
    """The module of a stage kind: ``build(cfg)``, optional ``summarize`` and ``dataset_names``."""
    if kind not in KINDS:
        raise ConfigError(f"unknown stage kind '{kind}'; known: {list(KINDS)}", key="pipeline")
    return importlib.import_module(f"pipelines.stages.{kind}")
