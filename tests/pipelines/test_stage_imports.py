"""Stages are thin: a stage module may use another stage's ``stage_name`` and the names of the
files it writes (its upper-case constants, e.g. ``TRACKS``), and nothing else of it."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

STAGES = Path(__file__).resolve().parents[2] / "pipelines" / "stages"
KINDS = sorted(p.stem for p in STAGES.glob("*.py") if p.stem != "__init__")
ALLOWED = {"stage_name"}


def allowed(name: str) -> bool:
    """``stage_name``, or an output file's name constant (upper case)."""
    return name in ALLOWED or name.isupper()


def foreign_uses(source: str, own: str) -> list[str]:
    """What a stage module ``own`` takes from other stage modules, except ALLOWED names."""
    tree = ast.parse(source)
    others = set(KINDS) - {own}
    aliases: dict[str, str] = {}      # local name -> other stage module
    bad: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            if node.module == "pipelines.stages":
                for a in node.names:
                    if a.name in others:
                        aliases[a.asname or a.name] = a.name
            elif node.module.startswith("pipelines.stages."):
                kind = node.module.split(".")[2]
                if kind in others:
                    bad += [f"{kind}.{a.name}" for a in node.names if not allowed(a.name)]
        elif isinstance(node, ast.Import):
            for a in node.names:
                parts = a.name.split(".")
                if parts[:2] == ["pipelines", "stages"] and len(parts) > 2 and parts[2] in others:
                    bad.append(f"import {a.name}")
    used_as_attribute = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                and node.value.id in aliases:
            used_as_attribute.add(id(node.value))
            if not allowed(node.attr):
                bad.append(f"{aliases[node.value.id]}.{node.attr}")
    for node in ast.walk(tree):   # the module itself handed around counts as taking all of it
        if isinstance(node, ast.Name) and node.id in aliases and id(node) not in used_as_attribute:
            bad.append(f"{aliases[node.id]} (the module)")
    return bad


@pytest.mark.parametrize("kind", KINDS)
def test_stage_takes_only_stage_names_from_other_stages(kind):
    assert foreign_uses((STAGES / f"{kind}.py").read_text(), kind) == []


def test_checker_catches_helpers_taken_from_another_stage():
    src = ("from pipelines.stages import ingest, ties as t\n"
           "from pipelines.stages.occlusion import robot_ids, stage_name\n"
           "import pipelines.stages.toy\n"
           "a = ingest.stage_name('x'); b = ingest.load(a); c = t.tie_params; f(t)\n")
    assert sorted(foreign_uses(src, "impute")) == sorted([
        "occlusion.robot_ids", "import pipelines.stages.toy", "ingest.load", "ties.tie_params",
        "ties (the module)"])
    assert foreign_uses("from pipelines.stages import ingest\nx = ingest.stage_name('a')\n",
                        "ties") == []
