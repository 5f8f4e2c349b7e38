"""The objects invpose works on: non-negative densities in world coordinates.

Three kinds, all frozen dataclasses (the ground floor: nothing here imports from invpose above it):

* :class:`Volume`: samples ``data[i, j, k]`` at voxel centres, with a 4x4 ``affine`` that maps the voxel
  index ``(i, j, k, 1)`` to world coordinates (NIfTI convention; ``.npy`` arrays get ``diag(spacing)``).
* :class:`Mesh`: a triangle mesh with a density ``mode``: ``"solid"`` (unit volume density inside a
  watertight mesh) or ``"surface"`` (unit area density on the triangles, works for open meshes).
* :class:`PointSet`: points with optional non-negative weights (unit weights otherwise).

:func:`as_density` turns anything the public API accepts (ndarray volume, (N, 3) points, trimesh mesh,
one of the above) into one of these, with the checks that give :class:`~invpose.errors.InputError`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal, Union

import numpy as np

from .errors import InputError

MeshMode = Literal["solid", "surface"]


def _check_finite(name: str, arr: np.ndarray) -> None:
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} contains NaN or infinite values")


def _check_volume_values(data: np.ndarray, signed: bool) -> None:
    """NaN/inf, sign and emptiness from two reductions (min, max): no temporary the size of the volume."""
    if not (np.issubdtype(data.dtype, np.number) or data.dtype == bool):
        raise InputError(f"volume dtype {data.dtype} is not numeric")
    if np.issubdtype(data.dtype, np.complexfloating):
        raise InputError("the volume is complex; densities are real")
    mn, mx = data.min(), data.max()  # NaN propagates through min and max
    if np.issubdtype(data.dtype, np.floating) and not (np.isfinite(mn) and np.isfinite(mx)):
        raise InputError("the volume contains NaN or infinite values")
    if not signed and mn < 0:
        raise InputError("the volume has negative values; pass signed=True if that is intended")
    if mn == 0 and mx == 0:
        raise InputError("the volume is empty (all voxels are zero)")


def affine_from_spacing(spacing: Any = None) -> np.ndarray:
    """Return the 4x4 affine ``diag(spacing, 1)`` (voxel centres at integer indices times spacing)."""
    if spacing is None:
        spacing = (1.0, 1.0, 1.0)
    sp = np.broadcast_to(np.asarray(spacing, dtype=float), (3,))
    if not np.all(np.isfinite(sp)) or np.any(sp <= 0):
        raise InputError(f"spacing must be three positive numbers, got {list(np.atleast_1d(spacing))}")
    return np.diag([*sp, 1.0])


@dataclass(frozen=True, eq=False)
class Volume:
    """A voxel volume: density samples ``data`` of shape (I, J, K) and a 4x4 index->world ``affine``.

    ``data`` keeps its dtype (float32 stays float32; moments accumulate in float64 chunk by chunk).
    """

    data: np.ndarray
    affine: np.ndarray = field(default_factory=lambda: np.eye(4))
    signed: bool = False

    def __post_init__(self) -> None:
        data = self.data
        if not hasattr(data, "ndim") or data.ndim != 3:
            raise InputError(f"a volume must be a 3-D array, got shape {getattr(data, 'shape', None)}")
        if data.size == 0:
            raise InputError("the volume is empty (zero voxels)")
        aff = np.asarray(self.affine, dtype=float)
        if aff.shape != (4, 4):
            raise InputError(f"the affine must be 4x4, got shape {aff.shape}")
        _check_finite("the affine", aff)
        if abs(np.linalg.det(aff[:3, :3])) <= 1e-300:
            raise InputError("the affine is singular")
        object.__setattr__(self, "affine", aff)
        if isinstance(data, np.ndarray):
            _check_volume_values(data, self.signed)

    @property
    def shape(self) -> tuple[int, int, int]:
        return tuple(self.data.shape)  # type: ignore[return-value]


@dataclass(frozen=True, eq=False)
class Mesh:
    """A triangle mesh: ``vertices`` (V, 3) float64, ``faces`` (F, 3) int64, density ``mode``."""

    vertices: np.ndarray
    faces: np.ndarray
    mode: MeshMode = "surface"
    watertight: bool = False

    def __post_init__(self) -> None:
        v = np.ascontiguousarray(self.vertices, dtype=float)
        f = np.ascontiguousarray(self.faces, dtype=np.int64)
        if v.ndim != 2 or v.shape[1] != 3:
            raise InputError(f"mesh vertices must have shape (V, 3), got {v.shape}")
        if f.ndim != 2 or f.shape[1] != 3:
            raise InputError(f"mesh faces must be triangles, shape (F, 3), got {f.shape}")
        if len(f) == 0:
            raise InputError("the mesh has no faces")
        if f.min() < 0 or f.max() >= len(v):
            raise InputError("mesh faces index vertices that do not exist")
        _check_finite("the mesh vertices", v)
        if self.mode not in ("solid", "surface"):
            raise InputError(f"mesh mode must be 'solid' or 'surface', got {self.mode!r}")
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "faces", f)

    @property
    def triangles(self) -> np.ndarray:
        """Triangle corner coordinates, shape (F, 3, 3): ``triangles[f, corner, xyz]``."""
        return self.vertices[self.faces]


@dataclass(frozen=True, eq=False)
class PointSet:
    """Points (N, 3) float64 with optional non-negative ``weights`` (N,)."""

    points: np.ndarray
    weights: np.ndarray | None = None
    signed: bool = False

    def __post_init__(self) -> None:
        p = np.ascontiguousarray(self.points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3:
            raise InputError(f"points must have shape (N, 3), got {p.shape}")
        if len(p) == 0:
            raise InputError("the point set is empty")
        _check_finite("the points", p)
        object.__setattr__(self, "points", p)
        if self.weights is not None:
            w = np.ascontiguousarray(self.weights, dtype=float)
            if w.shape != (len(p),):
                raise InputError(f"weights must have shape ({len(p)},), got {w.shape}")
            _check_finite("the weights", w)
            if not self.signed and np.any(w < 0):
                raise InputError("point weights are negative; pass signed=True if that is intended")
            if not np.any(w):
                raise InputError("all point weights are zero")
            object.__setattr__(self, "weights", w)


Density = Union[Volume, Mesh, PointSet]


def as_density(
    obj: Any,
    *,
    mode: str = "auto",
    weights: Any = None,
    spacing: Any = None,
    affine: Any = None,
    signed: bool = False,
    force: bool = False,
) -> Density:
    """Turn any accepted object into a :class:`Volume`, :class:`Mesh` or :class:`PointSet`.

    Parameters
    ----------
    obj : Volume, Mesh, PointSet, trimesh.Trimesh, ndarray of shape (I, J, K) or (N, 3)
        The object. A 3-D array is a volume; a 2-D array with 3 columns is a point set.
    mode : {"auto", "solid", "surface", "points"}
        For meshes: ``"solid"`` needs a watertight mesh (else :class:`InputError` unless ``force``),
        ``"surface"`` uses area density, ``"auto"`` takes solid when watertight, else surface.
        ``"points"`` treats a mesh's vertices as an unweighted point set.
    weights : array_like of shape (N,), optional
        Point weights (point sets only).
    spacing, affine : optional
        Voxel spacing (3,) or a 4x4 affine (volumes given as arrays only).
    signed : bool
        Allow negative densities / weights.
    force : bool
        Allow ``mode="solid"`` on a non-watertight mesh (its moments then depend on the origin).
    """
    if isinstance(obj, (Volume, PointSet)):
        return obj
    if isinstance(obj, Mesh):
        if mode in ("auto", obj.mode):
            return obj
        return _mesh_with_mode(obj.vertices, obj.faces, obj.watertight, mode, force)
    if _is_trimesh(obj):
        return _mesh_with_mode(obj.vertices, obj.faces, bool(obj.is_watertight), mode, force)
    if hasattr(obj, "__dask_graph__"):
        if affine is None:
            affine = affine_from_spacing(spacing)
        return Volume(obj, affine=np.asarray(affine, dtype=float), signed=signed)
    arr = np.asarray(obj)
    if arr.ndim == 3:
        if affine is None:
            affine = affine_from_spacing(spacing)
        elif spacing is not None:
            raise InputError("give spacing or affine, not both")
        return Volume(arr, affine=np.asarray(affine, dtype=float), signed=signed)
    if arr.ndim == 2 and arr.shape[1] == 3:
        return PointSet(arr, None if weights is None else np.asarray(weights), signed=signed)
    raise InputError(
        f"cannot interpret an array of shape {arr.shape}: expected a volume (I, J, K) or points (N, 3)"
    )


def _is_trimesh(obj: Any) -> bool:
    return hasattr(obj, "vertices") and hasattr(obj, "faces") and hasattr(obj, "is_watertight")


def _mesh_with_mode(vertices: Any, faces: Any, watertight: bool, mode: str, force: bool) -> Density:
    if mode == "points":
        return PointSet(np.asarray(vertices, dtype=float))
    if mode == "auto":
        mode = "solid" if watertight else "surface"
    if mode == "solid" and not watertight and not force:
        raise InputError(
            "solid density needs a watertight mesh (this one is open: its solid moments would depend "
            "on the origin); use --mode surface, or force=True"
        )
    if mode not in ("solid", "surface"):
        raise InputError(f"unknown mode {mode!r}: use auto, solid, surface or points")
    return Mesh(vertices, faces, mode=mode, watertight=watertight)  # type: ignore[arg-type]
