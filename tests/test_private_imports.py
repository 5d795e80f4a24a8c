"""No module imports another package's private (``_``) module: crowdkit's feature packages,
pipelines and benchmarks use each other's public modules only (a package's own private modules
are its business)."""

from __future__ import annotations

import ast
import warnings
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHECKED = ("crowdkit", "pipelines", "benchmarks")
FILES = sorted(p for top in CHECKED for p in (ROOT / top).rglob("*.py"))


def module_name(path: Path) -> str:
    """The dotted name of a source file of the repository (a package is its ``__init__``)."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def owner(module: str) -> str:
    """The package a module belongs to: ``crowdkit.<first part>``, or the top-level folder."""
    parts = module.split(".")
    return ".".join(parts[:2]) if parts[0] == "crowdkit" and len(parts) > 1 else parts[0]


def is_module(dotted: str) -> bool:
    """Is ``dotted`` a module or package of the repository?"""
    base = ROOT.joinpath(*dotted.split("."))
    return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()


def private_part(module: str) -> str | None:
    """The module's prefix up to its first private part (``a._b`` of ``a._b.c``), or None."""
    parts = module.split(".")
    for k, part in enumerate(parts):
        if part.startswith("_") and not part.startswith("__"):
            return ".".join(parts[:k + 1])
    return None


def private_imports(source: str, module: str, *, package: bool = False) -> list[str]:
    """The private modules of other packages that ``source`` (the code of ``module``) imports."""
    here = module if package else module.rpartition(".")[0]
    imported: list[str] = []
    with warnings.catch_warnings():  # a file's own escape-sequence warnings are not ours
        warnings.simplefilter("ignore")
        tree = ast.parse(source)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: from the package ``level`` steps up
                up = here.split(".")[:len(here.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            imported.append(base)
            imported += [f"{base}.{a.name}" for a in node.names if is_module(f"{base}.{a.name}")]
    bad = []
    for name in imported:
        private = private_part(name)
        if private and owner(private) != owner(module):
            bad.append(private)
    return sorted(set(bad))


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_private_module_of_another_package(path):
    assert private_imports(path.read_text(), module_name(path),
                           package=path.name == "__init__.py") == []


def test_checker_catches_private_modules_of_other_packages():
    src = ("from crowdkit.sim._geometry import obstacle_vertices\n"
           "import crowdkit.io._common\n"
           "from crowdkit.sim.costs import _base\n"
           "from crowdkit.sim import _jit, simulation\n"
           "from crowdkit.challenge.controllers import _kernels\n"
           "from crowdkit.sim.simulation import _preferred_velocity\n"  # a name, not a module
           "def f():\n    from crowdkit.perception import _nope\n")
    assert private_imports(src, "crowdkit.challenge.episode") == [
        "crowdkit.io._common", "crowdkit.sim._geometry", "crowdkit.sim._jit",
        "crowdkit.sim.costs._base"]
    assert private_imports(src, "benchmarks.bench_sim") == [
        "crowdkit.challenge.controllers._kernels", "crowdkit.io._common",
        "crowdkit.sim._geometry", "crowdkit.sim._jit", "crowdkit.sim.costs._base"]
    # the package's own private modules, also through relative imports, are allowed
    assert private_imports("from crowdkit.sim import _jit\nfrom ._base import CostFunction\n",
                           "crowdkit.sim.costs.rvo") == []
