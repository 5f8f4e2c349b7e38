"""Loaders: files and in-memory objects -> :mod:`invpose.density` objects in world coordinates, and
2-D images -> arrays.

:data:`READERS` is the one table of file formats: a suffix (or a name pattern, or a directory), the
kind of object it holds, its eager reader, its lazy reader (or None) and a one-line description.
:func:`load`, :func:`load_image`, :func:`is_object_path`, ``invpose batch`` and the CLI help
(:func:`supported_formats`) all read it; the readers live in the private modules ``_medical``
(NIfTI/MGH, DICOM, ITK, GIfTI, FreeSurfer), ``_array`` (``.npy``, ``.npz``, TIFF), ``_mesh``
(trimesh), ``_text`` (``.xyz``, ``.csv``), ``_points`` (``.pcd``, ``.las``/``.laz``, ``.e57``: the
``[points]`` extra), ``_image`` (2-D images) and ``_lazy`` (dask). A new
format is one reader function and one row here. World coordinates of each format: ``docs/io.md``.

NIfTI, DICOM and TIFF volumes are scanner images (``Volume.scan``: background model on by default);
``.npy``/``.npz`` arrays are not. Volume files larger than :data:`LAZY_BYTES` whose row has a lazy
reader are read lazily: the Volume's data is a dask array read slab by slab when used
(``load(lazy=...)``, ``docs/scale.md``). :func:`as_object` takes what users hold (paths, nibabel and
SimpleITK images, trimesh meshes, arrays); :func:`units_of` names the world units.

Every failure is an :class:`~invpose.errors.InputError` whose one-line message starts with the path.
Input files are opened read-only and never written.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from . import _array, _image, _lazy, _medical, _memory, _mesh, _points, _text
from ._array import npy_header
from .._files import existing_input as _existing
from ._base import Reader, reading, tiff_affine
from ._detached import check_named_files
from ._transforms import TRANSFORM_FORMATS, read_transform, transform_difference, write_transform
from ..density import Density, Mesh, PointSet, Volume
from ..errors import InputError

__all__ = ["load", "load_image", "as_object", "units_of", "is_object_path", "mask_array", "npy_header", "tiff_affine",
           "Reader", "READERS", "reader_for", "supported_formats", "VOLUME_SUFFIXES", "MESH_SUFFIXES",
           "SURFACE_SUFFIXES", "POINT_SUFFIXES", "IMAGE_SUFFIXES", "OBJECT_SUFFIXES", "FORMATS", "LAZY_BYTES",
           "read_transform", "write_transform", "transform_difference", "TRANSFORM_FORMATS"]

_NIB, _ITK = _medical.read_nibabel_volume, _medical.read_itk_file
#: The file formats, one row each (see :class:`Reader`); the order is the help's.
READERS: tuple[Reader, ...] = (
    Reader(".nii", "volume", _NIB, _lazy.read_nifti_lazy, "NIfTI-1/2 (nibabel): the file's affine, RAS mm"),
    Reader(".nii.gz", "volume", _NIB, None, "gzipped NIfTI (nibabel)"),
    Reader(".mgz", "volume", _NIB, None, "FreeSurfer MGH, gzipped (nibabel)"),
    Reader(".mgh", "volume", _NIB, None, "FreeSurfer MGH (nibabel)"),
    Reader(".dcm", "volume", _ITK, None, "one multi-frame DICOM file (SimpleITK), LPS -> RAS", single=False),
    Reader(".mha", "volume", _ITK, None, "MetaImage (SimpleITK), LPS -> RAS"),
    Reader(".mhd", "volume", _ITK, None, "MetaImage header + raw (SimpleITK), LPS -> RAS"),
    Reader(".nrrd", "volume", _ITK, None, "NRRD (SimpleITK), LPS -> RAS"),
    Reader(".nhdr", "volume", _ITK, None, "NRRD header + data (SimpleITK), LPS -> RAS"),
    Reader(".npy", "volume", _array.read_npy, _lazy.read_npy_lazy,
           "numpy array: 3-D volume (affine diag(spacing, 1)) or (N, 3|4) points"),
    Reader(".npz", "volume", _array.read_npz, None, "numpy archive: volume/data (+ affine or spacing) or points"),
    Reader(".tif", "volume", _array.read_tiff, _lazy.read_tiff_lazy, "TIFF stack (tifffile): (page, row, column)"),
    Reader(".tiff", "volume", _array.read_tiff, _lazy.read_tiff_lazy, "TIFF stack (tifffile)"),
    Reader("(directory)", "volume", _medical.read_dicom_dir, None, "a DICOM series (SimpleITK, else pydicom)",
           by="directory"),
    Reader(".stl", "mesh", _mesh.read_mesh, None, "STL mesh (trimesh)"),
    Reader(".ply", "mesh", _mesh.read_mesh, None, "PLY mesh, or points without faces (trimesh)"),
    Reader(".obj", "mesh", _mesh.read_mesh, None, "Wavefront OBJ mesh (trimesh)"),
    Reader(".off", "mesh", _mesh.read_mesh, None, "OFF mesh (trimesh)"),
    Reader(".glb", "mesh", _mesh.read_mesh, None, "binary glTF scene (trimesh)"),
    Reader(".gltf", "mesh", _mesh.read_mesh, None, "glTF scene (trimesh)"),
    Reader(".gii", "surface", _medical.read_gifti, None, "GIfTI surface (nibabel), mm"),
    Reader(".gii.gz", "surface", _medical.read_gifti, None, "gzipped GIfTI surface (nibabel), mm"),
    Reader("lh.pial, rh.white, ...", "surface", _medical.read_freesurfer, None,
           "a FreeSurfer surface (nibabel), by name or format='freesurfer', mm", by="name"),
    Reader(".xyz", "points", _text.read_xyz, None, "text rows x y z [w]"),
    Reader(".csv", "points", _text.read_csv, None, "CSV rows x,y,z[,w] (header optional)"),
    Reader(".pcd", "points", _points.read_pcd, None, "PCL/Open3D point cloud: ascii, binary, binary_compressed "
           "(pypcd4, [points])"),
    Reader(".las", "points", _points.read_las, None, "LAS lidar points, scale and offset applied (laspy, [points])"),
    Reader(".laz", "points", _points.read_las, None, "compressed LAS (laspy + lazrs, [points])"),
    Reader(".e57", "points", _points.read_e57, None, "ASTM E57 scans, each scan's pose applied (pye57, [points])"),
    Reader(".png", "image", _image.read_image, None, "PNG image"),
    Reader(".jpg", "image", _image.read_image, None, "JPEG image"),
    Reader(".jpeg", "image", _image.read_image, None, "JPEG image"),
    Reader(".tif", "image", _image.read_tiff_image, None, "TIFF image (one page)"),
    Reader(".tiff", "image", _image.read_tiff_image, None, "TIFF image (one page)"),
    Reader(".bmp", "image", _image.read_image, None, "BMP image"),
)
_OBJECTS = {r.key: r for r in READERS if r.by == "suffix" and r.kind != "image"}
_IMAGES = {r.key: r for r in READERS if r.kind == "image"}
_DICOM_DIR, _FREESURFER = (next(r for r in READERS if r.by == by) for by in ("directory", "name"))


def _suffixes(kind: str) -> tuple[str, ...]:
    return tuple(r.key for r in READERS if r.by == "suffix" and r.kind == kind)


VOLUME_SUFFIXES, MESH_SUFFIXES = _suffixes("volume"), _suffixes("mesh")
#: Neuroimaging surfaces (nibabel); FreeSurfer surfaces are recognized by name (``lh.pial``), not suffix.
SURFACE_SUFFIXES, POINT_SUFFIXES, IMAGE_SUFFIXES = _suffixes("surface"), _suffixes("points"), _suffixes("image")
#: Suffixes of files that are one object each (what ``invpose batch`` collects; not ``.dcm``).
OBJECT_SUFFIXES = tuple(k for k, r in _OBJECTS.items() if r.single)
#: ``load(format=...)``: ``None`` / ``"auto"`` picks the reader from the name; the others force one.
_FORCED = {"freesurfer": _FREESURFER, "gifti": _OBJECTS[".gii"], "dicom": _OBJECTS[".dcm"]}
FORMATS = ("auto", *_FORCED)
_MODES = ("auto", "solid", "surface", "points")


def supported_formats(*kinds: str) -> str:
    """The rows of :data:`READERS` of these kinds (all object kinds by default) as help text, one per line.

    Parameters
    ----------
    *kinds : {"volume", "mesh", "surface", "points", "image"}
        The kinds listed (every object kind when none is given).

    Returns
    -------
    str
        One line per row: the suffix or name, the kind and what is read.

    Examples
    --------
    >>> print(supported_formats("points"))
      .xyz                      points   text rows x y z [w]
      .csv                      points   CSV rows x,y,z[,w] (header optional)
      .pcd                      points   PCL/Open3D point cloud: ascii, binary, binary_compressed (pypcd4, [points])
      .las                      points   LAS lidar points, scale and offset applied (laspy, [points])
      .laz                      points   compressed LAS (laspy + lazrs, [points])
      .e57                      points   ASTM E57 scans, each scan's pose applied (pye57, [points])
    """
    kinds = kinds or ("volume", "mesh", "surface", "points")
    return "\n".join(f"  {r.key:<25} {r.kind:<8} {r.description}" for r in READERS if r.kind in kinds)


def reader_for(path: str | os.PathLike[str], format: str | None = None) -> Reader | None:
    """The row of :data:`READERS` that reads ``path`` as an object (by its name, or ``format``); None if none.

    A directory is a DICOM series (looked at, not read); nothing else touches the file system.

    Parameters
    ----------
    path : str or path-like
        A file name (or a directory).
    format : {None, "auto", "freesurfer", "gifti", "dicom"}
        As :func:`load`.

    Returns
    -------
    Reader or None
        The row, or None for a name no reader takes.

    Examples
    --------
    >>> from invpose.io import reader_for
    >>> reader_for("scan.NII.GZ").kind, reader_for("notes.txt") is None
    ('volume', True)
    """
    p = Path(path)
    if format not in (None, "auto"):
        return _FORCED.get(format)
    if p.is_dir():
        return _DICOM_DIR
    return _OBJECTS.get(_suffix(p)) or (_FREESURFER if _medical.is_freesurfer_name(p.name) else None)


_DOUBLE_SUFFIXES = tuple(r.key for r in READERS if r.by == "suffix" and r.key.count(".") > 1)


def _suffix(path: Path) -> str:
    name = path.name.lower()
    return next((d for d in _DOUBLE_SUFFIXES if name.endswith(d)), path.suffix.lower())


def _reader_of(p: Path, format: str | None) -> tuple[Reader, str]:
    """The row that reads ``p`` and its format's name for error messages; InputError when none does."""
    if p.is_dir() and format not in (None, "auto", "dicom"):
        raise InputError(f"{p}: a directory is read as a DICOM series, not as {format}")
    row = reader_for(p, None if p.is_dir() else format)
    if row is not None:
        return row, (format if format not in (None, "auto") and not p.is_dir() else row.label)
    suffix = _suffix(p)
    raise InputError(f"{p}: unknown file type {suffix or '(no extension)'!r}; known: {', '.join(_OBJECTS)}, FreeSurfer "
                     "surfaces by name (lh.pial, rh.white, ...) or format='freesurfer', and DICOM directories")


def is_object_path(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is one object for :func:`load` by its name (``batch`` makes one row of each): a
    row of :data:`READERS` for one object (:data:`OBJECT_SUFFIXES`, a FreeSurfer surface name), or a
    directory holding DICOM files. A single ``.dcm`` file is not (it belongs to its directory's series).

    Parameters
    ----------
    path : str or path-like
        Looked at by name; only a directory is looked into.

    Returns
    -------
    bool

    Examples
    --------
    >>> from invpose.io import is_object_path
    >>> is_object_path("head.nii.gz"), is_object_path("lh.pial"), is_object_path("photo.png")
    (True, True, False)
    """
    p = Path(path)
    if p.is_dir():
        return _medical.is_dicom_dir(p)
    row = reader_for(p)
    return row is not None and row.single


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
        The file; its (case-insensitive) extension or FreeSurfer name picks the row of :data:`READERS`
        (``docs/io.md``). A directory is a DICOM series.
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
        Volumes whose row has a lazy reader (``.npy``, uncompressed ``.nii``, TIFF stacks): ``True`` gives
        a Volume whose ``data`` is a dask array read from the file slab by slab when it is used (out of
        core; moments go chunk by chunk, :mod:`invpose.moments.chunked`; the NaN / negative / empty
        checks then happen when the moments are computed). ``None`` (default): lazy when the file is larger than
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

    Examples
    --------
    >>> import os, shutil, tempfile
    >>> tmp = tempfile.mkdtemp()
    >>> path = os.path.join(tmp, "blob.npy")
    >>> np.save(path, np.ones((4, 5, 6)))
    >>> from invpose.io import load
    >>> vol = load(path, spacing=(2.0, 1.0, 1.0))
    >>> type(vol).__name__, vol.shape, np.diag(vol.affine).tolist()
    ('Volume', (4, 5, 6), [2.0, 1.0, 1.0, 1.0])
    >>> shutil.rmtree(tmp)
    """
    if mode not in _MODES:
        raise InputError(f"{path}: unknown mode {mode!r}: use auto, solid, surface or points")
    if format not in (None, *FORMATS):
        raise InputError(f"{path}: unknown format {format!r}: use {', '.join(FORMATS)}")
    p = _existing(path, "file_or_dir" if format in (None, "auto", "dicom") else "file")
    row, what = _reader_of(p, format)
    if p.is_file():
        check_named_files(p)  # a header's data file: an input like any other, in the header's folder
    with reading(p, what):
        obj = None
        if row.lazy is not None and _lazy.want_lazy(p, lazy, LAZY_BYTES):
            obj = row.lazy(p, spacing=spacing, signed=signed, chunk_bytes=LAZY_CHUNK_BYTES)
        if obj is None:
            obj = row.read(p, mode=mode, spacing=spacing, force=force, signed=signed)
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
    from ..background import with_background

    return with_background(obj, background, None if mask is None else mask_array(mask))[0]


def mask_array(mask: Any) -> np.ndarray:
    """A mask given as a path (any volume file: its raw voxel values), a Volume or an array, as an array.

    Parameters
    ----------
    mask : str, path-like, Volume or array_like
        A path is read as a volume (any volume format), its raw values.

    Returns
    -------
    ndarray
        The mask's values (non-zero = inside); the caller checks its shape against the volume.

    Examples
    --------
    >>> import os, shutil, tempfile
    >>> tmp = tempfile.mkdtemp()
    >>> path = os.path.join(tmp, "blob.npy")
    >>> np.save(path, np.ones((4, 5, 6)))
    >>> from invpose.io import mask_array
    >>> mask_array(path).shape, mask_array(np.ones((2, 2, 2))).dtype
    ((4, 5, 6), dtype('float64'))
    >>> shutil.rmtree(tmp)
    """
    if isinstance(mask, (str, os.PathLike)):
        m = load(mask)
        if not isinstance(m, Volume):
            raise InputError(f"{mask}: a mask must be a volume")
        return np.asarray(m.data)
    return np.asarray(mask.data if isinstance(mask, Volume) else mask)


# ------------------------------------------------------------------------------- lazy (out of core)

#: Volume files larger than this are read lazily (dask, slab by slab) when ``load(lazy=None)``.
LAZY_BYTES = 512 << 20
#: Bytes per lazily read chunk (whole slabs along the file's slowest axis).
LAZY_CHUNK_BYTES = 8 << 20  # measured: 8 MiB chunks as fast as 64 MiB ones (512^3 float32), less memory


# ------------------------------------------------------------------------------------------ images


def load_image(path: str | os.PathLike[str], *, colour: bool = False) -> np.ndarray:
    """Read a 2-D image as gray float64 values (as stored: uint8 stays 0..255, not rescaled).

    Colour (RGB, RGBA) becomes Rec. 709 luminance ``0.2125 R + 0.7154 G + 0.0721 B`` (the weights of
    :func:`skimage.color.rgb2gray`); an alpha channel is dropped. With ``colour=True`` a colour image
    keeps all its channels, alpha included: shape (H, W, C) (what ``warp`` keeps).

    Parameters
    ----------
    path : str or path-like
        ``.png``, ``.jpg``/``.jpeg``, ``.tif``/``.tiff`` (a single page), ``.bmp``: the ``"image"`` rows
        of :data:`READERS`.

    Returns
    -------
    ndarray of shape (H, W) (or (H, W, C) with ``colour``), float64
        ``image[row, column]``: x to the right (columns), y down (rows).

    Examples
    --------
    >>> import os, shutil, tempfile
    >>> from PIL import Image
    >>> from invpose.io import load_image
    >>> tmp = tempfile.mkdtemp()
    >>> path = os.path.join(tmp, "gray.png")
    >>> Image.fromarray(np.array([[0, 255], [128, 64]], dtype=np.uint8)).save(path)
    >>> print(load_image(path))
    [[  0. 255.]
     [128.  64.]]
    >>> shutil.rmtree(tmp)
    """
    p = _existing(path)
    suffix = _suffix(p)
    if suffix not in _IMAGES:
        raise InputError(f"{p}: unknown image type {suffix or '(no extension)'!r}; known: {', '.join(_IMAGES)}")
    with reading(p, "an image"):
        return _image.as_gray(_IMAGES[suffix].read(p), colour=colour)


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
    obj : path, nibabel image, SimpleITK image, trimesh mesh or Scene, Open3D geometry, array, or density
        * ``str`` / ``os.PathLike``: :func:`load` (``mode``, ``spacing``, ``force``, ``signed``, ``format``).
        * ``nibabel`` spatial image (``Nifti1Image``, ``Nifti2Image``, ``MGHImage``, ...): its data and
          ``affine`` (RAS mm), a scanner volume (``scan=True``); a ``GiftiImage``: its surface (Mesh in mm).
        * ``SimpleITK.Image`` (3-D, scalar): a scanner volume, LPS physical space -> RAS
          (``affine = [[F D diag(s), F o], [0, 1]]``, ``F = diag(-1, -1, 1)``), index (i, j, k).
        * trimesh ``Trimesh`` / ``PointCloud``, ndarray or dask volume (I, J, K), points (N, 3), (N, 4)
          ``x, y, z, w`` rows, or an invpose density: :func:`invpose.density.as_density` (``spacing`` or
          ``affine`` for arrays, ``weights`` for points). Arrays are computed data (``scan=False``).
        * trimesh ``Scene``: its meshes concatenated with each node's transform applied (a Mesh), or its
          point clouds' transformed vertices (a PointSet); a scene holding both is an error.
        * Open3D ``PointCloud`` (its points; ``weights`` accepted) or ``TriangleMesh`` (a Mesh of its
          vertices and triangles, ``mode`` as for mesh files), legacy or ``open3d.t.geometry``;
          recognized by module and class name, open3d is never imported. Other Open3D types: an error.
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

    Examples
    --------
    >>> from invpose.io import as_object
    >>> type(as_object(np.ones((4, 5, 6)))).__name__, type(as_object(np.ones((10, 4)))).__name__
    ('Volume', 'PointSet')
    >>> as_object("nothing.xyz")
    Traceback (most recent call last):
        ...
    invpose.errors.InputError: nothing.xyz: ...
    """
    if isinstance(obj, (str, os.PathLike)):
        if affine is not None or weights is not None:
            raise InputError(f"{obj}: affine and weights apply to arrays, not to files")
        return load(obj, mode=mode, spacing=spacing, force=force, signed=signed, format=format)
    if format is not None:
        raise InputError("format applies to file paths only")
    return _memory.from_memory(obj, mode=mode, spacing=spacing, affine=affine, weights=weights, signed=signed,
                              force=force)


def units_of(obj: Any) -> str:
    """The units of an object's world coordinates, for the JSON ``"units"``: ``"mm"``, ``"voxel"`` or ``"mesh"``.

    ``"mm"``: read from NIfTI/MGH, DICOM, GIfTI or FreeSurfer, or a nibabel/SimpleITK image (the
    density's ``units`` field, set by those readers). ``"voxel"``: a volume whose affine is the bare
    index map (identity, or TIFF's axis permutation with unit pitch and no offset: an array given
    without spacing). ``"mesh"``: everything else, coordinates in the input's own, unknown units
    (mesh and point files, arrays with a spacing or affine).

    Parameters
    ----------
    obj : Volume, Mesh, PointSet, or anything :func:`as_object` takes
        The object (a path is loaded).

    Returns
    -------
    str
        ``"mm"``, ``"voxel"`` or ``"mesh"``.

    Examples
    --------
    >>> from invpose.io import units_of
    >>> units_of(np.ones((3, 3, 3))), units_of(invpose.as_density(np.ones((3, 3, 3)), spacing=2.0))
    ('voxel', 'mesh')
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
