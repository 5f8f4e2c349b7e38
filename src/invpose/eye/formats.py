"""Eye orientations as recording systems export them: quaternions, rotation vectors, Fick/Helmholtz angles.

Every format is turned into the package's convention (``docs/listing.md``): unit quaternions, scalar
first ``(w, x, y, z)``, **active** from the eye frame to the head frame (head frame x forward, y left,
z up; the gaze is the eye's x axis, ``q (1, 0, 0) q^-1``, ``c_s = (1, 0, 0)`` at the reference
orientation, Rosenhahn (1999), Sec. 3.2.1). Conversions go through scipy's ``Rotation`` with
``scalar_first`` given explicitly.

=============  ===========================================  ============================================
format         columns (header names, any order)            meaning
=============  ===========================================  ============================================
quaternion     ``w,x,y,z`` or ``qw,qx,qy,qz``               unit quaternion, named scalar ``w``
quaternion     ``q0,q1,q2,q3`` or no header (4 columns)     scalar first, or last with ``scalar_last``
rotvec         ``rx,ry,rz``                                 rotation vector ``theta n`` (radians, or
                                                            degrees with ``degrees=True``)
fick           ``horizontal,vertical,torsion``              degrees; ``Rz(h) Ry(v) Rx(t)``
helmholtz      ``horizontal,vertical,torsion``              degrees; ``Ry(v) Rz(h) Rx(t)``
=============  ===========================================  ============================================

An optional ``time`` (or ``timestamp``) column, in seconds, is kept in :attr:`OrientationTable.time`
(:mod:`invpose.eye.fixations` uses it); other columns are ignored. Fick and Helmholtz files carry the
same header, so the format must be named for them.
"""

from __future__ import annotations

import csv
from array import array
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from itertools import chain
from pathlib import Path
from typing import Literal, get_args

import numpy as np
from scipy.spatial.transform import Rotation

from .._files import csv_stream
from ..errors import InputError
from .listing import gimbal_to_quaternion

OrientationFormat = Literal["quaternion", "rotvec", "fick", "helmholtz"]
FORMATS: tuple[str, ...] = get_args(OrientationFormat)

#: Column sets per format; the first matching set in the header is used.
_QUAT_NAMED = (("w", "x", "y", "z"), ("qw", "qx", "qy", "qz"))
_QUAT_NUMBERED = ("q0", "q1", "q2", "q3")
_ROTVEC = ("rx", "ry", "rz")
_GIMBAL = ("horizontal", "vertical", "torsion")
_TIME = ("time", "timestamp")
#: A quaternion whose norm is further than this from 1 is an input error, not a rounding.
UNIT_TOLERANCE = 1e-2


@dataclass(frozen=True)
class OrientationTable:
    """Eye orientations read from a table (:func:`read_orientation_table`).

    Attributes
    ----------
    quaternions : ndarray of shape (n, 4)
        Unit quaternions, scalar first, eye -> head, ``w >= 0``; rows that were missing (only where
        ``allow_missing``) are NaN.
    time : ndarray of shape (n,) or None
        The ``time`` column in seconds, if the file has one.
    format : str
        One of :data:`FORMATS`.
    columns : tuple of str
        The header names used, in the order read (``()`` for a file without header).
    max_norm_error : float
        Largest ``| |q| - 1 |`` of the file's quaternions (0 for angle formats).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from invpose.eye import read_orientation_table
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "eye.csv"
    ...     _ = path.write_text("w,x,y,z\\n1,0,0,0\\n0.6,0,0,0.8\\n")
    ...     table = read_orientation_table(path)
    >>> table.format, table.columns, table.time is None, table.quaternions[1].tolist()
    ('quaternion', ('w', 'x', 'y', 'z'), True, [0.6, 0.0, 0.0, 0.8])
    """

    quaternions: np.ndarray
    time: np.ndarray | None
    format: str
    columns: tuple[str, ...]
    max_norm_error: float = 0.0


def to_quaternions(
    values: np.ndarray,
    fmt: OrientationFormat,
    *,
    scalar_last: bool = False,
    degrees: bool = False,
) -> np.ndarray:
    """Convert orientations (n, 4) or (n, 3) in ``fmt`` to unit quaternions (n, 4), scalar first.

    Parameters
    ----------
    values : ndarray of shape (n, 4) for quaternions, (n, 3) otherwise
        Quaternions in ``(w, x, y, z)`` order (``(x, y, z, w)`` with ``scalar_last``); rotation
        vectors ``(rx, ry, rz)``; or gimbal angles ``(horizontal, vertical, torsion)`` in degrees.
    fmt : {"quaternion", "rotvec", "fick", "helmholtz"}
        The format of ``values``.
    scalar_last : bool
        Quaternions only: the scalar is the last component.
    degrees : bool
        Rotation vectors only: given in degrees (gimbal angles are always degrees).

    Returns
    -------
    ndarray of shape (n, 4)
        ``w >= 0`` (scipy ``canonical=True``).

    Raises
    ------
    InputError
        Unknown format, wrong shape, non-finite values, quaternions whose norm is further than
        :data:`UNIT_TOLERANCE` from 1.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import to_quaternions
    >>> q = to_quaternions(np.array([[0.0, 0.0, 90.0]]), "rotvec", degrees=True)  # 90 degrees about z
    >>> np.allclose(q, [[np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)]])
    True
    >>> np.allclose(to_quaternions(np.array([[90.0, 0.0, 0.0]]), "fick"), q)
    True
    """
    v = np.asarray(values, dtype=float)
    width = 4 if fmt == "quaternion" else 3
    if fmt not in FORMATS:
        raise InputError(f"format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if v.ndim != 2 or v.shape[1] != width:
        raise InputError(f"{fmt} orientations must have shape (n, {width}), got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise InputError(f"{fmt} orientations contain NaN or infinite values")
    if fmt == "quaternion":
        err = np.abs(np.linalg.norm(v, axis=1) - 1.0)
        if np.any(err > UNIT_TOLERANCE):
            i = int(np.argmax(err))
            raise InputError(f"orientation {i + 1} is not a unit quaternion (norm {np.linalg.norm(v[i]):.4g})")
        r = Rotation.from_quat(v, scalar_first=not scalar_last)
    elif fmt == "rotvec":
        r = Rotation.from_rotvec(v, degrees=degrees)
    else:
        return gimbal_to_quaternion(v, fmt, degrees=True)
    return r.as_quat(canonical=True, scalar_first=True)


def detect_format(header: list[str] | tuple[str, ...]) -> OrientationFormat:
    """The orientation format that a CSV header names (lower-case names).

    Parameters
    ----------
    header : list or tuple of str
        The header's column names, lower case.

    Returns
    -------
    {"quaternion", "rotvec"}
        The format (Fick and Helmholtz angles share one header, so they are never detected).

    Raises
    ------
    InputError
        No known column set, more than one, or Fick/Helmholtz angles (the header cannot tell which).

    Examples
    --------
    >>> from invpose.eye.formats import detect_format
    >>> detect_format(["time", "qw", "qx", "qy", "qz"]), detect_format(["rx", "ry", "rz"])
    ('quaternion', 'rotvec')
    """
    h = set(header)
    found: list[OrientationFormat] = []
    if any(set(c) <= h for c in _QUAT_NAMED) or set(_QUAT_NUMBERED) <= h:
        found.append("quaternion")
    if set(_ROTVEC) <= h:
        found.append("rotvec")
    if set(_GIMBAL) <= h:
        if not found:
            raise InputError(
                "columns horizontal,vertical,torsion are Fick or Helmholtz angles: say which with --format"
            )
        found.append("fick")
    if len(found) > 1:
        raise InputError(f"the header names several orientation formats ({', '.join(found)}): choose one with --format")
    if not found:
        raise InputError(
            "the header must name w,x,y,z or qw,qx,qy,qz (quaternions), rx,ry,rz (rotation vectors) "
            "or horizontal,vertical,torsion (--format fick|helmholtz)"
        )
    return found[0]


def read_orientation_table(
    path: str | Path,
    fmt: OrientationFormat | None = None,
    *,
    scalar_last: bool = False,
    degrees: bool = False,
    allow_missing: bool = False,
) -> OrientationTable:
    """Read eye orientations from a CSV file (module docstring for the formats).

    Parameters
    ----------
    path : str or Path
        CSV with a header row (or, for quaternions, rotation vectors and angles with ``fmt`` given,
        bare numeric rows of 4 or 3 columns).
    fmt : {"quaternion", "rotvec", "fick", "helmholtz"}, optional
        Default: detected from the header (:func:`detect_format`).
    scalar_last : bool
        Quaternions: the scalar comes last. Decides for ``q0..q3`` columns and bare rows; with named
        ``w`` columns the file must agree (``w`` after ``x, y, z``).
    degrees : bool
        Rotation vectors in degrees.
    allow_missing : bool
        Rows with empty, NaN or infinite orientation entries become NaN rows instead of an error
        (blinks in a recording; :func:`invpose.eye.fixations.average_fixations` skips them).

    Raises
    ------
    InputError
        Unreadable file, missing columns, non-numbers, NaN (unless ``allow_missing``), non-unit
        quaternions, a flag that does not fit the format, no rows.

    Returns
    -------
    OrientationTable
        Unit quaternions (n, 4), the optional time column, the format and the columns read.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from invpose.eye import read_orientation_table
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "eye.csv"
    ...     _ = path.write_text("time,horizontal,vertical,torsion\\n0.0,10,5,0\\n0.004,12,5,0\\n")
    ...     table = read_orientation_table(path, "fick")
    >>> table.format, table.quaternions.shape, table.time.tolist()
    ('fick', (2, 4), [0.0, 0.004])
    """
    p = Path(path)
    rows = _rows(p)
    if fmt is not None and fmt not in FORMATS:
        raise InputError(f"--format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    head = next(rows)
    first = [c.strip().lower() for c in head]
    bare = all(_is_number(c) for c in first)
    if bare:
        fmt = fmt or ("quaternion" if len(first) == 4 else None)
        width = 4 if fmt == "quaternion" else 3
        if fmt is None or len(first) != width:
            raise InputError(f"{p} has no header: expected 4 quaternion columns, or 3 columns with --format")
        header, idx, data = (), list(range(width)), chain([head], rows)
    else:
        fmt = fmt or detect_format(first)
        header, idx = tuple(first), _columns(first, fmt, scalar_last, p)
        data = rows
    _check_flags(fmt, scalar_last, degrees)
    tcol = next((header.index(c) for c in _TIME if c in header), None)
    table = _fast_numbers(p, 0 if bare else 1, idx, tcol, len(first), head)
    if table is None:
        table = _numbers(data, idx, tcol, len(first), p, 1 if bare else 2)
    if not len(table):
        raise InputError(f"{p} has a header but no orientations")
    values = table[:, :len(idx)]
    time = None if tcol is None else table[:, -1]
    if time is not None and not np.all(np.isfinite(time)):
        raise InputError(f"{p}: the time column contains NaN or infinite values")
    ok = np.all(np.isfinite(values), axis=1)
    if not ok.all() and not allow_missing:
        raise InputError(f"{p} line {int(np.argmin(ok)) + (1 if bare else 2)}: orientation is missing, NaN or infinite")
    if not ok.any():
        raise InputError(f"{p}: no complete orientation")
    q = np.full((len(values), 4), np.nan)
    last = scalar_last and (bare or _numbered(header, fmt))  # named columns are already w first
    try:
        q[ok] = to_quaternions(values[ok], fmt, scalar_last=last, degrees=degrees)
    except InputError as exc:
        raise InputError(f"{p}: {exc}") from None
    err = float(np.max(np.abs(np.linalg.norm(values[ok], axis=1) - 1.0))) if fmt == "quaternion" else 0.0
    return OrientationTable(q, time, fmt, tuple(header[i] for i in idx) if header else (), err)


def _rows(p: Path) -> Iterator[list[str]]:
    """The file's non-blank rows, streamed (bounded, UTF-8: :func:`invpose._files.csv_stream`); the first
    is read here, so that an empty file is an error before anything else."""
    rows = (r for r in csv_stream(p) if r and any(c.strip() for c in r))
    first = next(rows, None)
    if first is None:
        raise InputError(f"{p} is empty: expected a header such as w,x,y,z")
    return chain([first], rows)


def _columns(header: list[str], fmt: str, scalar_last: bool, p: Path) -> list[int]:
    """Column indices in the order :func:`to_quaternions` expects (quaternions: ``w`` first here)."""
    if fmt == "quaternion":
        for names in _QUAT_NAMED:
            if set(names) <= set(header):
                idx = [header.index(c) for c in names]
                if scalar_last and idx[0] < max(idx[1:]):
                    raise InputError(f"{p}: --scalar-last, but column {names[0]} comes before {','.join(names[1:])}")
                return idx  # named: w first whatever the flag (the flag was checked against the file)
        names = _QUAT_NUMBERED
    else:
        names = _ROTVEC if fmt == "rotvec" else _GIMBAL
    missing = [c for c in names if c not in header]
    if missing:
        raise InputError(f"{p}: --format {fmt} needs columns {','.join(names)} (missing {','.join(missing)})")
    return [header.index(c) for c in names]


def _numbered(header: tuple[str, ...], fmt: str) -> bool:
    return fmt == "quaternion" and not any(set(c) <= set(header) for c in _QUAT_NAMED)


def _check_flags(fmt: str, scalar_last: bool, degrees: bool) -> None:
    if scalar_last and fmt != "quaternion":
        raise InputError(f"--scalar-last applies to quaternions, not to {fmt}")
    if degrees and fmt == "quaternion":
        raise InputError("--degrees applies to rotation vectors (Fick and Helmholtz angles are always degrees)")


def _fast_numbers(p: Path, skip: int, idx: list[int], tcol: int | None, width: int,
                  head: list[str]) -> np.ndarray | None:
    """The common case through numpy's C reader (``np.loadtxt``: a 120 MB table in about 2 s and a few
    MB beside the result): an all-numeric table of ``width`` columns whose header, if any, is the first
    line. None for anything else (an empty field, a text column, a row of another width, blank lines
    before the header ...): :func:`_numbers` reads those row by row and names what is wrong."""
    import warnings

    if skip:
        with open(p, newline="", encoding="utf-8-sig", errors="replace") as fh:
            if next(csv.reader([fh.readline()]), None) != head:
                return None
    cols = idx + ([] if tcol is None else [tcol])
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # loadtxt warns on a table without rows
            table = np.loadtxt(p, dtype=float, delimiter=",", skiprows=skip, ndmin=2, comments=None, quotechar='"',
                               encoding="utf-8-sig")
    except (ValueError, UserWarning, UnicodeError):
        return None
    return table[:, cols] if table.shape[1] == width and len(table) else None


def _numbers(rows: Iterable[list[str]], idx: list[int], tcol: int | None, width: int, p: Path,
             first_line: int) -> np.ndarray:
    """The orientation columns ``idx`` (and the time column ``tcol`` last) of every row as floats (n, k),
    an empty field as NaN, streamed into one float64 buffer; every row must have the header's ``width``
    fields (a row with more or fewer is a damaged file, not extra columns)."""
    cols = idx + ([] if tcol is None else [tcol])
    buf = array("d")
    nan = float("nan")
    for i, row in enumerate(rows):
        if len(row) != width:
            what = "the header" if first_line == 2 else "the first row"
            raise InputError(f"{p} line {i + first_line}: {len(row)} fields, {what} has {width}")
        try:
            buf.extend([float(row[j]) if row[j].strip() else nan for j in cols])
        except ValueError:
            bad = "orientation" if not all(_is_number(row[j]) or not row[j].strip() for j in idx) else "time"
            raise InputError(f"{p} line {i + first_line}: expected numbers in the {bad} columns") from None
    return np.frombuffer(buf, dtype=float).reshape(-1, len(cols))


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True
