"""Config helpers: the ``project_root`` resolver, required keys, dataset selection."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import MissingMandatoryValue, OmegaConfBaseException

from crowdkit.errors import ConfigError

PROJECT_ROOT = Path(__file__).resolve().parents[1]
CONF_DIR = PROJECT_ROOT / "conf"

if not OmegaConf.has_resolver("project_root"):
    OmegaConf.register_new_resolver("project_root", lambda: str(PROJECT_ROOT))


def require(cfg: DictConfig, key: str) -> Any:
    """``cfg[key]`` (dotted) resolved, or ConfigError naming the key."""
    try:
        value = OmegaConf.select(cfg, key, throw_on_missing=True, default=_MISSING)
    except MissingMandatoryValue:
        value = _MISSING
    except OmegaConfBaseException as exc:
        raise ConfigError(f"cannot resolve ({exc})", key=key) from exc
    if value is _MISSING:
        raise ConfigError("missing (set it in conf/ or on the command line)", key=key)
    return value


_MISSING = object()


def plain(cfg: Any) -> Any:
    """A resolved plain-Python copy of a config node (dicts, lists, scalars)."""
    if isinstance(cfg, DictConfig) or OmegaConf.is_config(cfg):
        return OmegaConf.to_container(cfg, resolve=True)
    return cfg


def stage_params(cfg: DictConfig, kind: str) -> dict:
    """The resolved ``<kind>`` config group as a stage's parameters (its dataset filter left out:
    which datasets a stage runs on is its name, not a parameter)."""
    params = plain(require(cfg, kind))
    params.pop("datasets", None)
    return params


def selected_datasets(cfg: DictConfig, kind: str | None = None) -> list[DictConfig]:
    """The datasets an experiment runs on: ``datasets`` (a mapping) if set, else ``dataset``.

    A stage kind may narrow the mapping with ``<kind>.datasets: [name, ...]`` (e.g. imputation
    on two of the datasets whose ties are learned).
    """
    many = OmegaConf.select(cfg, "datasets")
    only = OmegaConf.select(cfg, f"{kind}.datasets") if kind else None
    if many:
        nodes = [(f"datasets.{k}", v) for k, v in many.items() if not only or k in only]
        missing = sorted(set(only or []) - set(many))
        if missing:
            raise ConfigError(f"names datasets not in `datasets`: {missing}", key=f"{kind}.datasets")
    else:
        nodes = [("dataset", require(cfg, "dataset"))]
    for prefix, node in nodes:
        for key in ("name", "format", "path"):
            require(cfg, f"{prefix}.{key}")
    return [node for _, node in nodes]
