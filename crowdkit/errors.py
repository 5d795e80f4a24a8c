"""Typed errors. Every error names what the user must fix: a file and line, or a key."""

from __future__ import annotations

from pathlib import Path


class CrowdkitError(Exception):
    """Base class of every error crowdkit raises on purpose."""


class TrajectoryFormatError(CrowdkitError):
    """A trajectory file that does not match its declared format."""

    def __init__(self, message: str, *, path: str | Path, line: int | None = None):
        self.path = str(path)
        self.line = line
        where = f"{self.path}:{line}" if line is not None else self.path
        super().__init__(f"{where}: {message}")


class UnitError(TrajectoryFormatError):
    """Values whose magnitude contradicts the declared unit or frame rate (e.g. cm read as m)."""


class ScenarioError(CrowdkitError):
    """A simulator scenario file (UMANS XML) that cannot be used."""

    def __init__(self, message: str, *, path: str | Path, element: str | None = None,
                 line: int | None = None):
        self.path = str(path)
        self.element = element
        self.line = line
        where = self.path + (f":{line}" if line is not None else "")
        what = f" <{element}>" if element else ""
        super().__init__(f"{where}{what}: {message}")


class ConfigError(CrowdkitError):
    """A missing or invalid configuration key."""

    def __init__(self, message: str, *, key: str):
        self.key = key
        super().__init__(f"config key '{key}': {message}")


class InputError(CrowdkitError):
    """Arguments to a library function that are invalid (NaN, unknown id, empty input).

    ``argument`` names the offending argument or dataclass field (e.g. ``"device"``,
    ``"n_hypotheses"``); the orchestration layer maps it to the config key it came from.
    """

    def __init__(self, message: str, *, argument: str | None = None):
        self.argument = argument
        super().__init__(message)
