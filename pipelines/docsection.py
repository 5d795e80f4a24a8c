"""A marked section of a markdown file, replaced by the command that computes its numbers.

A section lies between the lines ``<!-- KEY: begin -->`` and ``<!-- KEY: end -->``; the rest
of the file is kept. Benchmarks and ``pipelines.results`` write their tables this way, so that
no number a user reads in docs/ is typed by hand.
"""

from __future__ import annotations

import sys
from pathlib import Path


def markers(key: str) -> tuple[str, str]:
    return f"<!-- {key}: begin -->", f"<!-- {key}: end -->"


def replace_section(path: Path, key: str, text: str, *, heading: str | None = None) -> None:
    """Put ``text`` between ``key``'s markers in ``path``, written atomically. Without the
    markers the section is appended under ``## heading`` when one is given, else SystemExit
    names the file and the missing markers."""
    begin, end = markers(key)
    doc = path.read_text() if path.exists() else ""
    if doc.count(begin) == 1 and doc.count(end) == 1 and doc.index(begin) < doc.index(end):
        a, b = doc.index(begin) + len(begin), doc.index(end)
        doc = doc[:a] + "\n" + text.strip("\n") + "\n" + doc[b:]
    elif begin not in doc and end not in doc and heading is not None:
        doc = doc.rstrip("\n") + f"\n\n## {heading}\n\n{begin}\n{text.strip(chr(10))}\n{end}\n"
    else:
        raise SystemExit(f"{path}: needs one line {begin!r} before one line {end!r}")
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(doc)
    tmp.replace(path)


def write_command_section(path: Path, key: str, body: str, *, about: str = "",
                          argv: list[str] | None = None) -> None:
    """``body`` into ``key``'s section of ``path``, under a line naming the command that wrote it
    (the running script and its arguments ``argv``, default the command line's) and the git
    revision, then ``about`` if given."""
    from pipelines.tracking import git_revision

    script = Path(sys.argv[0])
    args = sys.argv[1:] if argv is None else argv
    command = " ".join([f"python {script.parent.name}/{script.name}", *args])
    revision = git_revision(Path(__file__).resolve().parents[1])
    replace_section(path, key, f"`{command}` (revision {revision}{'; ' + about if about else ''})"
                               f":\n\n{body}")
