"""The documents' worked examples run: every script in docs/examples/ and every ```python block of
docs/*.md (each in a fresh interpreter, warnings as errors, in a temporary directory)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
EXAMPLES = sorted((DOCS / "examples").glob("*.py"))
#: Blocks that show an API on the reader's own files/objects and cannot run as written; each of those
#: capabilities has a runnable script in docs/examples/ instead. A block whose first line is
#: ``# illustrative`` is skipped as well (the convention for new pages).
NOT_RUNNABLE = {
    ("io.md", 0): "loads the reader's own files (head.nii.gz, part.stl, ...): docs/examples/volumes_io.py runs",
    ("moments.md", 0): "obj is the reader's object: docs/examples/objects3d_align.py runs",
}


def _blocks() -> list[tuple[str, int, str]]:
    out = []
    for md in sorted(DOCS.glob("*.md")):
        for i, m in enumerate(re.finditer(r"^```python\n(.*?)^```", md.read_text(encoding="utf-8"), re.S | re.M)):
            out.append((md.name, i, m.group(1)))
    return out


def _run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-W", "error", *args], cwd=cwd, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_script_runs(script: Path, tmp_path: Path) -> None:
    r = _run([str(script)], tmp_path)
    assert r.returncode == 0, f"{script.name} failed:\n{r.stdout[-2000:]}\n{r.stderr[-4000:]}"


@pytest.mark.parametrize("name,index,code", _blocks(), ids=[f"{n}#{i}" for n, i, _ in _blocks()])
def test_markdown_block_runs(name: str, index: int, code: str, tmp_path: Path) -> None:
    if (name, index) in NOT_RUNNABLE:
        pytest.skip(NOT_RUNNABLE[(name, index)])
    if code.lstrip().startswith("# illustrative"):
        pytest.skip("marked illustrative")
    r = _run(["-c", code], tmp_path)
    assert r.returncode == 0, f"{name} block {index} failed:\n{r.stderr[-4000:]}"


def test_every_example_is_linked_from_the_docs() -> None:
    text = "\n".join(p.read_text(encoding="utf-8") for p in DOCS.glob("*.md"))
    assert EXAMPLES, "docs/examples/ is empty"
    missing = [p.name for p in EXAMPLES if f"examples/{p.name}" not in text]
    assert not missing, f"not linked from any docs/*.md: {missing}"
