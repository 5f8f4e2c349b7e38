"""The objects invpose works on: non-negative densities in world coordinates.

Three kinds, all frozen dataclasses (the ground floor: nothing here imports from invpose above it):

* :class:`Volume`: samples ``data[i, j, k]`` at voxel centres, with a 4x4 ``affine`` that maps the voxel
  index ``(i, j, k, 1)`` to world coordinates (NIfTI convention; ``.npy`` arrays get ``diag(spacing)``).
* :class:`Mesh`: a triangle mesh with a density ``mode``: ``"solid"`` (unit volume density inside a
  watertight mesh) or ``"surface"`` (unit area density on the triangles, works for open meshes).
* :class:`PointSet`: points with optional non-negative weights (unit weights otherwise).

:func:`as_density` turns anything the public API accepts (ndarray volume, (N, 3) points, trimesh mesh,
one of the above) into one of these, with the checks that give :class:`~invpose.errors.InputError`.

:class:`MeasureOptions` is the one bag of measuring options (``mode``, ``background``, ``mask``,
``spacing``, ``affine``, ``weights``, ``signed``, ``force``, ``exact``) that :func:`invpose.pose`,
:func:`invpose.align`, :func:`invpose.invariants`, :func:`invpose.invariant_distance` and
:func:`invpose.objects3d.object_moments` share: each takes ``options=`` and the same names as keywords.
"""

from __future__ import annotations

from dataclasses import InitVar, dataclass, field, fields, replace
from typing import Any, Literal

import numpy as np

from .errors import InputError, UnknownOptionError

MeshMode = Literal["solid", "surface"]


def _check_finite(name: str, arr: np.ndarray) -> None:
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} contains NaN or infinite values")


#: Negative mass (relative to the positive) below which raw negative voxels are accepted as signed
#: weights with a warning (spline-resampling undershoot, reconstruction ringing); above it they are refused.
NEGATIVE_TOL = 0.01


def _check_volume_values(data: np.ndarray, signed: bool) -> tuple[str, ...]:
    """NaN/inf, sign and emptiness from two reductions (min, max): no temporary the size of the volume.

    Returns the warnings found (small negative mass accepted as signed weights).
    """
    _check_volume_dtype(data)
    return check_value_range(data, data.min(), data.max(), signed)  # NaN propagates through min and max


def _check_volume_dtype(data: np.ndarray) -> None:
    if not (np.issubdtype(data.dtype, np.number) or data.dtype == bool):
        raise InputError(f"volume dtype {data.dtype} is not numeric")
    if np.issubdtype(data.dtype, np.complexfloating):
        raise InputError("the volume is complex; densities are real")


def check_value_range(data: np.ndarray, mn: Any, mx: Any, signed: bool) -> tuple[str, ...]:
    """The value checks from the volume's min and max, however found: two reductions
    (:func:`_check_volume_values`) or block by block inside the moment pass (``moments/_volume.py``).

    Parameters
    ----------
    data : ndarray of shape (I, J, K)
        The voxels (only its dtype and, for a note on negative mass, its values are read).
    mn, mx : number
        The volume's smallest and largest value.
    signed : bool
        Negative values are signed weights (no note).

    Returns
    -------
    tuple of str
        Notes for the user (a note on negative mass, see :func:`_negative_mass_note`), or empty.

    Raises
    ------
    InputError
        NaN or infinite values, or an all-zero volume.

    Examples
    --------
    >>> from invpose.density import check_value_range
    >>> v = np.ones((2, 2, 2))
    >>> check_value_range(v, v.min(), v.max(), signed=False)
    ()
    """
    if np.issubdtype(data.dtype, np.floating) and not (np.isfinite(mn) and np.isfinite(mx)):
        raise InputError("the volume contains NaN or infinite values")
    if mn == 0 and mx == 0:
        raise InputError("the volume is empty (all voxels are zero)")
    if signed or mn >= 0:
        return ()
    return (_negative_mass_note(data),)


def _negative_mass_note(data: np.ndarray) -> str:
    """Accept a small negative mass as signed weights (a note), mark a large one as refused.

    Returns the note; a refusal starts with ``"refused: "`` and becomes an :class:`InputError` when the
    raw values are measured (:meth:`Volume.check_measurable`), not when the volume is built: a
    background model applied afterwards makes the same voxels fine.
    """
    neg = pos = 0.0
    flat = data.reshape(-1) if data.flags.c_contiguous else data.ravel()
    for i0 in range(0, flat.size, 1 << 22):  # bounded temporaries
        c = flat[i0 : i0 + (1 << 22)].astype(np.float64)
        neg -= float(c[c < 0].sum())
        pos += float(c[c > 0].sum())
    frac = neg / pos if pos > 0 else np.inf
    if pos <= 0:
        return ("refused: every value of the volume is zero or negative (no positive mass); use --background "
                "auto|VALUE (background=) to remove a background, or --signed (signed=True) if they are real signed "
                "weights")
    if frac >= NEGATIVE_TOL:
        return (
            f"refused: the volume has negative values ({100 * frac:.3g}% of the positive mass); use --background "
            "auto|VALUE (background=) to remove a background, or --signed (signed=True) if they are real signed weights"
        )
    return f"negative voxel values ({100 * frac:.2g}% of the positive mass) kept as signed weights"


#: Values of the ``units`` field (``None``: unknown to the reader, see :func:`invpose.io.units_of`).
UNITS = ("mm", "voxel", "mesh")


def _check_units(units: str | None) -> None:
    if units is not None and units not in UNITS:
        raise InputError(f"units must be one of {', '.join(UNITS)} or None, got {units!r}")


def affine_from_spacing(spacing: Any = None) -> np.ndarray:
    """Return the 4x4 affine ``diag(spacing, 1)`` (voxel centres at integer indices times spacing).

    Parameters
    ----------
    spacing : float or sequence of 3 floats, optional
        Voxel size along array axes 0, 1, 2 (default 1).

    Returns
    -------
    ndarray of shape (4, 4)

    Examples
    --------
    >>> from invpose.density import affine_from_spacing
    >>> print(affine_from_spacing((2.0, 1.0, 0.5)).diagonal())
    [2.  1.  0.5 1. ]
    """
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

    Attributes
    ----------
    data : ndarray of shape (I, J, K)
        Voxel values as stored (never modified).
    affine : ndarray of shape (4, 4)
        Voxel index ``(i, j, k, 1)`` -> world coordinates.
    signed : bool
        Negative values are real signed weights (no check, no warning).
    background : float or None
        Background level: the density is ``max(data - background, 0)`` (continuous in the level;
        :mod:`invpose.background` estimates it). ``None``: the raw values are the density.
    mask : ndarray of bool, shape (I, J, K), or None
        Voxels outside the mask have density 0.
    scan : bool
        Read from a scanner image (NIfTI, DICOM, TIFF, a nibabel/SimpleITK image): the background
        model is on by default for such volumes, off for computed arrays.
    notes : tuple of str
        Warnings found while checking the values (e.g. small negative mass kept as signed weights).
    units : {"mm", "voxel", "mesh"} or None
        Units of the world coordinates when the reader knows them (``"mm"`` for NIfTI, DICOM and
        nibabel/SimpleITK images); ``None``: :func:`invpose.io.units_of` derives them from the affine.

    Examples
    --------
    >>> from invpose.density import Volume
    >>> v = Volume(np.ones((2, 3, 4)), affine=np.diag([2.0, 2.0, 2.0, 1.0]))
    >>> v.shape, v.data.dtype.name
    ((2, 3, 4), 'float64')
    """

    data: np.ndarray
    affine: np.ndarray = field(default_factory=lambda: np.eye(4))
    signed: bool = False
    background: float | None = None
    mask: np.ndarray | None = None
    scan: bool = False
    notes: tuple[str, ...] = ()
    units: str | None = None
    #: False: the value checks of an ndarray (NaN/inf, sign, all zero) are left to the moment pass,
    #: which sees every block anyway (``moments/_volume.py``: one pass over memory); the moment functions build
    #: their volumes from a caller's ndarray so. Not a field: :meth:`values_pending` tells.
    check_values: InitVar[bool] = True

    def __post_init__(self, check_values: bool = True) -> None:
        _check_units(self.units)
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
        if self.mask is not None:
            m = np.asarray(self.mask)
            if m.shape != tuple(data.shape):
                raise InputError(f"the mask has shape {m.shape}, its volume {tuple(data.shape)}: "
                                 "a mask must be on its volume's grid")
            object.__setattr__(self, "mask", m.astype(bool, copy=False))
        if self.background is not None:
            lv = float(self.background)
            if not np.isfinite(lv):
                raise InputError(f"the background level must be a finite number, got {self.background}")
            object.__setattr__(self, "background", lv)
        if isinstance(data, np.ndarray):
            if self.background is None and self.mask is None and not check_values:
                _check_volume_dtype(data)
                object.__setattr__(self, "_values_pending", True)
                notes: tuple[str, ...] = ()
            elif self.background is None and self.mask is None:
                notes = _check_volume_values(data, self.signed)
            elif self.mask is None and not check_values:
                notes = ()  # a level on a volume whose raw values were checked (background.with_background)
            else:
                notes = _check_foreground(data, self.background, self.mask)
            object.__setattr__(self, "notes", tuple(self.notes) + notes)

    @property
    def shape(self) -> tuple[int, int, int]:
        return tuple(self.data.shape)  # type: ignore[return-value]

    @property
    def values_pending(self) -> bool:
        """True while the value checks wait for the moment pass (built with ``check_values=False``)."""
        return bool(getattr(self, "_values_pending", False))

    def record_value_range(self, vmin: Any, vmax: Any) -> None:
        """The pending value checks, from the min and max the moment pass found (raises as the eager
        checks would; notes are kept as if found when the volume was built)."""
        notes = check_value_range(self.data, vmin, vmax, self.signed)
        object.__setattr__(self, "notes", tuple(self.notes) + notes)
        object.__setattr__(self, "_values_pending", False)
        self.check_measurable()  # raw values are being measured: a refusal is an error now

    def check_measurable(self) -> None:
        """Raise the refusal found by the value checks (a large negative mass taken as raw values)."""
        for n in self.notes:
            if n.startswith("refused: "):
                raise InputError(n[len("refused: "):])

    @property
    def weighted(self) -> bool:
        """True when the density is not the raw data (a background level or a mask applies)."""
        return self.background is not None or self.mask is not None


def _check_foreground(data: np.ndarray, level: float | None, mask: np.ndarray | None) -> tuple[str, ...]:
    """Checks for a volume seen through a background level and/or a mask: finite, some foreground."""
    _check_volume_dtype(data)
    vals = data[mask] if mask is not None else data
    if vals.size == 0:
        raise InputError("the mask is empty (no voxel inside)")
    mx, mn = vals.max(), vals.min()
    if np.issubdtype(data.dtype, np.floating) and not (np.isfinite(mn) and np.isfinite(mx)):
        raise InputError("the volume contains NaN or infinite values")
    lv = 0.0 if level is None else level
    if not mx > lv:
        raise InputError(f"the foreground is empty: no voxel is above the background level {lv:.6g}")
    if level is None and mn < 0:
        return (_negative_mass_note(vals),)
    return ()


@dataclass(frozen=True, eq=False)
class Mesh:
    """A triangle mesh: ``vertices`` (V, 3) float64, ``faces`` (F, 3) int64, density ``mode``.

    ``units`` as :attr:`Volume.units` (``"mm"`` for GIfTI and FreeSurfer surfaces, else ``None``).

    Examples
    --------
    >>> from invpose.datasets import sample_mesh
    >>> from invpose.density import Mesh
    >>> m = sample_mesh()
    >>> d = Mesh(m.vertices, m.faces, mode="solid", watertight=True)
    >>> d.mode, d.triangles.shape[1:]
    ('solid', (3, 3))
    """

    vertices: np.ndarray
    faces: np.ndarray
    mode: MeshMode = "surface"
    watertight: bool = False
    units: str | None = None

    def __post_init__(self) -> None:
        _check_units(self.units)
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
        tri = v[f]
        area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
        if not float(area2.max()) > 0:
            raise InputError("the mesh is empty: every triangle is degenerate (collinear or coincident vertices, "
                             "or coordinates too small to span an area)")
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
    """Points (N, 3) float64 with optional non-negative ``weights`` (N,); ``units`` as :attr:`Volume.units`.

    Examples
    --------
    >>> from invpose.density import PointSet
    >>> s = PointSet(np.zeros((4, 3)), np.ones(4))
    >>> s.points.shape, float(s.weights.sum())
    ((4, 3), 4.0)
    """

    points: np.ndarray
    weights: np.ndarray | None = None
    signed: bool = False
    units: str | None = None

    def __post_init__(self) -> None:
        _check_units(self.units)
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


Density = Volume | Mesh | PointSet


def as_density(
    obj: Any,
    *,
    mode: str = "auto",
    weights: Any = None,
    spacing: Any = None,
    affine: Any = None,
    signed: bool = False,
    force: bool = False,
    check_values: bool = True,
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
    check_values : bool
        False: an ndarray volume's value checks wait for the moment pass (see :class:`Volume`).

    Returns
    -------
    Volume, Mesh or PointSet
        The object itself when it already is one.

    Raises
    ------
    InputError
        Anything else, with what is accepted.

    Examples
    --------
    >>> vol = invpose.as_density(np.ones((4, 5, 6)), spacing=(2.0, 1.0, 1.0))
    >>> type(vol).__name__, vol.shape, float(vol.affine[0, 0])
    ('Volume', (4, 5, 6), 2.0)
    >>> type(invpose.as_density(np.zeros((10, 3)))).__name__
    'PointSet'
    """
    if isinstance(obj, (Volume, PointSet)):
        return obj
    if isinstance(obj, Mesh):
        if mode in ("auto", obj.mode):
            return obj
        out = _mesh_with_mode(obj.vertices, obj.faces, obj.watertight, mode, force)
        return replace(out, units=obj.units) if obj.units else out
    if _is_trimesh(obj):
        return _mesh_with_mode(obj.vertices, obj.faces, bool(obj.is_watertight), mode, force)
    if hasattr(obj, "__dask_graph__"):
        if affine is None:
            affine = affine_from_spacing(spacing)
        return Volume(obj, affine=np.asarray(affine, dtype=float), signed=signed)
    mask = None
    if isinstance(obj, np.ma.MaskedArray):  # honoured: masked voxels weigh 0, masked points are left out
        obj, mask, weights = _unmasked(obj, weights)
    arr = np.asarray(obj)
    if arr.ndim == 3:
        if affine is None:
            affine = affine_from_spacing(spacing)
        elif spacing is not None:
            raise InputError("give spacing or affine, not both")
        return Volume(arr, affine=np.asarray(affine, dtype=float), signed=signed, mask=mask, check_values=check_values)
    if arr.ndim == 2 and arr.shape[1] == 3:
        return PointSet(arr, None if weights is None else np.asarray(weights), signed=signed)
    raise InputError(
        f"cannot interpret an array of shape {arr.shape}: expected a volume (I, J, K) or points (N, 3)"
    )


def _unmasked(obj: np.ma.MaskedArray, weights: Any) -> tuple[np.ndarray, np.ndarray | None, Any]:
    """A numpy masked array's data, the volume mask of its unmasked voxels (3-D), and for points (N, 3)
    the unmasked rows with their weights."""
    hidden = np.ma.getmaskarray(obj)
    if obj.ndim == 3:
        return np.ma.filled(obj, 0), ~hidden, weights
    if obj.ndim == 2 and obj.shape[1] == 3:
        keep = ~hidden.any(axis=1)
        if not keep.any():
            raise InputError("every point of the masked array is masked: the object is empty")
        return np.asarray(obj.data)[keep], None, None if weights is None else np.asarray(weights)[keep]
    return np.asarray(obj.data), None, weights  # any other shape: refused below, as an array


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


#: The mesh density modes (``"auto"``: solid when watertight, else surface).
MODES = ("auto", "solid", "surface", "points")


@dataclass(frozen=True)
class MeasureOptions:
    """How an object is measured: the options that pose, invariants and alignment share.

    Every public function that measures an object takes ``options=MeasureOptions(...)`` and the same
    names as keywords (a keyword overrides the bag); :meth:`merged` checks them by name, so a wrong
    name or type is an :class:`~invpose.errors.InputError` that names the option.

    Parameters
    ----------
    mode : {"auto", "solid", "surface", "points"}
        Mesh density: ``"solid"`` (unit density inside a watertight mesh), ``"surface"`` (unit area
        density on the triangles), ``"points"`` (the vertices as points); ``"auto"``: solid when
        watertight, else surface (for a pair, one mode for both inputs).
    background : "default", "auto", "otsu", "noise", None, float, or a pair of these (a, b)
        Volumes: the background model (:func:`invpose.background.with_background`). ``"default"`` is
        ``"auto"`` for scanner files (NIfTI, DICOM, TIFF) and raw values for computed arrays.
    mask : ndarray of shape (I, J, K), path, None, or a pair (mask_a, mask_b)
        Volumes: a binary mask on the volume's own grid.
    spacing : sequence of 3 floats, optional
        Voxel size of an array volume (world = index x spacing); not with ``affine``.
    affine : ndarray of shape (4, 4), optional
        Voxel index -> world coordinates of an array volume.
    weights : ndarray of shape (N,), optional
        Point weights (point sets only).
    signed : bool
        Allow negative densities and weights.
    force : bool
        Allow ``mode="solid"`` on a mesh that is not watertight (its moments then depend on the origin).
    exact : bool
        Volumes: exact (float64 throughout, slower) moment sums.

    Examples
    --------
    >>> from invpose.density import MeasureOptions
    >>> opts = MeasureOptions(mode="surface")
    >>> opts.merged(signed=True).signed, opts.merged(signed=True).mode
    (True, 'surface')
    >>> MeasureOptions().merged(colour=1)
    Traceback (most recent call last):
    ...
    invpose.errors.UnknownOptionError: unknown measuring option 'colour'; the options are mode, background, ...
    """

    mode: str = "auto"
    background: Any = "default"
    mask: Any = None
    spacing: Any = None
    affine: Any = None
    weights: Any = None
    signed: bool = False
    force: bool = False
    exact: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.mode, str) or self.mode not in MODES:
            raise InputError(f"unknown mode {self.mode!r}: use auto, solid, surface or points")
        for name in ("signed", "force", "exact"):
            value = getattr(self, name)
            if not isinstance(value, (bool, np.bool_)):
                raise InputError(f"{name} must be True or False, got {value!r}")
            object.__setattr__(self, name, bool(value))

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The option names, in order.

        Returns
        -------
        tuple of str

        Examples
        --------
        >>> from invpose.density import MeasureOptions
        >>> MeasureOptions.names()[:3]
        ('mode', 'background', 'mask')
        """
        return tuple(f.name for f in fields(cls))

    def merged(self, **keywords: Any) -> MeasureOptions:
        """These options with some replaced by keyword, each checked by name.

        Parameters
        ----------
        **keywords
            Any of :meth:`names`.

        Returns
        -------
        MeasureOptions

        Raises
        ------
        InputError
            A value of the wrong type, or an unknown name (then an
            :class:`~invpose.errors.UnknownOptionError`, which is also a ``TypeError``).

        Examples
        --------
        >>> from invpose.density import MeasureOptions
        >>> opts = MeasureOptions(exact=True).merged(mode="points")
        >>> opts.mode, opts.exact
        ('points', True)
        """
        known = self.names()
        for name in keywords:
            if name not in known:
                raise UnknownOptionError(f"unknown measuring option {name!r}; the options are {', '.join(known)}")
        return replace(self, **keywords) if keywords else self

    def pick(self, *names: str) -> dict[str, Any]:
        """Some of the options as keywords for a lower-level call.

        Parameters
        ----------
        *names : str
            Option names.

        Returns
        -------
        dict

        Examples
        --------
        >>> from invpose.density import MeasureOptions
        >>> MeasureOptions(signed=True).pick("mode", "signed")
        {'mode': 'auto', 'signed': True}
        """
        return {name: getattr(self, name) for name in names}


def measure_options(options: MeasureOptions | None = None, **keywords: Any) -> MeasureOptions:
    """The options a measuring function was called with: the bag ``options`` with ``keywords`` over it.

    Parameters
    ----------
    options : MeasureOptions, optional
        The bag (default: all defaults).
    **keywords
        Option names (:meth:`MeasureOptions.names`) overriding the bag.

    Returns
    -------
    MeasureOptions

    Raises
    ------
    InputError
        ``options`` is not a :class:`MeasureOptions`, or a keyword is unknown or of the wrong type.

    Examples
    --------
    >>> from invpose.density import measure_options
    >>> measure_options(None, mode="solid").mode
    'solid'
    """
    if options is None:
        options = MeasureOptions()
    elif not isinstance(options, MeasureOptions):
        raise InputError(f"options must be a MeasureOptions, got {type(options).__name__}")
    return options.merged(**keywords)


def density_kind(d: Density) -> str:
    """What a density is, as the JSON's ``inputs[i].mode`` says it.

    Parameters
    ----------
    d : Volume, Mesh or PointSet

    Returns
    -------
    {"volume", "solid", "surface", "points"}
        A mesh's density mode, else the kind.

    Examples
    --------
    >>> from invpose.density import density_kind
    >>> density_kind(as_density(np.ones((2, 2, 2)))), density_kind(as_density(np.zeros((4, 3))))
    ('volume', 'points')
    """
    if isinstance(d, Mesh):
        return d.mode
    return "points" if isinstance(d, PointSet) else "volume"


def joint_mode(da: Density, db: Density) -> str | None:
    """The one mesh density mode two inputs are measured in (None: nothing to decide).

    Two meshes: solid only when both are watertight, else surface for both (a mesh and its re-exported
    watertight copy must not be measured solid vs surface). A mesh against a point set: surface. A mesh
    against a volume: solid where the mesh is watertight.

    Parameters
    ----------
    da, db : Volume, Mesh or PointSet

    Returns
    -------
    {"solid", "surface"} or None

    Examples
    --------
    >>> from invpose.datasets import sample_mesh
    >>> from invpose.density import joint_mode
    >>> m = as_density(sample_mesh())
    >>> joint_mode(m, m), joint_mode(m, as_density(np.zeros((4, 3)))), joint_mode(as_density(np.zeros((4, 3))),
    ...                                                                            as_density(np.ones((4, 3))))
    ('solid', 'surface', None)
    """
    meshes = [d for d in (da, db) if isinstance(d, Mesh)]
    if not meshes:
        return None
    if any(isinstance(d, PointSet) for d in (da, db)):
        return "surface"
    if any(isinstance(d, Volume) for d in (da, db)):
        return "solid" if all(m.watertight for m in meshes) else None
    return "solid" if all(m.watertight for m in meshes) else "surface"
