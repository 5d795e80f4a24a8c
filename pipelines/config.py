"""Config helpers: the ``project_root`` resolver, required keys, stage params, dataset selection.

One way to read a stage's parameters: :func:`stage_params` (the resolved config group as plain
Python), and :func:`params_of` to build a library dataclass from it (conf names are the
dataclass's field names). The library raises :class:`~crowdkit.errors.InputError` naming the
offending argument; :func:`params_of` and :func:`config_keys` turn it into a ConfigError naming
the config key the value came from.
"""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import MissingMandatoryValue, OmegaConfBaseException

from crowdkit.errors import ConfigError, InputError

T = TypeVar("T")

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


@contextmanager
def config_keys(prefix: str, names: Mapping[str, str] | None = None) -> Iterator[None]:
    """Re-raise the library's InputError(argument=a) as ConfigError(key=f"{prefix}.{a}").

    ``names`` (argument -> config name), when given, limits the translation to those
    arguments: an error about any other argument is not a config error and passes unchanged.
    """
    try:
        yield
    except InputError as exc:
        if exc.argument is None or (names is not None and exc.argument not in names):
            raise
        name = (names or {}).get(exc.argument, exc.argument)
        raise ConfigError(str(exc), key=f"{prefix}.{name}" if prefix else name) from exc


def params_of(cls: type[T], values: Mapping[str, Any], key: str, *,
              ignore: tuple[str, ...] = ()) -> T:
    """``cls(**values)`` for a library dataclass whose field names are the config's names.

    A field whose type is a dataclass is built from its sub-mapping (key ``<key>.<field>``);
    keys in ``ignore`` are left out. Unknown keys and invalid values raise ConfigError naming
    the config key.
    """
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - set(fields) - set(ignore))
    if unknown:
        raise ConfigError(f"unknown keys {unknown}; {cls.__name__} has {sorted(fields)}",
                          key=f"{key}.{unknown[0]}")
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for name, value in values.items():
        if name in ignore:
            continue
        sub = hints.get(name)
        if dataclasses.is_dataclass(sub) and isinstance(value, Mapping):
            value = params_of(sub, value, f"{key}.{name}")
        kwargs[name] = value
    try:
        return cls(**kwargs)
    except InputError as exc:  # every value here came from the config
        raise ConfigError(str(exc), key=f"{key}.{exc.argument}" if exc.argument else key) from exc
    except TypeError as exc:  # e.g. a sub-mapping where a dataclass has a scalar
        raise ConfigError(str(exc), key=key) from exc


def _file_stem(pattern: str) -> str:
    """The stem of a file, or of a glob's folder (``runs/*.txt`` -> ``runs``)."""
    import glob

    path = Path(pattern)
    if glob.has_magic(pattern):
        fixed = [p for p in path.parts if not glob.has_magic(p)]
        return Path(*fixed).name if fixed else "dataset"
    return path.stem


def name_datasets_after_their_files(cfg: DictConfig) -> DictConfig:
    """A dataset whose ``path`` is not the file of the shipped dataset it is named after is
    renamed after its file's stem (``dataset.path=x/myrun.txt`` -> ``myrun``), so a shipped
    name is never given to another file. Names set to anything else are kept. Returns ``cfg``.
    """
    many = OmegaConf.select(cfg, "datasets")
    nodes = ([f"datasets.{k}" for k in many] if many else
             ["dataset"] if OmegaConf.select(cfg, "dataset") is not None else [])
    for prefix in nodes:
        name = OmegaConf.select(cfg, f"{prefix}.name", default=None)
        path = OmegaConf.select(cfg, f"{prefix}.path", default=None)
        shipped = CONF_DIR / "dataset" / f"{name}.yaml"
        if name is None or path is None or not shipped.is_file():
            continue
        ref = OmegaConf.merge({"paths": OmegaConf.select(cfg, "paths")},
                              {"shipped": OmegaConf.load(shipped)})
        if Path(str(path)).resolve() != Path(str(ref.shipped.path)).resolve():
            OmegaConf.update(cfg, f"{prefix}.name", _file_stem(str(path)), force_add=True)
    return cfg


def dataset_nodes(cfg: DictConfig, kind: str | None = None) -> list[tuple[str, DictConfig]]:
    """(config key, dataset config) of the datasets an experiment runs on: each entry of
    ``datasets`` (a mapping, keys ``datasets.<id>``) if set, else ``dataset``.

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
    return nodes


def selected_datasets(cfg: DictConfig, kind: str | None = None) -> list[DictConfig]:
    """The dataset configs of :func:`dataset_nodes`."""
    return [node for _, node in dataset_nodes(cfg, kind)]
