"""Controllers by name, as CrowdNav's ``policy_factory``: the built-in ones, or a user's class by
import path.

An entry is a built-in name (``"orca"``), an import path ``"package.module:Class"`` of a
:class:`~crowdkit.challenge.controllers.base.Controller` subclass, or a mapping
``{"controller": <name or path>, <parameter>: <value>, ...}`` (the config's form of keyword
parameters).
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Mapping
from pathlib import Path

from crowdkit.challenge.controllers.base import Controller
from crowdkit.challenge.controllers.dwa import DynamicWindow
from crowdkit.challenge.controllers.orca import OptimalReciprocal
from crowdkit.challenge.controllers.rvo import ReciprocalVelocityObstacle
from crowdkit.challenge.controllers.sarl import SARL
from crowdkit.challenge.controllers.sf import SocialForce
from crowdkit.challenge.controllers.straight import StraightToGoal
from crowdkit.errors import InputError

CONTROLLERS = {"straight": StraightToGoal, "dwa": DynamicWindow, "rvo": ReciprocalVelocityObstacle,
               "orca": OptimalReciprocal, "sf": SocialForce, "sarl": SARL}


def _split(entry) -> tuple[str, dict]:
    """(name or path, parameters) of an entry."""
    if isinstance(entry, Mapping):
        params = dict(entry)
        name = params.pop("controller", None)
        if not isinstance(name, str):
            raise InputError(f"controller entry {dict(entry)!r} needs a 'controller' key (a name "
                             "or 'package.module:Class')", argument="controllers")
        return name, params
    if not isinstance(entry, str):
        raise InputError(f"a controller entry is a name, 'package.module:Class' or a mapping, got "
                         f"{entry!r}", argument="controllers")
    return entry, {}


def controller_class(name: str) -> type[Controller]:
    """The class of a built-in name or of an import path ``package.module:Class``."""
    if name in CONTROLLERS:
        return CONTROLLERS[name]
    if ":" not in name:
        raise InputError(f"unknown controller {name!r}; known: {sorted(CONTROLLERS)}, or "
                         "'package.module:Class'", argument="controllers")
    module, _, attr = name.partition(":")
    try:
        obj = importlib.import_module(module)
    except ImportError as exc:
        raise InputError(f"controller {name!r}: cannot import module {module!r} ({exc})",
                         argument="controllers") from None
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise InputError(f"controller {name!r}: module {module!r} has no {attr!r}",
                             argument="controllers")
        obj = getattr(obj, part)
    if not (inspect.isclass(obj) and issubclass(obj, Controller)):
        raise InputError(f"controller {name!r} is not a crowdkit.challenge Controller subclass",
                         argument="controllers")
    return obj


def controller_source(entry) -> Path | None:
    """The source file of a user's controller class (None for a built-in one), so that a cache
    keyed on it reruns when the user edits it."""
    name, _ = _split(entry)
    if name in CONTROLLERS:
        return None
    path = inspect.getsourcefile(controller_class(name))
    return Path(path) if path else None


def make_controller(entry, **params) -> Controller:
    """A controller from an entry (the module docstring) and keyword parameters."""
    name, own = _split(entry)
    cls = controller_class(name)
    try:
        ctrl = cls(**{**own, **params})
    except TypeError as exc:
        raise InputError(f"invalid parameters for controller {name!r}: {exc}",
                         argument="controllers") from None
    if not isinstance(getattr(ctrl, "name", None), str) or not ctrl.name:
        raise InputError(f"controller {name!r} needs a non-empty str name",
                         argument="controllers")
    return ctrl
