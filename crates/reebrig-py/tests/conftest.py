"""Fixtures: the shared meshes and the CLI binary, for the tests that
compare with them (they fail, saying so, when either is missing)."""

import os
import shutil
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))


def _manifest_rows(d: Path):
    lines = (d / "MANIFEST.tsv").read_text().splitlines()
    header = lines[0].split("\t")
    return [dict(zip(header, l.split("\t"))) for l in lines[1:] if l.strip()]


@pytest.fixture(scope="session")
def shared_meshes() -> Path:
    """$REEBRIG_SHARED_MESHES (the folder holding MANIFEST.tsv)."""
    d = os.environ.get("REEBRIG_SHARED_MESHES")
    if not d or not (Path(d) / "MANIFEST.tsv").is_file():
        pytest.fail(
            "set REEBRIG_SHARED_MESHES to the shared mesh collection (the folder holding MANIFEST.tsv)"
        )
    return Path(d)


@pytest.fixture(scope="session")
def small_shared_meshes(shared_meshes):
    """The shared meshes with the fewest vertices (the quick ones), at
    most four, sorted by name."""
    rows = _manifest_rows(shared_meshes)
    key = "vertices" if "vertices" in rows[0] else None
    files = []
    for r in rows:
        name = r.get("file") or r.get("name")
        p = shared_meshes / name
        if not p.is_file():
            cand = sorted(shared_meshes.glob(name + ".*"))
            if not cand:
                continue
            p = cand[0]
        n = int(r[key]) if key and r.get(key, "").isdigit() else p.stat().st_size
        files.append((n, p))
    files.sort()
    return sorted(p for _, p in files[:4])


@pytest.fixture(scope="session")
def reebrig_bin() -> str:
    """The CLI: $REEBRIG_BIN, or `reebrig` on PATH."""
    b = os.environ.get("REEBRIG_BIN") or shutil.which("reebrig")
    if not b or not os.access(b, os.X_OK):
        pytest.fail("set REEBRIG_BIN to the reebrig binary (cargo build --release: target/release/reebrig)")
    return b
