"""Shared fixtures of the reader tests: the shipped data folder and small file writers."""

from __future__ import annotations

from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parents[2] / "datasets"


@pytest.fixture(scope="session")
def data_dir() -> Path:
    assert DATA.is_dir(), f"shipped datasets folder missing: {DATA}"
    return DATA


def write(tmp_path: Path, name: str, text: str, *, newline: str = "\n") -> Path:
    """Write ``text`` (lines joined by ``newline``) as bytes, so CRLF tests get real CRLF."""
    p = tmp_path / name
    p.write_bytes(text.replace("\n", newline).encode())
    return p
