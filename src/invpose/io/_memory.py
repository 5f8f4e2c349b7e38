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
           "image, a trimesh mesh, point cloud or Scene, an Open3D PointCloud or TriangleMesh, an ndarray or dask "
           "array (volume (I, J, K), points (N, 3) or (N, 4)), or an invpose Volume/Mesh/PointSet")
#: How to turn what is not accepted into what is (the end of the error message).
CONVERT = ("convert points with np.asarray(cloud.points) (an (N, 3) array) and meshes with "
           "trimesh.Trimesh(vertices, faces)")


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
    if module == "open3d" or module.startswith("open3d."):
        return _from_open3d(obj, mode=mode, spacing=spacing, affine=affine, weights=weights, signed=signed,
                            force=force)
    if module.startswith("trimesh") and type(obj).__name__ == "Scene":
        _geometry_only(spacing, affine, weights, "a trimesh Scene")
        return _from_scene(obj, mode=mode, force=force)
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
        raise InputError(f"cannot use {what}: invpose takes {ACCEPTS}; {CONVERT}")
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


# ----------------------------------------------------------------------------- Open3D and trimesh scenes


def _geometry_only(spacing: Any, affine: Any, weights: Any, what: str) -> None:
    if spacing is not None or affine is not None:
        raise InputError(f"{what} has its own coordinates; do not pass spacing or affine")
    if weights is not None:
        raise InputError(f"weights apply to point arrays and point clouds, not to {what}")


def _from_open3d(obj: Any, *, mode: str, spacing: Any, affine: Any, weights: Any, signed: bool,
                 force: bool) -> Density:
    """An Open3D ``PointCloud`` (its points; normals and colours are not used) or ``TriangleMesh`` (a mesh:
    vertices and triangles, as a trimesh mesh is read); the tensor classes (``open3d.t.geometry``) through
    ``to_legacy()``. Recognized by module and class name and read through the attributes, so that open3d
    is never imported here."""
    name = type(obj).__name__
    if name in ("PointCloud", "TriangleMesh") and hasattr(obj, "to_legacy"):  # open3d.t.geometry
        obj = obj.to_legacy()
    if name == "PointCloud" and hasattr(obj, "points"):
        _geometry_only(spacing, affine, None, "an Open3D PointCloud")
        if mode not in ("auto", "points"):
            raise InputError(f"mode {mode!r} applies to meshes; an Open3D PointCloud is a point set")
        pts = np.asarray(obj.points, dtype=float).reshape(-1, 3)
        return points(pts, weights, signed)
    if name == "TriangleMesh" and hasattr(obj, "vertices") and hasattr(obj, "triangles"):
        _geometry_only(spacing, affine, weights, "an Open3D TriangleMesh")
        return _mesh_from_arrays(np.asarray(obj.vertices), np.asarray(obj.triangles), mode=mode, force=force,
                                 what="the Open3D TriangleMesh")
    raise InputError(f"cannot use an Open3D {name}: invpose takes {ACCEPTS}; {CONVERT}")


def _mesh_from_arrays(vertices: np.ndarray, faces: np.ndarray, *, mode: str, force: bool, what: str) -> Density:
    """Vertices (V, 3) and triangles (F, 3) -> a trimesh mesh (duplicate vertices merged, as for mesh
    files) -> :func:`invpose.density.as_density`. NaN/inf vertices and indices out of range are refused."""
    import trimesh

    v = np.asarray(vertices, dtype=float).reshape(-1, 3)
    f = np.asarray(faces).reshape(-1, 3)
    if not len(f):
        raise InputError(f"{what} has no triangles (for its vertices as a point set pass np.asarray(mesh.vertices))")
    if not np.isfinite(v).all():
        raise InputError("the mesh vertices contain NaN or infinite values")
    if f.dtype.kind not in "iu" or int(f.min()) < 0 or int(f.max()) >= len(v):
        raise InputError(f"{what}'s triangles index vertices that do not exist")
    return as_density(trimesh.Trimesh(v, f), mode=mode, force=force)


def _from_scene(scene: Any, *, mode: str, force: bool) -> Density:
    """A trimesh ``Scene``: its meshes concatenated with each node's transform applied
    (``Scene.to_mesh()``), or its point clouds' vertices, transformed, as one PointSet."""
    import trimesh

    geoms = scene.dump()  # one geometry per node, its transform applied
    meshes = [g for g in geoms if isinstance(g, trimesh.Trimesh) and len(g.faces)]
    clouds = [g for g in geoms if isinstance(g, trimesh.PointCloud) and len(g.vertices)]
    if meshes and clouds:
        raise InputError(f"the trimesh Scene holds {len(meshes)} meshes and {len(clouds)} point clouds: pass "
                         "scene.to_mesh() for the meshes, or the point clouds' vertices as an (N, 3) array")
    if clouds:
        if mode not in ("auto", "points"):
            raise InputError(f"mode {mode!r} applies to meshes; this Scene holds point clouds")
        return PointSet(np.concatenate([np.asarray(c.vertices, dtype=float) for c in clouds]))
    if not meshes:
        raise InputError("the trimesh Scene holds no mesh or point cloud")
    mesh = trimesh.util.concatenate(meshes)
    if not np.isfinite(np.asarray(mesh.vertices)).all():
        raise InputError("the mesh vertices contain NaN or infinite values")
    return as_density(mesh, mode=mode, force=force)
