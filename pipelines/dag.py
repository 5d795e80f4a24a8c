"""The stage graph: cache keys, atomic outputs, resume.

A :class:`Stage` declares its inputs (names of earlier stages), its parameters (a plain,
JSON-serialisable config subtree), the raw files it reads and the code it depends on.
Its cache key is the sha256 of

    stage code version (code of its module and of the ``code`` modules it names,
                        docstrings and comments left out)
    + resolved params + content hashes of its input stages' outputs and of its raw files.

A long stage (training) keeps resumable state in ``ctx.work_dir`` =
``<cache_dir>/<stage>/.work-<key>/``, which survives a failure or a kill of that key and is
removed once the stage commits. Outputs are written into ``<cache_dir>/<stage>/.tmp-<key>-<pid>/``
and renamed to ``<cache_dir>/<stage>/<key>/`` only when complete, together with ``manifest.json``
(key, input and output hashes, metrics, MLflow run id). A rerun verifies the manifest's output
hashes (not just the folder's existence), skips every stage whose key is unchanged and resumes
at the first missing one. Parallel jobs may share the cache: a job that finds the key already
committed keeps that entry (another job may be reading it) and discards its own copy. A failing
or interrupted stage leaves nothing behind but its temporary folder, which the next run
removes. Nothing is pickled: stages write Parquet, JSON, npz, PNG or torch state_dicts.
"""

from __future__ import annotations

import ast
import errno
import hashlib
import importlib.util
import json
import os
import shutil
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from crowdkit.errors import CrowdkitError

MANIFEST = "manifest.json"
FIGURES = "figures"
_COMMIT_TRIES = 5


class StageError(CrowdkitError):
    """A stage graph that cannot run (unknown input, cycle, duplicate name)."""


@dataclass(frozen=True)
class Stage:
    """One node of the graph. ``run(ctx)`` writes into ``ctx.out_dir`` and returns metrics."""

    name: str
    run: Callable[[StageContext], Mapping[str, float]]
    params: Mapping[str, Any] = field(default_factory=dict)
    inputs: Mapping[str, str] = field(default_factory=dict)
    files: tuple[Path, ...] = ()
    code: tuple[str, ...] = ()
    tags: Mapping[str, str] = field(default_factory=dict)


@dataclass
class StageContext:
    """What a running stage sees: its params, its inputs' folders, the folder to write into."""

    name: str
    params: Mapping[str, Any]
    out_dir: Path
    input_dirs: Mapping[str, Path]
    files: tuple[Path, ...]
    work_dir: Path | None = None  # survives failures of this key (checkpoints); removed on commit
    log_step: Callable[[str, float, int], None] = lambda name, value, step: None

    def input(self, name: str) -> Path:
        return self.input_dirs[name]

    def save_figure(self, fig, filename: str) -> Path:
        """Save a matplotlib figure as PNG under ``figures/`` (metadata
        stripped: reproducible bytes)."""
        import matplotlib.pyplot as plt

        path = self.out_dir / FIGURES / filename
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=110, metadata={"Software": None})
        plt.close(fig)
        return path

    def save_json(self, obj: Any, filename: str) -> Path:
        path = self.out_dir / filename
        path.write_text(json.dumps(obj, indent=2, sort_keys=True, default=_json_default) + "\n")
        return path


@dataclass(frozen=True)
class StageResult:
    name: str
    key: str
    out_dir: Path
    cached: bool
    metrics: Mapping[str, float]
    seconds: float
    run_id: str | None = None  # the MLflow run holding the outputs' artifacts


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: Path, _chunk: int = 1 << 20) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(_chunk):
            h.update(block)
    return h.hexdigest()


def _json_default(obj: Any) -> Any:
    if hasattr(obj, "item"):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON-serialisable: {type(obj).__name__}")


def canonical_json(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=_json_default)


_code_cache: dict[str, str] = {}


def code_digest(source: bytes | str) -> str:
    """sha256 of a module's code: its syntax tree without docstrings (comments and layout are
    not in the tree), so editing documentation does not invalidate the stages that use it."""
    tree = ast.parse(source)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
            and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    return sha256_bytes(ast.dump(tree).encode())


def code_hash(module_names: tuple[str, ...]) -> str:
    """sha256 over the code (:func:`code_digest`) of modules (a
    package counts all its .py files)."""
    h = hashlib.sha256()
    for name in sorted(set(module_names)):
        if name not in _code_cache:
            spec = importlib.util.find_spec(name)
            if spec is None or spec.origin is None:
                raise StageError(f"code module '{name}' not found")
            origin = Path(spec.origin)
            files = (sorted(origin.parent.rglob("*.py")) if origin.name == "__init__.py"
                     else [origin])
            hm = hashlib.sha256()
            for f in files:
                hm.update(f.relative_to(origin.parent).as_posix().encode())
                hm.update(code_digest(f.read_bytes()).encode())
            _code_cache[name] = hm.hexdigest()
        h.update(name.encode())
        h.update(_code_cache[name].encode())
    return h.hexdigest()


def output_hashes(folder: Path) -> dict[str, str]:
    """sha256 of every file below ``folder`` except the manifest, keyed by relative path."""
    return {
        p.relative_to(folder).as_posix(): sha256_file(p)
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name != MANIFEST
    }


def topological_order(stages: list[Stage]) -> list[Stage]:
    by_name: dict[str, Stage] = {}
    for s in stages:
        if s.name in by_name:
            raise StageError(f"duplicate stage name '{s.name}'")
        by_name[s.name] = s
    order: list[Stage] = []
    state: dict[str, int] = {}

    def visit(s: Stage, path: tuple[str, ...]) -> None:
        if state.get(s.name) == 2:
            return
        if state.get(s.name) == 1:
            raise StageError(f"cycle in stage graph: {' -> '.join(path + (s.name,))}")
        state[s.name] = 1
        for dep in s.inputs.values():
            if dep not in by_name:
                raise StageError(f"stage '{s.name}' needs unknown stage '{dep}'")
            visit(by_name[dep], path + (s.name,))
        state[s.name] = 2
        order.append(s)

    for s in stages:
        visit(s, ())
    return order


class Runner:
    """Runs stages in dependency order against one cache folder.

    ``tracker`` (optional) is notified around each stage: ``tracker.stage(stage, key, cached,
    source_run=...)`` must be a context manager whose value has ``log(metrics, out_dir)``,
    ``run_id`` and ``artifact_run_id`` (for a cache hit: the run holding its artifacts).
    """

    def __init__(self, cache_dir: Path, *, force: bool = False, tracker=None, echo=print):
        self.cache_dir = Path(cache_dir)
        self.force = force
        self.tracker = tracker
        self.echo = echo
        self.results: dict[str, StageResult] = {}

    # -- keys -----------------------------------------------------------------------------
    def key_of(self, stage: Stage, input_keys: Mapping[str, str]) -> str:
        module = getattr(stage.run, "__module__", "")
        payload = {
            "stage": stage.name,
            "code": code_hash(tuple(stage.code) + ((module,) if module else ())),
            "params": json.loads(canonical_json(stage.params)),
            "inputs": dict(sorted(input_keys.items())),
            "files": [sha256_file(Path(f)) for f in stage.files],
        }
        return sha256_bytes(canonical_json(payload).encode())[:20]

    def stage_dir(self, stage: Stage, key: str) -> Path:
        return self.cache_dir / stage.name / key

    # -- cache ----------------------------------------------------------------------------
    def load_manifest(self, folder: Path) -> dict | None:
        """The manifest of a complete cache entry whose files still hash as recorded, else None."""
        path = folder / MANIFEST
        if not path.is_file():
            return None
        try:
            manifest = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            return None
        if output_hashes(folder) != manifest.get("outputs"):
            return None
        return manifest

    def _input_content_key(self, name: str) -> str:
        """What a downstream key depends on: the content of an upstream stage's outputs."""
        res = self.results[name]
        manifest = json.loads((res.out_dir / MANIFEST).read_text())
        return sha256_bytes(canonical_json(manifest["outputs"]).encode())[:20]

    # -- running --------------------------------------------------------------------------
    def plan(self, stages: list[Stage]) -> list[tuple[Stage, str | None, bool]]:
        """(stage, key, cached) in run order, without running anything (``dag.dry_run``).

        A stage downstream of one that is not cached has no key yet (its inputs' content is
        unknown until they run): key None, cached False.
        """
        rows: list[tuple[Stage, str | None, bool]] = []
        known: dict[str, str | None] = {}
        for stage in topological_order(stages):
            deps = {k: known.get(v) for k, v in stage.inputs.items()}
            if any(v is None for v in deps.values()):
                known[stage.name] = None
                rows.append((stage, None, False))
                continue
            key = self.key_of(stage, deps)  # type: ignore[arg-type]
            manifest = self.load_manifest(self.stage_dir(stage, key))
            cached = manifest is not None and not self.force
            known[stage.name] = (
                sha256_bytes(canonical_json(manifest["outputs"]).encode())[:20] if cached else None
            )
            rows.append((stage, key, cached))
        return rows

    def run(self, stages: list[Stage]) -> dict[str, StageResult]:
        for stage in topological_order(stages):
            self.results[stage.name] = self._run_one(stage)
        return self.results

    def _run_one(self, stage: Stage) -> StageResult:
        input_keys = {k: self._input_content_key(v) for k, v in stage.inputs.items()}
        key = self.key_of(stage, input_keys)
        final = self.stage_dir(stage, key)
        start = time.perf_counter()
        manifest = None if self.force else self.load_manifest(final)
        if manifest is not None:
            self.echo(f"[cached] {stage.name} ({key})")
            run_id = self._track(stage, key, metrics=manifest["metrics"], out_dir=final,
                                 source_run=manifest.get("mlflow_run_id"))
            return StageResult(stage.name, key, final, True, manifest["metrics"],
                               time.perf_counter() - start, run_id)

        self.echo(f"[run]    {stage.name} ({key})")
        final.parent.mkdir(parents=True, exist_ok=True)
        self._remove_stale_temporaries(final.parent)
        tmp = final.parent / f".tmp-{key}-{os.getpid()}"
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir()
        ctx = StageContext(
            name=stage.name,
            params=stage.params,
            out_dir=tmp,
            input_dirs={k: self.results[v].out_dir for k, v in stage.inputs.items()},
            files=tuple(Path(f) for f in stage.files),
            work_dir=final.parent / f".work-{key}",
        )
        try:
            with self._tracked(stage, key) as tracked:
                ctx.log_step = tracked.log_step
                metrics = {k: float(v) for k, v in dict(stage.run(ctx) or {}).items()}
                tracked.log(metrics, tmp)
                manifest = {
                    "stage": stage.name,
                    "key": key,
                    "inputs": input_keys,
                    "files": {Path(f).name: sha256_file(Path(f)) for f in stage.files},
                    "outputs": output_hashes(tmp),
                    "metrics": metrics,
                    "mlflow_run_id": tracked.run_id,
                }
                (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
                self._commit(tmp, final)
            shutil.rmtree(ctx.work_dir, ignore_errors=True)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        return StageResult(stage.name, key, final, False, metrics, time.perf_counter() - start,
                           manifest["mlflow_run_id"])

    def _commit(self, tmp: Path, final: Path) -> None:
        """Rename ``tmp`` to ``final`` (atomic). When ``final`` exists, re-check it: an entry
        that verifies (a concurrent job committed the same key first, and may be reading it)
        is kept and ``tmp`` discarded; one that does not is renamed aside, then removed, and
        the rename retried. A valid entry is never deleted."""
        for _ in range(_COMMIT_TRIES):
            try:
                os.rename(tmp, final)
                return
            except OSError as exc:
                if exc.errno not in (errno.EEXIST, errno.ENOTEMPTY):
                    raise
            if self.load_manifest(final) is not None:
                shutil.rmtree(tmp, ignore_errors=True)
                return
            aside = final.parent / f".tmp-stale-{final.name}-{os.getpid()}"
            try:
                os.rename(final, aside)
            except FileNotFoundError:  # moved aside by a concurrent job already
                continue
            shutil.rmtree(aside, ignore_errors=True)
        raise StageError(f"cannot commit {final}: it keeps being replaced by invalid entries")

    @staticmethod
    def _remove_stale_temporaries(folder: Path) -> None:
        for tmp in folder.glob(".tmp-*"):
            pid = tmp.name.rsplit("-", 1)[-1]
            if pid.isdigit() and _pid_alive(int(pid)) and int(pid) != os.getpid():
                continue
            shutil.rmtree(tmp, ignore_errors=True)

    # -- tracking glue --------------------------------------------------------------------
    def _tracked(self, stage: Stage, key: str):
        if self.tracker is None:
            return _NullTracked()
        return self.tracker.stage(stage, key, cached=False)

    def _track(self, stage: Stage, key: str, *, metrics, out_dir: Path,
               source_run: str | None) -> str | None:
        """Track a cache hit; returns the run that holds its artifacts."""
        if self.tracker is None:
            return source_run
        with self.tracker.stage(stage, key, cached=True, source_run=source_run) as tracked:
            tracked.log(metrics, out_dir)
        return tracked.artifact_run_id


class _NullTracked:
    run_id = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def log(self, metrics, out_dir) -> None:
        pass

    def log_step(self, name, value, step) -> None:
        pass


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
