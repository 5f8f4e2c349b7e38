"""Loaders: files -> :mod:`invpose.density` objects in world coordinates, and 2-D images -> arrays.

Formats and their world coordinates (see ``docs/io.md``):

* ``.nii`` / ``.nii.gz`` (nibabel): a :class:`Volume` with the file's affine (voxel index (i, j, k) =
  array axes (0, 1, 2) -> world mm). The data keep their stored dtype (float32 stays float32, memory
  mapped for an uncompressed ``.nii``); scaled integer data come as float32 (<= 16-bit) or float64.
* ``.npy``: a 3-D array is a Volume with ``affine = diag(spacing, 1)`` (identity by default); an (N, 3)
  array is a :class:`PointSet`, an (N, 4) array a PointSet with weights in the last column.
* ``.npz``: one array (as ``.npy``), or ``volume``/``data`` (+ optional ``affine`` (4, 4) or
  ``spacing`` (3,)), or ``points`` (+ optional ``weights``).
* ``.tif`` / ``.tiff`` (tifffile): a (page, row, column) stack, world ``(x, y, z) = (column, row, page)
  * spacing``, i.e. an axis-permuting affine (determinant < 0).
* ``.stl`` ``.ply`` ``.obj`` ``.off`` ``.glb`` ``.gltf`` (trimesh): a :class:`Mesh` (scenes are
  concatenated with their transforms); a ``.ply`` without faces is a PointSet.
* ``.xyz`` (whitespace ``x y z [w]``), ``.csv`` (header ``x,y,z[,w]`` or none): a PointSet.

Volume files larger than :data:`LAZY_BYTES` (``.npy``, uncompressed ``.nii``, TIFF) are read lazily:
the Volume's data is a dask array read slab by slab when used (``load(lazy=...)``, ``docs/scale.md``).

Every failure is an :class:`~invpose.errors.InputError` whose one-line message starts with the path.
Input files are opened read-only and never written.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from .density import Density, PointSet, Volume, affine_from_spacing, as_density
from .errors import InputError

__all__ = ["load", "load_image", "tiff_affine", "VOLUME_SUFFIXES", "MESH_SUFFIXES", "POINT_SUFFIXES", "IMAGE_SUFFIXES",
           "LAZY_BYTES"]

VOLUME_SUFFIXES = (".nii", ".nii.gz", ".npy", ".npz", ".tif", ".tiff")
MESH_SUFFIXES = (".stl", ".ply", ".obj", ".off", ".glb", ".gltf")
POINT_SUFFIXES = (".xyz", ".csv")
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp")
_MODES = ("auto", "solid", "surface", "points")
# Rec. 709 luma, as skimage.color.rgb2gray
_LUMA = np.array([0.2125, 0.7154, 0.0721])


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


@contextlib.contextmanager
def _reading(path: Path, what: str) -> Iterator[None]:
    """Turn every failure inside into ``InputError("<path>: ...")`` (one line)."""
    try:
        yield
    except InputError as exc:
        msg = _one_line(str(exc))
        raise InputError(msg if msg.startswith(str(path)) else f"{path}: {msg}") from None
    except MemoryError:
        raise
    except Exception as exc:  # third-party readers raise anything on a damaged file
        detail = _one_line(str(exc)) or type(exc).__name__
        raise InputError(f"{path}: cannot read as {what} ({detail[:200]})") from None


def _suffix(path: Path) -> str:
    name = path.name.lower()
    return ".nii.gz" if name.endswith(".nii.gz") else path.suffix.lower()


def _existing_file(path: str | os.PathLike[str]) -> Path:
    p = Path(path)
    if not p.exists():
        raise InputError(f"{p}: no such file")
    if not p.is_file():
        raise InputError(f"{p}: not a regular file")
    if not os.access(p, os.R_OK):
        raise InputError(f"{p}: permission denied")
    if p.stat().st_size == 0:
        raise InputError(f"{p}: the file is empty (0 bytes)")
    return p


def load(
    path: str | os.PathLike[str],
    *,
    mode: str = "auto",
    spacing: Any = None,
    force: bool = False,
    signed: bool = False,
    lazy: bool | None = None,
) -> Density:
    """Read an object file as a :class:`Volume`, :class:`Mesh` or :class:`PointSet`.

    Parameters
    ----------
    path : str or path-like
        The file; its (case-insensitive) extension picks the reader, see the module docstring.
    mode : {"auto", "solid", "surface", "points"}
        Density of a mesh (:func:`invpose.density.as_density`): ``"auto"`` is solid for a watertight
        mesh, surface otherwise; ``"solid"`` on an open mesh is an error unless ``force``; ``"points"``
        takes the vertices. Volumes and point sets accept only ``"auto"`` (and ``"points"`` for points).
    spacing : float or (3,) floats, optional
        Voxel size in world (x, y, z) order for ``.npy``/``.npz``/TIFF volumes (1 by default). NIfTI
        files carry their own affine, so a spacing there is an error.
    force : bool
        Allow ``mode="solid"`` on a non-watertight mesh.
    signed : bool
        Allow negative voxel values / point weights.
    lazy : bool, optional
        Volumes in ``.npy``, uncompressed ``.nii`` and TIFF stacks only: ``True`` gives a Volume whose
        ``data`` is a dask array read from the file slab by slab when it is used (out of core; moments
        go chunk by chunk, :mod:`invpose.moments.chunked`; the NaN / negative / empty checks then
        happen when the moments are computed). ``None`` (default): lazy when the file is larger than
        :data:`LAZY_BYTES` and dask is installed. ``False``: read (or memory-map) now.

    Returns
    -------
    Volume, Mesh or PointSet

    Raises
    ------
    InputError
        Missing or unreadable file, unknown extension, NaN/inf, empty object, wrong dimensions, a mode
        or spacing that does not apply; the one-line message names the file.
    """
    if mode not in _MODES:
        raise InputError(f"{path}: unknown mode {mode!r}: use auto, solid, surface or points")
    p = _existing_file(path)
    suffix = _suffix(p)
    readers = {
        ".nii": _read_nifti,
        ".nii.gz": _read_nifti,
        ".npy": _read_npy,
        ".npz": _read_npz,
        ".tif": _read_tiff,
        ".tiff": _read_tiff,
        ".xyz": _read_xyz,
        ".csv": _read_csv,
        **{s: _read_mesh for s in MESH_SUFFIXES},
    }
    if suffix not in readers:
        known = ", ".join(VOLUME_SUFFIXES + MESH_SUFFIXES + POINT_SUFFIXES)
        raise InputError(f"{p}: unknown file type {suffix or '(no extension)'!r}; known: {known}")
    with _reading(p, suffix.lstrip(".").upper()):
        obj = None
        if suffix in _LAZY_SUFFIXES and _want_lazy(p, lazy):
            obj = _read_lazy(p, suffix, spacing=spacing, signed=signed)
        if obj is None:
            obj = readers[suffix](p, mode=mode, spacing=spacing, force=force, signed=signed)
        if isinstance(obj, Volume) and mode != "auto":
            raise InputError(f"mode {mode!r} applies to meshes and point sets, not to a volume")
        if isinstance(obj, PointSet) and mode not in ("auto", "points"):
            raise InputError(f"mode {mode!r} applies to meshes; this file holds a point set")
        if spacing is not None and not isinstance(obj, Volume):
            raise InputError("spacing applies to voxel volumes only")
        return obj


# ------------------------------------------------------------------------------------------ arrays


def _real_array(arr: Any, what: str) -> np.ndarray:
    if not isinstance(arr, np.ndarray):
        raise InputError(f"{what} is not an array")
    if arr.dtype.kind not in "biuf":
        raise InputError(f"{what} has dtype {arr.dtype}; expected real numbers")
    return arr


def _volume(data: np.ndarray, affine: np.ndarray, signed: bool) -> Volume:
    data = _real_array(data, "the volume")
    if data.ndim != 3:
        raise InputError(f"expected a 3-D volume, got an array of shape {data.shape}")
    return Volume(data, affine=affine, signed=signed)


def _points(arr: np.ndarray, weights: Any, signed: bool) -> PointSet:
    arr = _real_array(arr, "the points")
    if arr.ndim != 2 or arr.shape[1] not in (3, 4):
        raise InputError(f"points must have shape (N, 3) or (N, 4) (x, y, z, weight), got {arr.shape}")
    if arr.shape[1] == 4:
        if weights is not None:
            raise InputError("points have a weight column and separate weights: give one")
        weights = arr[:, 3]
    if weights is not None:
        weights = _real_array(np.asarray(weights), "the weights")
    return PointSet(arr[:, :3], weights, signed=signed)


def _from_array(arr: np.ndarray, spacing: Any, signed: bool) -> Density:
    """An array as the ``.npy`` convention reads it: 3-D -> Volume, (N, 3|4) -> PointSet."""
    if arr.ndim == 3:
        return _volume(arr, affine_from_spacing(spacing), signed)
    if arr.ndim == 2:
        return _points(arr, None, signed)
    raise InputError(f"expected a 3-D volume or (N, 3) / (N, 4) points, got an array of shape {arr.shape}")


def _read_npy(p: Path, *, spacing: Any, signed: bool, **_: Any) -> Density:
    arr = np.load(p, mmap_mode="r", allow_pickle=False)
    return _from_array(arr, spacing, signed)


def _read_npz(p: Path, *, spacing: Any, signed: bool, **_: Any) -> Density:
    with np.load(p, allow_pickle=False) as npz:
        keys = list(npz.keys())
        if not keys:
            raise InputError("the .npz archive holds no arrays")
        if "points" in keys:
            return _points(npz["points"], npz["weights"] if "weights" in keys else None, signed)
        vol_keys = [k for k in ("volume", "data") if k in keys]
        if len(vol_keys) == 2:
            raise InputError("the .npz has both 'volume' and 'data': give one")
        if not vol_keys:
            if len(keys) != 1:
                raise InputError(f"cannot tell which array to use among {keys}: name it 'volume' or 'points'")
            return _from_array(npz[keys[0]], spacing, signed)
        data = npz[vol_keys[0]]
        if "affine" in keys and "spacing" in keys:
            raise InputError("the .npz has both 'affine' and 'spacing': give one")
        if spacing is not None and ("affine" in keys or "spacing" in keys):
            raise InputError("the .npz has its own affine/spacing; do not pass spacing too")
        if "affine" in keys:
            affine = _real_array(npz["affine"], "the affine").astype(float)
        else:
            affine = affine_from_spacing(npz["spacing"] if "spacing" in keys else spacing)
        return _volume(data, affine, signed)


def _read_nifti(p: Path, *, spacing: Any, signed: bool, **_: Any) -> Volume:
    import nibabel

    if spacing is not None:
        raise InputError("a NIfTI file has its own affine; do not pass spacing")
    img = nibabel.load(p)  # memory-maps an uncompressed .nii (copy-on-write: the file is never written)
    shape = tuple(img.shape)
    if len(shape) > 3 and all(s == 1 for s in shape[3:]):
        shape = shape[:3]
    elif len(shape) != 3:
        raise InputError(f"expected a 3-D NIfTI volume, got shape {tuple(img.shape)}")
    proxy = img.dataobj
    raw = img.get_data_dtype()
    slope, inter = getattr(proxy, "slope", 1.0), getattr(proxy, "inter", 0.0)
    unscaled = float(slope) == 1.0 and float(inter) == 0.0
    if unscaled or raw.kind not in "biuf":
        data = np.asanyarray(proxy)  # stored dtype, no float64 copy
    elif raw.itemsize <= 2 or raw == np.float32:
        data = img.get_fdata(dtype=np.float32, caching="unchanged")
    else:
        data = img.get_fdata(dtype=np.float64, caching="unchanged")
    return _volume(data.reshape(shape), np.asarray(img.affine, dtype=float), signed)


def tiff_affine(spacing: Any = None) -> np.ndarray:
    """The 4x4 affine of a TIFF stack: index (page, row, column) -> world (column, row, page) * spacing.

    Parameters
    ----------
    spacing : float or (3,) floats, optional
        ``(sx, sy, sz)``: column, row and page pitch, in world (x, y, z) order. 1 by default.
    """
    sx, sy, sz = np.diag(affine_from_spacing(spacing))[:3]
    return np.array([[0.0, 0.0, sx, 0.0], [0.0, sy, 0.0, 0.0], [sz, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def _read_tiff(p: Path, *, spacing: Any, signed: bool, **_: Any) -> Volume:
    import tifffile

    data = tifffile.imread(p)
    if data.ndim > 3:
        data = np.squeeze(data)
    if data.ndim == 2:
        raise InputError(f"a single 2-D page {data.shape} is not a 3-D stack")
    if data.ndim != 3:
        raise InputError(f"expected a 3-D (page, row, column) stack, got shape {data.shape}")
    return _volume(data, tiff_affine(spacing), signed)


# ------------------------------------------------------------------------------- lazy (out of core)

#: Volume files larger than this are read lazily (dask, slab by slab) when ``load(lazy=None)``.
LAZY_BYTES = 512 << 20
#: Bytes per lazily read chunk (whole slabs along the file's slowest axis).
LAZY_CHUNK_BYTES = 8 << 20  # measured: 8 MiB chunks as fast as 64 MiB ones (512^3 float32), less memory
_LAZY_SUFFIXES = (".npy", ".nii", ".tif", ".tiff")


def _want_lazy(p: Path, lazy: bool | None) -> bool:
    if lazy is not None:
        return bool(lazy)
    if p.stat().st_size <= LAZY_BYTES:
        return False
    try:
        import dask.array  # noqa: F401
    except ImportError:
        return False
    return True


def _read_lazy(p: Path, suffix: str, *, spacing: Any, signed: bool) -> Volume | None:
    """A dask-backed Volume, or None when the file is not a lazily readable 3-D volume."""
    try:
        from dask.base import tokenize
    except ImportError:
        raise InputError("lazy reading needs dask: pip install 'invpose[scale]'") from None

    from ._lazyio import SlabFile, lazy_array

    st = p.stat()
    name = "invpose-lazy-" + tokenize(str(p.resolve()), st.st_size, st.st_mtime_ns, suffix)
    if suffix == ".npy":
        with open(p, "rb") as f:
            version = np.lib.format.read_magic(f)
            read_header = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
            shape, fortran, dtype = read_header(f)
            offset = f.tell()
        if len(shape) != 3 or dtype.hasobject:
            return None
        _real_array(np.empty(0, dtype=dtype), "the volume")
        src = SlabFile(p, "npy", tuple(shape), dtype, 2 if fortran else 0, offset)
        data, affine = lazy_array(src, tuple(shape), dtype, src.axis, name, LAZY_CHUNK_BYTES), affine_from_spacing(spacing)
    elif suffix == ".nii":
        import nibabel

        if spacing is not None:
            raise InputError("a NIfTI file has its own affine; do not pass spacing")
        img = nibabel.load(p, mmap=False)
        shape = tuple(img.shape)
        if len(shape) > 3 and all(s == 1 for s in shape[3:]):
            return None
        if len(shape) != 3:
            raise InputError(f"expected a 3-D NIfTI volume, got shape {shape}")
        raw, proxy = img.get_data_dtype(), img.dataobj
        _real_array(np.empty(0, dtype=raw), "the volume")
        if float(getattr(proxy, "slope", 1.0)) == 1.0 and float(getattr(proxy, "inter", 0.0)) == 0.0:
            dtype = raw  # as the eager reader: stored dtype, or float32 / float64 after scaling
        else:
            dtype = np.dtype(np.float32 if raw.itemsize <= 2 or raw == np.float32 else np.float64)
        src = SlabFile(p, "nifti", shape, dtype, 2)
        data, affine = lazy_array(src, shape, dtype, 2, name, LAZY_CHUNK_BYTES), np.asarray(img.affine, dtype=float)
    else:
        import tifffile

        with tifffile.TiffFile(p) as tif:
            series = tif.series[0]
            shape, dtype, npages = tuple(series.shape), series.dtype, len(series.pages)
        if len(shape) != 3 or npages != shape[0]:
            return None  # multi-sample pages, odd layouts: the eager reader decides
        _real_array(np.empty(0, dtype=dtype), "the volume")
        src = SlabFile(p, "tiff", shape, dtype, 0)
        data, affine = lazy_array(src, shape, dtype, 0, name, LAZY_CHUNK_BYTES), tiff_affine(spacing)
    return Volume(data, affine=affine, signed=signed)


# ------------------------------------------------------------------------------------------ meshes


def _read_mesh(p: Path, *, mode: str, force: bool, **_: Any) -> Density:
    import trimesh

    # process=False first: trimesh's processing silently drops NaN/inf vertices, which must be an error
    loaded = trimesh.load(p, file_type=_suffix(p).lstrip("."), process=False)
    geoms = list(loaded.geometry.values()) if isinstance(loaded, trimesh.Scene) else [loaded]
    for g in geoms:
        if len(getattr(g, "vertices", ())) and not np.isfinite(np.asarray(g.vertices)).all():
            raise InputError("the mesh vertices contain NaN or infinite values")
    if isinstance(loaded, trimesh.Scene):
        if geoms and all(isinstance(g, trimesh.PointCloud) for g in geoms):
            loaded = trimesh.PointCloud(np.concatenate([g.vertices for g in loaded.dump()]))
        else:
            loaded = loaded.to_mesh() if geoms else trimesh.Trimesh()
    if isinstance(loaded, trimesh.Trimesh):
        loaded.process()  # merge duplicate vertices (STL stores each triangle's own), as trimesh.load does
    if isinstance(loaded, trimesh.PointCloud):
        if len(loaded.vertices) == 0:
            raise InputError("the file holds no points")
        return PointSet(np.asarray(loaded.vertices, dtype=float))
    if not isinstance(loaded, trimesh.Trimesh):
        raise InputError(f"not a triangle mesh (trimesh read a {type(loaded).__name__})")
    if len(loaded.faces) == 0:
        if len(loaded.vertices) and _suffix(p) == ".ply":
            return PointSet(np.asarray(loaded.vertices, dtype=float))
        raise InputError("the mesh has no faces")
    return as_density(loaded, mode=mode, force=force)


# -------------------------------------------------------------------------------------- point sets


def _text_rows(p: Path) -> list[tuple[int, str]]:
    """Non-empty rows with their 1-based line numbers; ``#`` starts a comment."""
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise InputError("not a text file (bytes that are not UTF-8)") from None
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


def _read_xyz(p: Path, *, signed: bool, **_: Any) -> PointSet:
    rows = _text_rows(p)
    if not rows:
        raise InputError("the point set is empty")
    arr = _parse_rows(rows, None, (3, 4))
    return _points(arr, None, signed)


def _all_numbers(fields: list[str]) -> bool:
    try:
        [float(f) for f in fields]
    except ValueError:
        return False
    return True


def _read_csv(p: Path, *, signed: bool, **_: Any) -> PointSet:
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
    return _points(cols, weights, signed)


# ------------------------------------------------------------------------------------------ images


def load_image(path: str | os.PathLike[str]) -> np.ndarray:
    """Read a 2-D image as gray float64 values (as stored: uint8 stays 0..255, not rescaled).

    Colour (RGB, RGBA) becomes Rec. 709 luminance ``0.2125 R + 0.7154 G + 0.0721 B`` (the weights of
    :func:`skimage.color.rgb2gray`); an alpha channel is dropped.

    Parameters
    ----------
    path : str or path-like
        ``.png``, ``.jpg``/``.jpeg``, ``.tif``/``.tiff`` (a single page), ``.bmp``.

    Returns
    -------
    ndarray of shape (H, W), float64
        ``image[row, column]``: x to the right (columns), y down (rows).
    """
    p = _existing_file(path)
    suffix = _suffix(p)
    if suffix not in IMAGE_SUFFIXES:
        raise InputError(f"{p}: unknown image type {suffix or '(no extension)'!r}; known: {', '.join(IMAGE_SUFFIXES)}")
    with _reading(p, "an image"):
        if suffix in (".tif", ".tiff"):
            import tifffile

            img = np.squeeze(tifffile.imread(p))
        else:
            import imageio.v3 as iio

            img = np.asarray(iio.imread(p))
        img = _real_array(img, "the image")
        if img.ndim == 3 and img.shape[-1] in (3, 4):
            img = img[..., :3].astype(float) @ _LUMA
        elif img.ndim == 3 and img.shape[-1] == 2:  # gray + alpha
            img = img[..., 0]
        if img.ndim != 2:
            raise InputError(f"expected a 2-D gray or colour image, got an array of shape {img.shape}")
        if img.size == 0:
            raise InputError("the image is empty")
        out = np.asarray(img, dtype=np.float64)
        if not np.isfinite(out).all():
            raise InputError("the image contains NaN or infinite values")
        return out
