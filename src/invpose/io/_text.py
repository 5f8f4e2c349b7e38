"""Point-set text files (private helper of :mod:`invpose.io`): ``.xyz`` and ``.csv``, see ``docs/io.md``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .._files import read_text
from ._base import points
from ..density import PointSet
from ..errors import InputError


def _text_rows(p: Path) -> list[tuple[int, str]]:
    """Non-empty rows with their 1-based line numbers; ``#`` starts a comment."""
    text = read_text(p)  # bounded, a regular file, UTF-8 (BOM accepted)
    rows = [(n, line.split("#", 1)[0].strip()) for n, line in enumerate(text.splitlines(), start=1)]
    return [(n, r) for n, r in rows if r]


def _parse_rows(rows: list[tuple[int, str]], sep: str | None, ncols: tuple[int, ...]) -> np.ndarray:
    """Parse number rows (numpy's C parser; a per-line pass only to name the first bad line)."""
    try:
        arr = np.loadtxt([r for _, r in rows], delimiter=sep, ndmin=2, dtype=float, comments=None)
        if arr.shape[1] in ncols:
            return arr
    except ValueError:
        pass
    values = []
    for n, row in rows:
        fields = row.split(sep)
        if len(fields) not in ncols:
            raise InputError(f"line {n}: expected {' or '.join(map(str, ncols))} values, got {len(fields)}")
        try:
            values.append([float(f) for f in fields])
        except ValueError:
            raise InputError(f"line {n}: not a number in {row[:60]!r}") from None
    raise InputError("the rows could not be parsed as numbers")  # pragma: no cover


def read_xyz(p: Path, *, signed: bool, **_: Any) -> PointSet:
    """Whitespace-separated ``x y z [w]`` rows; ``#`` comments."""
    rows = _text_rows(p)
    if not rows:
        raise InputError("the point set is empty")
    arr = _parse_rows(rows, None, (3, 4))
    return points(arr, None, signed)


def _all_numbers(fields: list[str]) -> bool:
    try:
        [float(f) for f in fields]
    except ValueError:
        return False
    return True


def read_csv(p: Path, *, signed: bool, **_: Any) -> PointSet:
    """Comma-separated rows, header ``x,y,z[,w]`` (any order, ``weight(s)`` for ``w``) or none."""
    rows = _text_rows(p)
    if not rows:
        raise InputError("the point set is empty")
    head_line, head_text = rows[0]
    head = [h.strip().strip('"').lower() for h in head_text.split(",")]
    if _all_numbers(head):
        if len(head) not in (3, 4):
            raise InputError(f"line {head_line}: expected 3 or 4 values (x, y, z[, w]), got {len(head)}")
        names, body = ["x", "y", "z", "w"][: len(head)], rows
    else:
        names, body = head, rows[1:]
    aliases = {"weight": "w", "weights": "w"}
    names = [aliases.get(n, n) for n in names]
    if sorted(names) not in (["x", "y", "z"], ["w", "x", "y", "z"]):
        raise InputError(f"the CSV header must be x,y,z or x,y,z,w, got {','.join(head)}")
    if not body:
        raise InputError("the point set is empty (a header and no rows)")
    arr = _parse_rows(body, ",", (len(names),))
    cols = arr[:, [names.index(c) for c in ("x", "y", "z")]]
    weights = arr[:, names.index("w")] if "w" in names else None
    return points(cols, weights, signed)
