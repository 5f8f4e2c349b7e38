"""Loaders: files and in-memory objects -> :mod:`invpose.density` objects in world coordinates, and
2-D images -> arrays.

Formats and their world coordinates (see ``docs/io.md``):

* ``.nii`` / ``.nii.gz`` / ``.mgz`` / ``.mgh`` (nibabel): a :class:`Volume` with the file's affine
  (voxel index (i, j, k) = array axes (0, 1, 2) -> world RAS mm). The data keep their stored dtype
  (float32 stays float32, memory mapped for an uncompressed ``.nii``); scaled integer data come as
  float32 (<= 16-bit) or float64.
* a directory of DICOM files (SimpleITK's series reader, else pydicom): one Volume, LPS -> RAS; one
  ``.dcm`` (multi-frame), ``.mha``/``.mhd``, ``.nrrd``/``.nhdr`` file (SimpleITK): the same.
* ``.npy``: a 3-D array is a Volume with ``affine = diag(spacing, 1)`` (identity by default); an (N, 3)
  array is a :class:`PointSet`, an (N, 4) array a PointSet with weights in the last column.
* ``.npz``: one array (as ``.npy``), or ``volume``/``data`` (+ optional ``affine`` (4, 4) or
  ``spacing`` (3,)), or ``points`` (+ optional ``weights``).
* ``.tif`` / ``.tiff`` (tifffile): a (page, row, column) stack, world ``(x, y, z) = (column, row, page)
  * spacing``, i.e. an axis-permuting affine (determinant < 0).
* ``.stl`` ``.ply`` ``.obj`` ``.off`` ``.glb`` ``.gltf`` (trimesh): a :class:`Mesh` (scenes are
  concatenated with their transforms); a ``.ply`` without faces is a PointSet.
* ``.gii`` / ``.gii.gz`` (GIfTI) and FreeSurfer surfaces (``lh.pial``, ``rh.white``, ... by name, or
  ``format="freesurfer"``), through nibabel: a Mesh in mm.
* ``.xyz`` (whitespace ``x y z [w]``), ``.csv`` (header ``x,y,z[,w]`` or none): a PointSet.

NIfTI, DICOM and TIFF volumes are scanner images (``Volume.scan``: background model on by default);
``.npy``/``.npz`` arrays are not. Volume files larger than :data:`LAZY_BYTES` (``.npy``, uncompressed
``.nii``, TIFF) are read lazily: the Volume's data is a dask array read slab by slab when used
(``load(lazy=...)``, ``docs/scale.md``). :func:`as_object` takes what users hold (paths, nibabel and
SimpleITK images, trimesh meshes, arrays); :func:`units_of` names the world units.

Every failure is an :class:`~invpose.errors.InputError` whose one-line message starts with the path.
Input files are opened read-only and never written.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from . import _medio
from ._iobase import points as _points
from ._iobase import real_array as _real_array
from ._iobase import tiff_affine
from ._iobase import volume as _volume
from ._files import check_declared_bytes, check_pixels, check_voxels, existing_input
from ._textio import read_csv, read_xyz
from .density import Density, Mesh, PointSet, Volume, affine_from_spacing, as_density
from .errors import InputError
from .errors import one_line as _one_line

__all__ = ["load", "load_image", "as_object", "units_of", "is_object_path", "tiff_affine", "VOLUME_SUFFIXES",
           "MESH_SUFFIXES", "SURFACE_SUFFIXES", "POINT_SUFFIXES", "IMAGE_SUFFIXES", "FORMATS", "LAZY_BYTES"]

VOLUME_SUFFIXES = (".nii", ".nii.gz", ".mgz", ".mgh", ".dcm", ".mha", ".mhd", ".nrrd", ".nhdr", ".npy", ".npz", ".tif",
                   ".tiff")
MESH_SUFFIXES = (".stl", ".ply", ".obj", ".off", ".glb", ".gltf")
#: Neuroimaging surfaces (nibabel); FreeSurfer surfaces are recognized by name (``lh.pial``), not suffix.
SURFACE_SUFFIXES = (".gii", ".gii.gz")
POINT_SUFFIXES = (".xyz", ".csv")
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp")
#: ``load(format=...)``: ``None`` / ``"auto"`` picks the reader from the name; the others force one.
FORMATS = ("auto", "freesurfer", "gifti", "dicom")
_MODES = ("auto", "solid", "surface", "points")
# Rec. 709 luma, as skimage.color.rgb2gray
_LUMA = np.array([0.2125, 0.7154, 0.0721])


@contextlib.contextmanager
def _reading(path: Path, what: str) -> Iterator[None]:
    """Turn every failure inside into ``InputError("<path>: ...")`` (one line)."""
    try:
        yield
    except InputError as exc:
        msg = _one_line(str(exc))
        raise InputError(msg if msg.startswith(str(path)) else f"{path}: {msg}") from None
    except MemoryError:
        raise InputError(f"{path}: not enough memory to read it as {what}") from None
    except RecursionError:
        raise InputError(f"{path}: cannot read as {what} (nested too deeply)") from None
    except Exception as exc:  # third-party readers raise anything on a damaged file
        detail = _one_line(str(exc)) or type(exc).__name__
        raise InputError(f"{path}: cannot read as {what} ({detail[:200]})") from None


def _suffix(path: Path) -> str:
    name = path.name.lower()
    for double in (".nii.gz", ".gii.gz"):
        if name.endswith(double):
            return double
    return path.suffix.lower()


def _existing(path: str | os.PathLike[str], directory: bool = False) -> Path:
    """``path`` as a readable, non-empty regular file (or, with ``directory``, a readable directory)."""
    return existing_input(path, "file_or_dir" if directory else "file")


def _reader_of(p: Path, format: str | None) -> tuple[Any, str]:
    """The reader function for ``p`` and its format's name (for error messages)."""
    if p.is_dir():
        if format not in (None, "auto", "dicom"):
            raise InputError(f"{p}: a directory is read as a DICOM series, not as {format}")
        return _medio.read_dicom_dir, "a DICOM series"
    forced = {"freesurfer": _medio.read_freesurfer, "gifti": _medio.read_gifti, "dicom": _medio.read_itk_file}
    if format not in (None, "auto"):
        return forced[format], format
    suffix = _suffix(p)
    readers = {
        **dict.fromkeys((".nii", ".nii.gz", ".mgz", ".mgh"), _medio.read_nibabel_volume),
        **dict.fromkeys((".dcm", ".mha", ".mhd", ".nrrd", ".nhdr"), _medio.read_itk_file),
        ".npy": _read_npy,
        ".npz": _read_npz,
        ".tif": _read_tiff,
        ".tiff": _read_tiff,
        ".xyz": read_xyz,
        ".csv": read_csv,
        **dict.fromkeys(SURFACE_SUFFIXES, _medio.read_gifti),
        **dict.fromkeys(MESH_SUFFIXES, _read_mesh),
    }
    if suffix in readers:
        return readers[suffix], suffix.lstrip(".").upper()
    if _medio.is_freesurfer_name(p.name):
        return _medio.read_freesurfer, "a FreeSurfer surface"
    known = ", ".join(VOLUME_SUFFIXES + MESH_SUFFIXES + SURFACE_SUFFIXES + POINT_SUFFIXES)
    raise InputError(f"{p}: unknown file type {suffix or '(no extension)'!r}; known: {known}, FreeSurfer "
                     "surfaces by name (lh.pial, rh.white, ...) or format='freesurfer', and DICOM directories")


def is_object_path(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is one object for :func:`load` by its name (``batch`` makes one row of each): a
    known suffix, a FreeSurfer surface name, or a directory holding DICOM files. A single ``.dcm`` file is
    not (it belongs to its directory's series)."""
    p = Path(path)
    if p.is_dir():
        return _medio.is_dicom_dir(p)
    name = p.name.lower()
    if name.endswith(".dcm"):
        return False
    suffixes = VOLUME_SUFFIXES + MESH_SUFFIXES + SURFACE_SUFFIXES + POINT_SUFFIXES
    return name.endswith(suffixes) or _medio.is_freesurfer_name(p.name)


def load(
    path: str | os.PathLike[str],
    *,
    mode: str = "auto",
    spacing: Any = None,
    force: bool = False,
    signed: bool = False,
    lazy: bool | None = None,
    format: str | None = None,
    background: Any = None,
    mask: Any = None,
) -> Density:
    """Read an object file (or a DICOM directory) as a :class:`Volume`, :class:`Mesh` or :class:`PointSet`.

    Parameters
    ----------
    path : str or path-like
        The file; its (case-insensitive) extension or FreeSurfer name picks the reader, see the module
        docstring. A directory is a DICOM series.
    mode : {"auto", "solid", "surface", "points"}
        Density of a mesh (:func:`invpose.density.as_density`): ``"auto"`` is solid for a watertight
        mesh, surface otherwise; ``"solid"`` on an open mesh is an error unless ``force``; ``"points"``
        takes the vertices. Volumes and point sets accept only ``"auto"`` (and ``"points"`` for points).
    spacing : float or (3,) floats, optional
        Voxel size in world (x, y, z) order for ``.npy``/``.npz``/TIFF volumes (1 by default). NIfTI,
        MGH and DICOM carry their own geometry, so a spacing there is an error.
    force : bool
        Allow ``mode="solid"`` on a non-watertight mesh.
    signed : bool
        Allow negative voxel values / point weights.
    background : None, "default", "auto", "otsu", "noise" or float
        Volumes: the background model (:func:`invpose.background.with_background`). ``None`` (default
        here): the raw values, as :func:`invpose.geometric_moments` wants them; ``"default"``: auto
        for scanner files (NIfTI, DICOM, TIFF), raw for ``.npy``/``.npz`` (what ``pose``/``align``/
        ``invariants`` apply to a path).
    mask : array_like or path, optional
        Volumes: a binary mask on the volume's own grid.
    lazy : bool, optional
        Volumes in ``.npy``, uncompressed ``.nii`` and TIFF stacks only: ``True`` gives a Volume whose
        ``data`` is a dask array read from the file slab by slab when it is used (out of core; moments
        go chunk by chunk, :mod:`invpose.moments.chunked`; the NaN / negative / empty checks then
        happen when the moments are computed). ``None`` (default): lazy when the file is larger than
        :data:`LAZY_BYTES` and dask is installed. ``False``: read (or memory-map) now.
    format : {None, "auto", "freesurfer", "gifti", "dicom"}
        Force a reader whatever the name (``"freesurfer"`` for a surface not named ``lh.*``/``rh.*``).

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
    if format not in (None, *FORMATS):
        raise InputError(f"{path}: unknown format {format!r}: use {', '.join(FORMATS)}")
    p = _existing(path, directory=format in (None, "auto", "dicom"))
    reader, what = _reader_of(p, format)
    suffix = _suffix(p)
    with _reading(p, what):
        obj = None
        if reader in (_medio.read_nibabel_volume, _read_npy, _read_tiff) and suffix in _LAZY_SUFFIXES and _want_lazy(p, lazy):
            from ._lazyio import read_lazy

            obj = read_lazy(p, suffix, spacing=spacing, signed=signed, chunk_bytes=LAZY_CHUNK_BYTES)
        if obj is None:
            obj = reader(p, mode=mode, spacing=spacing, force=force, signed=signed)
        if isinstance(obj, Volume) and mode != "auto":
            raise InputError(f"mode {mode!r} applies to meshes and point sets, not to a volume")
        if isinstance(obj, PointSet) and mode not in ("auto", "points"):
            raise InputError(f"mode {mode!r} applies to meshes; this file holds a point set")
        if spacing is not None and not isinstance(obj, Volume):
            raise InputError("spacing applies to voxel volumes only")
        return _with_model(obj, background, mask)


def _with_model(obj: Density, background: Any, mask: Any) -> Density:
    """The loaded object seen through a background model and/or a mask (volumes only)."""
    if background is None and mask is None:
        return obj
    if not isinstance(obj, Volume):
        raise InputError("a background level or a mask applies to volumes only")
    from .background import with_background

    return with_background(obj, background, None if mask is None else mask_array(mask))[0]


def mask_array(mask: Any) -> np.ndarray:
    """A mask given as a path (any volume file: its raw voxel values), a Volume or an array, as an array."""
    if isinstance(mask, (str, os.PathLike)):
        m = load(mask)
        if not isinstance(m, Volume):
            raise InputError(f"{mask}: a mask must be a volume")
        return np.asarray(m.data)
    return np.asarray(mask.data if isinstance(mask, Volume) else mask)


# ------------------------------------------------------------------------------------------ arrays


def _from_array(arr: np.ndarray, spacing: Any, signed: bool) -> Density:
    """An array as the ``.npy`` convention reads it: 3-D -> Volume, (N, 3|4) -> PointSet."""
    if arr.ndim == 3:
        return _volume(arr, affine_from_spacing(spacing), signed)
    if arr.ndim == 2:
        return _points(arr, None, signed)
    raise InputError(f"expected a 3-D volume or (N, 3) / (N, 4) points, got an array of shape {arr.shape}")


def npy_header(f: Any) -> tuple[tuple[int, ...], bool, np.dtype]:
    """``(shape, fortran_order, dtype)`` of the ``.npy`` stream ``f`` (positioned at its start), read
    without loading the data; an object dtype (pickles) is refused."""
    version = np.lib.format.read_magic(f)
    read = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}.get(version)
    if read is None:
        raise InputError(f".npy format version {version} is not supported")
    shape, fortran, dtype = read(f)
    if dtype.hasobject:
        raise InputError("the array holds Python objects (pickles are never loaded)")
    return tuple(shape), fortran, dtype


def _read_npy(p: Path, *, spacing: Any, signed: bool, **_: Any) -> Density:
    with open(p, "rb") as f:
        shape, _fortran, dtype = npy_header(f)
        offset = f.tell()
    check_declared_bytes(math.prod(shape) * dtype.itemsize, offset, p)
    arr = np.load(p, mmap_mode="r", allow_pickle=False)
    return _from_array(arr, spacing, signed)


def _read_npz(p: Path, *, spacing: Any, signed: bool, **_: Any) -> Density:
    _check_npz_members(p)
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


def _check_npz_members(p: Path) -> None:
    """Every array of an ``.npz`` within the voxel limit, from its header (before anything is inflated)."""
    import zipfile

    with zipfile.ZipFile(p) as z:
        for info in z.infolist():
            if info.filename.endswith(".npy"):
                with z.open(info) as f:
                    shape, _fortran, dtype = npy_header(f)
                check_voxels(shape, f"the array {info.filename[:-4]!r}")


def _read_tiff(p: Path, *, spacing: Any, signed: bool, **_: Any) -> Volume:
    import tifffile

    with tifffile.TiffFile(p) as tif:
        if not tif.series:
            raise InputError("the TIFF file holds no image")
        check_voxels(tif.series[0].shape, "the TIFF stack")
    data = tifffile.imread(p)
    if data.ndim > 3:
        data = np.squeeze(data)
    if data.ndim == 2:
        raise InputError(f"a single 2-D page {data.shape} is not a 3-D stack")
    if data.ndim != 3:
        raise InputError(f"expected a 3-D (page, row, column) stack, got shape {data.shape}")
    return _volume(data, tiff_affine(spacing), signed, scan=True)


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
        if _suffix(p) != ".ply":
            raise InputError("the mesh has no faces (vertices only: a point set is read from .ply only)")
        _check_ply_count(p, len(loaded.vertices))
        if len(loaded.vertices) == 0:
            raise InputError("the file holds no points")
        return PointSet(np.asarray(loaded.vertices, dtype=float))
    if not isinstance(loaded, trimesh.Trimesh):
        raise InputError(f"not a triangle mesh (trimesh read a {type(loaded).__name__})")
    if len(loaded.faces) == 0:
        if len(loaded.vertices) and _suffix(p) == ".ply":
            _check_ply_count(p, len(loaded.vertices))
            return PointSet(np.asarray(loaded.vertices, dtype=float))
        raise InputError("the mesh has no faces")
    return as_density(loaded, mode=mode, force=force)


def _check_ply_count(p: Path, n_read: int) -> None:
    """A PLY's ``element vertex N`` must be the number of vertices read (a truncated file is refused)."""
    with open(p, "rb") as f:
        head = f.read(1 << 16)
    for line in head.split(b"end_header", 1)[0].splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[:2] == [b"element", b"vertex"]:
            declared = int(parts[2]) if parts[2].isdigit() else -1
            if declared != n_read:
                raise InputError(f"the header declares {parts[2].decode(errors='replace')} vertices, the file "
                                 f"holds {n_read} (truncated or damaged)")


# ------------------------------------------------------------------------------------------ images


def load_image(path: str | os.PathLike[str], *, colour: bool = False) -> np.ndarray:
    """Read a 2-D image as gray float64 values (as stored: uint8 stays 0..255, not rescaled).

    Colour (RGB, RGBA) becomes Rec. 709 luminance ``0.2125 R + 0.7154 G + 0.0721 B`` (the weights of
    :func:`skimage.color.rgb2gray`); an alpha channel is dropped. With ``colour=True`` a colour image
    keeps all its channels, alpha included: shape (H, W, C) (what ``warp`` keeps).

    Parameters
    ----------
    path : str or path-like
        ``.png``, ``.jpg``/``.jpeg``, ``.tif``/``.tiff`` (a single page), ``.bmp``.

    Returns
    -------
    ndarray of shape (H, W) (or (H, W, C) with ``colour``), float64
        ``image[row, column]``: x to the right (columns), y down (rows).
    """
    p = _existing(path)
    suffix = _suffix(p)
    if suffix not in IMAGE_SUFFIXES:
        raise InputError(f"{p}: unknown image type {suffix or '(no extension)'!r}; known: {', '.join(IMAGE_SUFFIXES)}")
    with _reading(p, "an image"):
        _check_image_size(p, suffix)
        if suffix in (".tif", ".tiff"):
            import tifffile

            img = np.squeeze(tifffile.imread(p))
        else:
            import imageio.v3 as iio

            img = np.asarray(iio.imread(p))
        img = _real_array(img, "the image")
        keep = colour and img.ndim == 3 and img.shape[-1] in (2, 3, 4)  # (H, W, C) as stored
        if not keep and img.ndim == 3 and img.shape[-1] in (3, 4):
            img = img[..., :3].astype(float) @ _LUMA
        elif not keep and img.ndim == 3 and img.shape[-1] == 2:  # gray + alpha
            img = img[..., 0]
        if img.ndim != 2 and not keep:
            raise InputError(f"expected a 2-D gray or colour image, got an array of shape {img.shape}")
        if img.size == 0:
            raise InputError("the image is empty")
        out = np.asarray(img, dtype=np.float64)
        if not np.isfinite(out).all():
            raise InputError("the image contains NaN or infinite values")
        return out


def _check_image_size(p: Path, suffix: str) -> None:
    """Refuse an image above the pixel limit from its header, before decoding."""
    if suffix in (".tif", ".tiff"):
        import tifffile

        with tifffile.TiffFile(p) as tif:
            shape = tif.series[0].shape if tif.series else (0, 0)
        check_pixels(int(np.prod(shape[:-1])) if len(shape) > 1 else 1, shape[-1] if shape else 0)
        return
    import warnings

    from PIL import Image

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # PIL's DecompressionBombWarning: our own limit decides
        old, Image.MAX_IMAGE_PIXELS = Image.MAX_IMAGE_PIXELS, None
        try:
            with Image.open(p) as im:
                w, h = im.size
        finally:
            Image.MAX_IMAGE_PIXELS = old
    check_pixels(w, h)


# ------------------------------------------------------------------------------- in-memory objects

_ACCEPTS = ("a path (str or os.PathLike), a nibabel image (NIfTI/MGH volume or GIfTI surface), a SimpleITK "
            "image, a trimesh mesh or point cloud, an ndarray or dask array (volume (I, J, K), points (N, 3) "
            "or (N, 4)), or an invpose Volume/Mesh/PointSet")


def as_object(
    obj: Any,
    *,
    mode: str = "auto",
    spacing: Any = None,
    affine: Any = None,
    weights: Any = None,
    signed: bool = False,
    force: bool = False,
    format: str | None = None,
) -> Density:
    """Whatever a user holds -> a :class:`Volume`, :class:`Mesh` or :class:`PointSet` in world coordinates.

    Parameters
    ----------
    obj : path, nibabel image, SimpleITK image, trimesh mesh, array, or density
        * ``str`` / ``os.PathLike``: :func:`load` (``mode``, ``spacing``, ``force``, ``signed``, ``format``).
        * ``nibabel`` spatial image (``Nifti1Image``, ``Nifti2Image``, ``MGHImage``, ...): its data and
          ``affine`` (RAS mm), a scanner volume (``scan=True``); a ``GiftiImage``: its surface (Mesh in mm).
        * ``SimpleITK.Image`` (3-D, scalar): a scanner volume, LPS physical space -> RAS
          (``affine = [[F D diag(s), F o], [0, 1]]``, ``F = diag(-1, -1, 1)``), index (i, j, k).
        * trimesh ``Trimesh`` / ``PointCloud``, ndarray or dask volume (I, J, K), points (N, 3), (N, 4)
          ``x, y, z, w`` rows, or an invpose density: :func:`invpose.density.as_density` (``spacing`` or
          ``affine`` for arrays, ``weights`` for points). Arrays are computed data (``scan=False``).
    mode, spacing, affine, weights, signed, force
        As :func:`invpose.density.as_density` / :func:`load`; each only where it applies.
    format : str, optional
        Paths only (:func:`load`).

    Returns
    -------
    Volume, Mesh or PointSet

    Raises
    ------
    InputError
        One line: what ``obj`` was and what is accepted, or the reader's own error.
    """
    if isinstance(obj, (str, os.PathLike)):
        if affine is not None or weights is not None:
            raise InputError(f"{obj}: affine and weights apply to arrays, not to files")
        return load(obj, mode=mode, spacing=spacing, force=force, signed=signed, format=format)
    if format is not None:
        raise InputError("format applies to file paths only")
    module = type(obj).__module__ or ""
    if module.startswith("nibabel"):
        return _from_nibabel(obj, mode=mode, spacing=spacing, affine=affine, signed=signed, force=force)
    if module.startswith("SimpleITK"):
        import SimpleITK as sitk

        if isinstance(obj, sitk.Image):
            _volume_only(mode, spacing, affine, "a SimpleITK image")
            return _medio.volume_from_sitk(obj, signed)
    if isinstance(obj, (Volume, Mesh, PointSet)) or hasattr(obj, "__dask_graph__") or hasattr(obj, "faces"):
        return as_density(obj, mode=mode, weights=weights, spacing=spacing, affine=affine, signed=signed, force=force)
    if hasattr(obj, "vertices"):  # a point cloud (trimesh.PointCloud and the like)
        obj = np.asarray(obj.vertices)
    try:
        arr = np.asarray(obj)
    except Exception:  # noqa: BLE001 - anything that is not array-like
        arr = np.empty(0, dtype=object)
    if arr.dtype.kind not in "biuf" or arr.ndim not in (2, 3):
        what = f"an array of shape {arr.shape} and dtype {arr.dtype}" if arr.dtype.kind != "O" else f"a {type(obj).__name__}"
        raise InputError(f"cannot use {what}: invpose takes {_ACCEPTS}")
    if arr.ndim == 2 and arr.shape[1] == 4:
        return _points(arr, weights, signed)
    return as_density(arr, mode=mode, weights=weights, spacing=spacing, affine=affine, signed=signed, force=force)


def _volume_only(mode: str, spacing: Any, affine: Any, what: str) -> None:
    if mode != "auto":
        raise InputError(f"mode {mode!r} applies to meshes and point sets, not to {what}")
    if spacing is not None or affine is not None:
        raise InputError(f"{what} has its own geometry; do not pass spacing or affine")


def _from_nibabel(img: Any, *, mode: str, spacing: Any, affine: Any, signed: bool, force: bool) -> Density:
    import nibabel

    if isinstance(img, nibabel.gifti.GiftiImage):
        if spacing is not None or affine is not None:
            raise InputError("a GIfTI surface has its own coordinates; do not pass spacing or affine")
        return _medio.mesh_from_gifti(img, mode=mode, force=force)
    if isinstance(img, nibabel.spatialimages.SpatialImage):
        _volume_only(mode, spacing, affine, "a nibabel image")
        return _medio.volume_from_nibabel(img, signed)
    raise InputError(f"cannot use a nibabel {type(img).__name__}: invpose takes {_ACCEPTS}")


def units_of(obj: Any) -> str:
    """The units of an object's world coordinates, for the JSON ``"units"``: ``"mm"``, ``"voxel"`` or ``"mesh"``.

    ``"mm"``: read from NIfTI/MGH, DICOM, GIfTI or FreeSurfer, or a nibabel/SimpleITK image (the
    density's ``units`` field, set by those readers). ``"voxel"``: a volume whose affine is the bare
    index map (identity, or TIFF's axis permutation with unit pitch and no offset: an array given
    without spacing). ``"mesh"``: everything else, coordinates in the input's own, unknown units
    (mesh and point files, arrays with a spacing or affine).

    Parameters
    ----------
    obj : Volume, Mesh, PointSet, or anything :func:`as_object` takes (a path is loaded)
    """
    dens = obj if isinstance(obj, (Volume, Mesh, PointSet)) else as_object(obj)
    if dens.units is not None:
        return dens.units
    if isinstance(dens, Volume):
        lin, shift = dens.affine[:3, :3], dens.affine[:3, 3]
        permutation = set(np.unique(lin)) <= {0.0, 1.0} and (lin.sum(0) == 1).all() and (lin.sum(1) == 1).all()
        if permutation and not shift.any():
            return "voxel"
    return "mesh"

