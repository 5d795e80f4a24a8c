"""Config helpers: the ``project_root`` resolver, required keys, stage params, dataset selection.

One way to read a stage's parameters: :func:`stage_params` (the resolved config group as plain
Python), and :func:`params_of` to build a library dataclass from it (conf names are the
dataclass's field names). The library raises :class:`~crowdkit.errors.InputError` naming the
offending argument; :func:`params_of` and :func:`config_keys` turn it into a ConfigError naming
the config key the value came from.
"""

from __future__ import annotations

import collections.abc
import dataclasses
import types
import typing
from collections.abc import Callable, Iterator, Mapping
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


def shown_overrides(overrides) -> list[str]:
    """The overrides a printed command names: ``paths.*`` are this machine's, not the result's."""
    return [o for o in overrides if not o.startswith("paths.")]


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


def typed(cfg: DictConfig, key: str, hint: Any) -> Any:
    """``require(cfg, key)`` of the given type (``int``, ``bool``, ``int | None``, ...), else a
    ConfigError naming the key and the type."""
    value = require(cfg, key)
    if not _matches(value, hint):
        raise ConfigError(f"expected {_describe(hint)}, got {value!r}", key=key)
    return value


OUTPUT_FOLDERS = ("paths.output_dir", "paths.cache_dir", "paths.reports_dir")


def check_output_folders(cfg: DictConfig) -> None:
    """Each folder a run writes (``OUTPUT_FOLDERS``) is created and written to once, so that a
    read-only or misplaced folder is a ConfigError naming its key before anything runs."""
    import tempfile

    for key in OUTPUT_FOLDERS:
        folder = Path(str(require(cfg, key)))
        try:
            folder.mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryFile(dir=folder):
                pass
        except OSError as exc:
            raise ConfigError(f"cannot write to {folder} ({exc.strerror or exc})", key=key) from exc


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
        elif sub is not None and not _matches(value, sub):
            raise ConfigError(f"expected {_describe(sub)}, got {value!r}", key=f"{key}.{name}")
        kwargs[name] = value
    defaults = {f.name: f.default for f in fields.values() if f.default is not dataclasses.MISSING}
    return build_checked(lambda v: cls(**v), kwargs, key=key, defaults=defaults)


def build_checked(build: Callable[[dict], T], values: Mapping[str, Any], *, key: str,
                  defaults: Mapping[str, Any]) -> T:
    """``build(values)``; an InputError becomes a ConfigError naming ``<key>.<argument>``.

    An InputError that names no argument is pinned on the first key whose value alone, on
    ``defaults``, fails too (so a library check that says only what is wrong still names the
    key); failing that, it names ``key``.
    """
    try:
        return build(dict(values))
    except InputError as exc:  # every value here came from the config
        if exc.argument:
            raise ConfigError(str(exc), key=f"{key}.{exc.argument}") from exc
        for name, value in values.items():
            if name in defaults and value != defaults[name]:
                try:
                    build({**defaults, name: value})
                except InputError:
                    raise ConfigError(str(exc), key=f"{key}.{name}") from exc
                except Exception:  # noqa: BLE001 - a probe; the original error is reported
                    pass
        raise ConfigError(str(exc), key=key) from exc
    except TypeError as exc:  # e.g. a sub-mapping where a dataclass has a scalar
        raise ConfigError(str(exc), key=key) from exc


def _matches(value: Any, hint: Any) -> bool:
    """Whether a config value fits a dataclass field's type (unknown types: yes)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is Any:
        return True
    if origin in (typing.Union, types.UnionType):
        return any(_matches(value, a) for a in args)
    if origin is typing.Literal:
        return any(value == a and type(value) is type(a) for a in args)
    if hint is type(None):
        return value is None
    if hint is bool:
        return isinstance(value, bool)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if hint is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if hint is str:
        return isinstance(value, str)
    if origin in (tuple, list, collections.abc.Sequence):
        if not isinstance(value, (list, tuple)):
            return False
        inner = args[:1] if origin is not tuple or (len(args) == 2 and args[1] is Ellipsis) \
            else None
        if inner is None:  # a fixed-length tuple
            return len(value) == len(args) and all(map(_matches, value, args))
        return not inner or all(_matches(v, inner[0]) for v in value)
    return True


def _describe(hint: Any) -> str:
    """A field type in words: "an integer or null", "one of ['eps_s', 'n_tries']"."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_describe(a) for a in args)
    if origin is typing.Literal:
        return f"one of {list(args)}"
    if origin in (tuple, list, collections.abc.Sequence):
        return f"a list ({_describe(args[0]) if args else 'any'} each)"
    return {type(None): "null", bool: "true or false", int: "an integer", float: "a number",
            str: "a string"}.get(hint, getattr(hint, "__name__", str(hint)))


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
            raise ConfigError(f"names datasets not in `datasets`: {missing}",
                              key=f"{kind}.datasets")
    else:
        nodes = [("dataset", require(cfg, "dataset"))]
    for prefix, _node in nodes:
        for key in ("name", "format", "path"):
            require(cfg, f"{prefix}.{key}")
    return nodes


def selected_datasets(cfg: DictConfig, kind: str | None = None) -> list[DictConfig]:
    """The dataset configs of :func:`dataset_nodes`."""
    return [node for _, node in dataset_nodes(cfg, kind)]
