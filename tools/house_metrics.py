"""Structure figures of a checkout: the before/after table of a clean-up, in one run.

Prints the largest module, the longest functions (code lines, docstring excluded), ``duplicates`` on
the package (as it is, and with docstrings stripped, so that repeated Examples setups do not count),
ruff's findings, the numpydoc coverage of the public functions (``__all__`` of the public modules:
Parameters and Returns, Examples) and the start-up of ``import invpose`` with the heavy libraries it
imports. ``duplicates`` and ruff must be on PATH (or beside the interpreter).

Run: ``python tools/house_metrics.py [ROOT]`` (the checkout, this one by default). For an older commit:
``git worktree add /tmp/old COMMIT && python tools/house_metrics.py /tmp/old``.
"""

from __future__ import annotations

import ast
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

PUBLIC = ("invpose", "invpose.rotations", "invpose.io", "invpose.datasets", "invpose.camera", "invpose.eye",
          "invpose.ga", "invpose.imaging", "invpose.moments", "invpose.objects3d", "invpose.retrieval.search",
          "invpose.background")
HEAVY = {"scipy", "trimesh", "nibabel", "kingdon", "rich", "SimpleITK", "matplotlib", "dask", "cv2", "numba", "sympy"}

COVERAGE = """
import importlib, inspect, json, sys
tot = nd = ex = 0
for name in sys.argv[1:]:
    mod = importlib.import_module(name)
    fs = [getattr(mod, n) for n in getattr(mod, "__all__", []) if inspect.isfunction(getattr(mod, n, None))]
    docs = [f.__doc__ or "" for f in fs]
    tot += len(fs)
    nd += sum("Parameters\\n" in d and "Returns\\n" in d for d in docs)
    ex += sum("Examples\\n" in d for d in docs)
print(json.dumps([tot, nd, ex]))
"""


def _docstring(node: ast.AST) -> ast.Expr | None:
    if not isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
        return None
    body = node.body
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
            and isinstance(body[0].value.value, str):
        return body[0]
    return None


def function_lengths(src: Path) -> list[tuple[int, str]]:
    """(code lines without the docstring, "module:function") of every function, longest first."""
    rows = []
    for p in src.rglob("*.py"):
        for n in ast.walk(ast.parse(p.read_text())):
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)):
                d = _docstring(n)
                length = n.end_lineno - n.lineno + 1 - (d.end_lineno - d.lineno + 1 if d else 0)
                rows.append((length, f"{p.relative_to(src)}:{n.name}"))
    return sorted(rows, reverse=True)


def strip_docstrings(src: Path, dst: Path) -> None:
    """Copy the .py files of ``src`` to ``dst`` without their docstrings."""
    for p in src.rglob("*.py"):
        text = p.read_text()
        drop: set[int] = set()
        for n in ast.walk(ast.parse(text)):
            d = _docstring(n)
            if d is not None:
                drop.update(range(d.lineno - 1, d.end_lineno))
        out = dst / p.relative_to(src)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text("\n".join(line for i, line in enumerate(text.splitlines()) if i not in drop) + "\n")


def _tool(name: str) -> str:
    return shutil.which(name) or str(Path(sys.executable).parent / name)


def _first_line(cmd: list[str], cwd: Path) -> str:
    out = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True).stdout.strip().splitlines()
    return out[0] if out else "no output"


def _median_import(module: str, env: dict[str, str], runs: int = 7) -> float:
    """Median cumulative ``-X importtime`` of ``module`` over fresh interpreters (seconds)."""
    times = []
    for _ in range(runs):
        err = subprocess.run([sys.executable, "-X", "importtime", "-c", f"import {module}"],
                             capture_output=True, text=True, env=env).stderr
        last = [line for line in err.splitlines() if line.rstrip().endswith(f"| {module}")][-1]
        times.append(int(last.split("|")[1]) / 1e6)
    return statistics.median(times)


def main() -> None:
    root = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parents[1]).resolve()
    src = root / "src" / "invpose"
    lines = {p: sum(1 for _ in p.open()) for p in src.rglob("*.py")}
    big = max(lines, key=lines.get)
    print(f"largest module: {big.relative_to(src)} {lines[big]} lines; "
          f"modules over 500 lines: {sum(v > 500 for v in lines.values())}")
    funcs = function_lengths(src)
    print("longest functions (code lines):", "; ".join(f"{n} ({k})" for k, n in funcs[:3]),
          f"| over 60: {sum(k > 60 for k, _ in funcs)}, over 40: {sum(k > 40 for k, _ in funcs)}")
    print("duplicates:", _first_line([_tool("duplicates"), "--seconds", "120"], src))
    with tempfile.TemporaryDirectory() as tmp:
        strip_docstrings(src, Path(tmp))
        print("duplicates, docstrings stripped:", _first_line([_tool("duplicates"), "--seconds", "120"], Path(tmp)))
    ruff = subprocess.run([_tool("ruff"), "check", "--output-format", "json", "--exit-zero"], cwd=root,
                          capture_output=True, text=True).stdout
    found = json.loads(ruff or "[]")
    print(f"ruff findings: {len(found)}", dict(Counter(f["code"] for f in found).most_common(6)))
    env = dict(os.environ, PYTHONPATH=str(root / "src"))
    cov = subprocess.run([sys.executable, "-c", COVERAGE, *PUBLIC], capture_output=True, text=True, env=env)
    tot, nd, ex = json.loads(cov.stdout)
    print(f"public functions: {tot}; with numpydoc Parameters and Returns: {nd}; with Examples: {ex}")
    probe = "import invpose, sys; print(sorted({m.split('.')[0] for m in sys.modules} & set(sys.argv[1:])))"
    heavy = subprocess.run([sys.executable, "-c", probe, *sorted(HEAVY)], capture_output=True, text=True,
                           env=env).stdout.strip()
    print(f"import invpose (importtime, median of 7): {_median_import('invpose', env):.3f} s; "
          f"numpy alone {_median_import('numpy', env):.3f} s; heavy libraries imported: {heavy}")


if __name__ == "__main__":
    main()
