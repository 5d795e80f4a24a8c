"""datasets/README.md lists every shipped file with its size and sha256: the copies are intact
(e.g. no CRLF -> LF normalisation by git) and nothing is shipped unlisted."""

from __future__ import annotations

import hashlib

from .conftest import DATA


def _tables() -> dict[str, tuple[int, str | None]]:
    """path -> (bytes, sha256 or None) from the README's two file tables."""
    out: dict[str, tuple[int, str | None]] = {}
    for line in (DATA / "README.md").read_text(encoding="utf-8").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if not line.startswith("| `") or len(cells) not in (5, 7):
            continue
        path = cells[0].strip("`")
        if len(cells) == 7:
            out[path] = (int(cells[5]), cells[6].strip("`"))
        else:
            out[path] = (int(cells[4]), None)
    return out


def test_readme_lists_every_shipped_file_with_its_size_and_hash():
    listed = _tables()
    shipped = {p.relative_to(DATA).as_posix() for p in DATA.rglob("*")
               if p.is_file() and p.name != "README.md"}
    assert shipped == set(listed)
    assert sum(1 for _, sha in listed.values() if sha) == 64  # trajectory files
    for rel, (size, sha) in listed.items():
        data = (DATA / rel).read_bytes()
        assert len(data) == size, rel
        if sha is not None:
            assert hashlib.sha256(data).hexdigest() == sha, rel
