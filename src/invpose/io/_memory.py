"""Objects in memory (private helper of :func:`invpose.io.as_object`): nibabel and SimpleITK images,
trimesh meshes and point clouds, arrays -> :mod:`invpose.density` objects, see ``docs/io.md``."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _medical
from ._base import points
from ..density import Density, Mesh, PointSet, Volume, as_density
from ..errors import InputError

ACCEPTS = ("a path (str or os.PathLike), a nibabel image (NIfTI/MGH volume or GIfTI surface), a SimpleITK "
           "image, a trimesh mesh or point cloud, an ndarray or dask array (volume (I, J, K), points (N, 3) "
           "or (N, 4)), or an invpose Volume/Mesh/PointSet")


def from_memory(obj: Any, *, mode: str, spacing: Any, affine: Any, weights: Any, signed: bool, force: bool) -> Density:
    """What :func:`invpose.io.as_object` does with anything but a path (see its docstring)."""
    module = type(obj).__module__ or ""
    if module.startswith("nibabel"):
        return _from_nibabel(obj, mode=mode, spacing=spacing, affine=affine, signed=signed, force=force)
    if module.startswith("SimpleITK"):
        import SimpleITK as sitk

        if isinstance(obj, sitk.Image):
            _volume_only(mode, spacing, affine, "a SimpleITK image")
            return _medical.volume_from_sitk(obj, signed)
    if isinstance(obj, (Volume, Mesh, PointSet)) or hasattr(obj, "__dask_graph__") or hasattr(obj, "faces"):
        return as_density(obj, mode=mode, weights=weights, spacing=spacing, affine=affine, signed=signed, force=force)
    if hasattr(obj, "vertices"):  # a point cloud (trimesh.PointCloud and the like)
        obj = np.asarray(obj.vertices)
    try:
        arr = np.asarray(obj)
    except Exception:  # noqa: BLE001 - anything that is not array-like
        arr = np.empty(0, dtype=object)
    if arr.dtype.kind not in "biuf" or arr.ndim not in (2, 3):
        shown = f"an array of shape {arr.shape} and dtype {arr.dtype}"
        what = f"a {type(obj).__name__}" if arr.dtype.kind == "O" else shown
        raise InputError(f"cannot use {what}: invpose takes {ACCEPTS}")
    if arr.ndim == 2 and arr.shape[1] == 4:
        return points(arr, weights, signed)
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
        return _medical.mesh_from_gifti(img, mode=mode, force=force)
    if isinstance(img, nibabel.spatialimages.SpatialImage):
        _volume_only(mode, spacing, affine, "a nibabel image")
        return _medical.volume_from_nibabel(img, signed)
    raise InputError(f"cannot use a nibabel {type(img).__name__}: invpose takes {ACCEPTS}")
