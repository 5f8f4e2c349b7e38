"""Point-cloud files (private helper of :mod:`invpose.io`): ``.pcd`` (pypcd4), ``.las``/``.laz`` (laspy,
lazrs) and ``.e57`` (pye57), the readers of the ``[points]`` extra; see ``docs/io.md``.

Each returns an unweighted :class:`~invpose.density.PointSet` of the file's x, y, z (intensity, colour,
normals and the other fields are not read), after the checks of the file boundary: what a header
declares must fit in the file (uncompressed data) or stay under the ``--max-voxels`` limit (compressed
data), a reader that returns fewer points than the header declares is refused, and NaN/inf
coordinates are an error as in ``.xyz`` files.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from .._files import MAX_TEXT_BYTES, check_declared_bytes, check_voxels
from ._base import points
from ..density import PointSet
from ..errors import InputError, MissingExtraError

POINTS_EXTRA = "pip install 'invpose[points]'"
#: Largest ratio of LZF-decompressed to compressed bytes accepted in a binary_compressed ``.pcd`` (LZF
#: itself cannot exceed about 88: a 264-byte back-reference costs 3 bytes).
MAX_LZF_RATIO = 100
_PCD_HEAD_BYTES = 1 << 16


def _library(name: str, what: str) -> ModuleType:
    """Import the reader library ``name``, or a one-line error naming the ``[points]`` extra."""
    try:
        return importlib.import_module(name)
    except ImportError:
        raise MissingExtraError(f"reading {what} files needs {name}: {POINTS_EXTRA}") from None


def _bound_points(n: int) -> None:
    """Compressed data: refuse a declared point count whose coordinates exceed the ``--max-voxels`` limit."""
    try:
        check_voxels((n, 3), "the point cloud")
    except InputError:
        raise InputError(f"the header declares {n} points: {3 * n} coordinates are more than the --max-voxels "
                         "limit (--max-voxels N, or invpose._files.limits(max_voxels=N) in Python, to allow more)"
                         ) from None


def _same_count(read: int, declared: int) -> None:
    """A reader that returns fewer (or more) points than the header declares read a damaged file."""
    if read != declared:
        raise InputError(f"the header declares {declared} points, the file holds {read} (truncated or damaged)")


def _point_set(xyz: np.ndarray, signed: bool) -> PointSet:
    """The (N, 3) coordinates read as an unweighted PointSet: at least one point, all finite."""
    if len(xyz) == 0:
        raise InputError("the file holds no points")
    bad = int(np.count_nonzero(~np.isfinite(xyz).all(axis=1)))
    if bad:
        raise InputError(f"{bad} of {len(xyz)} points have NaN or infinite coordinates (an organized cloud's missing "
                         "returns?): keep the finite rows, e.g. pts[np.isfinite(pts).all(axis=1)], and pass the array")
    return points(np.ascontiguousarray(xyz, dtype=float), None, signed)


# ------------------------------------------------------------------------------------------------ PCD


def _pcd_header(p: Path) -> tuple[list[str], int]:
    """The header lines of a ``.pcd`` file (comments and blank lines left out) and the offset of its data."""
    with open(p, "rb") as f:
        head = f.read(_PCD_HEAD_BYTES)
    lines, offset = [], 0
    for raw in head.splitlines(keepends=True):
        offset += len(raw)
        if not raw.endswith((b"\n", b"\r")):
            break  # the last, incomplete line of the block read
        line = raw.decode("ascii", errors="replace").strip()
        if not line or line.startswith("#"):
            continue
        lines.append(line)
        if line.upper().startswith("DATA"):
            return lines, offset
    raise InputError("not a PCD file (no DATA line in its header)")


def read_pcd(p: Path, *, signed: bool, **_: Any) -> PointSet:
    """A ``.pcd`` file (PCL's point cloud data, ``DATA ascii``, ``binary`` or ``binary_compressed``).

    The ``x``, ``y``, ``z`` fields (any PCL float or integer type) as an unweighted PointSet; the
    ``VIEWPOINT`` (the sensor's pose, which PCL does not apply to the points either) is not applied.
    """
    pypcd4 = _library("pypcd4", ".pcd")
    lines, offset = _pcd_header(p)
    meta = pypcd4.MetaData.parse_header(lines)
    missing = [c for c in "xyz" if c not in meta.fields]
    if missing:
        raise InputError(f"the PCD has no {', '.join(missing)} field (fields: {' '.join(meta.fields)})")
    if any(meta.count[meta.fields.index(c)] != 1 for c in "xyz"):
        raise InputError("the PCD's x, y, z fields must have COUNT 1")
    n = int(meta.points)
    if meta.width * meta.height != n:
        raise InputError(f"the header's WIDTH x HEIGHT = {meta.width} x {meta.height} is not its POINTS {n} (damaged)")
    itemsize = meta.build_dtype().itemsize
    encoding = meta.data.value
    if encoding == "ascii":
        size = p.stat().st_size
        if size > MAX_TEXT_BYTES:
            raise InputError(f"{size} bytes is larger than the {MAX_TEXT_BYTES >> 20} MiB limit for text inputs")
    elif encoding == "binary":
        check_declared_bytes(n * itemsize, offset, p)
    elif n:
        with open(p, "rb") as f:
            f.seek(offset)
            sizes = f.read(8)
        if len(sizes) < 8:
            raise InputError("the compressed data's sizes are missing (truncated)")
        packed, unpacked = (int.from_bytes(sizes[i:i + 4], "little") for i in (0, 4))
        check_declared_bytes(packed, offset + 8, p)
        if unpacked != n * itemsize:
            raise InputError(f"the header declares {n} points ({n * itemsize} bytes), the compressed data "
                             f"{unpacked} bytes (damaged)")
        if unpacked > MAX_LZF_RATIO * packed + 1024:
            raise InputError(f"{packed} compressed bytes cannot hold the {unpacked} bytes declared (damaged)")
        _bound_points(n)
    cloud = pypcd4.PointCloud.from_path(p)
    data = cloud.pc_data
    _same_count(len(data), n)
    return _point_set(np.column_stack([np.asarray(data[c], dtype=float) for c in "xyz"]), signed)


# ------------------------------------------------------------------------------------------------ LAS


def read_las(p: Path, *, signed: bool, **_: Any) -> PointSet:
    """A ``.las`` or ``.laz`` file (ASPRS LAS 1.0-1.4; LAZ through lazrs): the scaled coordinates.

    laspy's ``x, y, z`` are the stored integers times the header's scale plus its offset. Points whose
    *withheld* flag is set are left out (the LAS specification: "to be considered deleted"); every
    other point is kept whatever its classification.
    """
    laspy = _library("laspy", ".las/.laz")
    with laspy.open(p) as reader:
        header = reader.header
        n = int(header.point_count)
        if header.are_points_compressed:
            if not laspy.LazBackend.detect_available():
                raise MissingExtraError(f"reading compressed LAS (.laz) needs lazrs: {POINTS_EXTRA}")
            _bound_points(n)
        else:
            check_declared_bytes(n * header.point_format.size, int(header.offset_to_point_data), p)
        las = reader.read()
    _same_count(len(las.points), n)
    keep = ~np.asarray(las.withheld, dtype=bool)
    if n and not keep.any():
        raise InputError(f"all {n} points are flagged withheld (deleted)")
    return _point_set(np.column_stack([np.asarray(las.x), np.asarray(las.y), np.asarray(las.z)])[keep], signed)


# ------------------------------------------------------------------------------------------------ E57


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """libE57 (inside pye57) prints a many-line report of each exception on the process's stdout: keep it
    off the CLI's output (one JSON object on stdout, one line on stderr); the exception itself still rises."""
    try:
        sys.stdout.flush()
        saved = os.dup(1)
    except (OSError, ValueError):  # no file descriptor 1 (an embedded interpreter): nothing to quiet
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def read_e57(p: Path, *, signed: bool, **_: Any) -> PointSet:
    """An ASTM E57 file: every scan's points in the file's world frame (each scan's pose applied),
    concatenated; points whose invalid state is set (no return, direction only) are left out by pye57.
    Cartesian and spherical scans are read (pye57 converts spherical coordinates)."""
    pye57 = _library("pye57", ".e57")
    try:
        with _quiet_stdout():
            e57 = pye57.E57(str(p))
            try:
                counts = [int(e57.get_header(i).point_count) for i in range(e57.scan_count)]
                if not counts:
                    raise InputError("the file holds no scans")
                _bound_points(sum(counts))
                scans = [e57.read_scan(i, ignore_missing_fields=True, transform=True) for i in range(len(counts))]
            finally:
                e57.close()
    except Exception as exc:
        if not type(exc).__module__.startswith("pye57"):
            raise
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]  # libE57 appends its debug report
        raise InputError(f"cannot read as E57 ({first})") from None
    xyz = np.concatenate([np.column_stack([s["cartesianX"], s["cartesianY"], s["cartesianZ"]]) for s in scans])
    return _point_set(xyz, signed)
