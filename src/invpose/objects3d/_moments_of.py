"""The moments a 3-D object contributes to pose, invariants and alignment, computed once.

:func:`prepare_density` turns what a user holds (a path, an array, a mesh, an image) into the density
that is measured: a scanner volume goes through the background model (:mod:`invpose.background`) by
default, a computed array does not; a mask restricts a volume; meshes get a density mode.
:func:`object_moments` measures it: the moments about the centroid (the first-order moments
normalized to zero, as Canterakis (1995), Sec. 2 assumes) and their spherical moments ``hat F_nl`` by
Canterakis (1995), eq. (6), one vector per subspace (eq. (21)).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from collections.abc import Callable
from typing import Any

import numpy as np

from ..background import with_background
from ..density import Density, MeasureOptions, Volume, as_density, density_kind, measure_options
from ..errors import InputError
from ..moments.geometric import _check_order, centroid, moments_about_centroid, translate_moments
from ..moments.spherical import spherical_moment_set


@dataclass(frozen=True, eq=False)
class ObjectMoments:
    """Central moments of one object and what is derived from them.

    Attributes
    ----------
    central : ndarray of shape (N+1, N+1, N+1)
        Geometric moments about the centroid.
    centroid : ndarray of shape (3,)
        World coordinates of the centre of mass.
    mass : float
        ``M_000``.
    radius : float
        Root mean squared distance from the centroid (rotation invariant).
    spherical : dict (n, l) -> complex ndarray (2l+1,)
        ``hat F_nl`` of the centred object for ``2 <= n <= N``.
    info : dict
        How the object was measured: ``"mode"`` (``"solid"``, ``"surface"``, ``"points"``,
        ``"volume"``), ``"background"`` (``{"level", "kept_fraction", "method"}`` or None), ``"mask"``
        (path or ``"array"`` or None), ``"notes"`` (warnings from the checks).
    """

    central: np.ndarray
    centroid: np.ndarray
    mass: float
    radius: float
    spherical: dict[tuple[int, int], np.ndarray]
    info: dict[str, Any] = field(default_factory=dict)
    _cache: dict[Any, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    def cached(self, key: Any, compute: Callable[[], Any]) -> Any:
        """``compute()`` once per ``key`` for this object (normal forms, principal axes): what is
        derived from the moments alone is not recomputed by every caller of one alignment."""
        if key not in self._cache:
            self._cache[key] = compute()
        return self._cache[key]

    @property
    def order(self) -> int:
        return self.central.shape[0] - 1

    def scale(self, n: int) -> float:
        """``m0 r^n``: the natural size of order-``n`` moments."""
        return abs(self.mass) * self.radius**n


def check_order(order: Any, who: str, keyword: str = "order") -> int:
    """``order`` as an int from 3 to 64, or an :class:`InputError` that names the keyword.

    Parameters
    ----------
    order : Any
        What the caller passed.
    who : str
        Who needs it, for the message (``"align"``, ``"pose and invariants"``).
    keyword : str
        The keyword's name.

    Returns
    -------
    int

    Examples
    --------
    >>> from invpose.objects3d._moments_of import check_order
    >>> check_order(np.int64(4), "align")
    4
    """
    try:
        order = _check_order(order)  # an integer from 0 to 64, as geometric_moments takes
    except InputError:
        raise InputError(f"{keyword} must be an integer from 3 to 64 (the moment order), got {order!r}") from None
    if order < 3:
        raise InputError(f"{who} {'needs' if who == 'align' else 'need'} moments of order >= 3")
    return order


def prepare_density(obj: Any, options: MeasureOptions | None = None, **measure: Any
                    ) -> tuple[Density, dict[str, Any]]:
    """The density to measure and how it was made (the ``info`` of :class:`ObjectMoments`).

    The two steps of :func:`read_density` (the input read once) and :func:`measured_density` (the
    background model and the mask); :func:`invpose.align` runs them apart, to decide one mesh mode
    for both inputs in between.

    Parameters
    ----------
    obj : path, ndarray, trimesh mesh, density, ...
    options : MeasureOptions, optional
        ``background`` and ``mask`` apply to volumes only (see
        :func:`invpose.background.with_background`; ``"default"`` is ``"auto"`` for scanner files and
        raw values for computed arrays); ``mode``, ``spacing``, ``affine``, ``weights``, ``signed``,
        ``force`` go to :func:`invpose.io.as_object`, which turns what a user holds into a density.
        ``exact`` is not used here.
    **measure
        The same options as keywords, over ``options``.

    Returns
    -------
    density : Volume, Mesh or PointSet
    info : dict
        ``mode``, ``background`` (the model as a dict, or None), ``mask``, ``notes``, ``voxel``.
    """
    opts = measure_options(options, **measure)
    d, info = read_density(obj, opts)
    return measured_density(d, info, opts)


def read_density(obj: Any, opts: MeasureOptions) -> tuple[Density, dict[str, Any]]:
    """Step 1 of :func:`prepare_density`: what the user holds as a density, read once (io -> density).

    Parameters
    ----------
    obj : path, ndarray, trimesh mesh, density, ...
    opts : MeasureOptions
        ``mode``, ``spacing``, ``affine``, ``weights``, ``signed``, ``force`` are used here.

    Returns
    -------
    density : Volume, Mesh or PointSet
    info : dict
        ``mode``, ``voxel`` (volumes); ``background`` and ``mask`` None until :func:`measured_density`.
    """
    from ..io import as_object

    kw = opts.pick("mode", "spacing", "affine", "weights", "signed", "force")
    raw = _raw_array_volume(obj, opts.background, opts.mask)
    # a computed array is seen as it is: its value checks ride on the moment pass (one read of the
    # voxels); the notes are taken from the density when its moments are (:func:`_from_central`)
    d = as_object(obj, **kw) if not raw else as_density(obj, check_values=False, **kw)
    info: dict[str, Any] = {"mode": density_kind(d), "background": None, "mask": None, "notes": []}
    if isinstance(d, Volume):
        info["voxel"] = float(abs(np.linalg.det(d.affine[:3, :3])) ** (1.0 / 3.0))
    if raw:
        info[_PENDING] = d
    return d, info


def measured_density(d: Density, info: dict[str, Any], opts: MeasureOptions) -> tuple[Density, dict[str, Any]]:
    """Step 2 of :func:`prepare_density`: a volume's background model and mask (other kinds unchanged).

    Parameters
    ----------
    d : Volume, Mesh or PointSet
        From :func:`read_density`.
    info : dict
        Its ``info`` from :func:`read_density` (updated in a copy).
    opts : MeasureOptions
        ``background``, ``mask`` and ``signed`` are used here.

    Returns
    -------
    density : Volume, Mesh or PointSet
    info : dict
    """
    from ..io import mask_array

    background, mask = opts.background, opts.mask
    info = dict(info)
    if _PENDING in info:
        return d, info  # a raw array: measured as it is
    if isinstance(d, Volume):
        mask_arr = None
        if mask is not None:
            mask_arr = mask_array(mask)
            info["mask"] = str(mask) if isinstance(mask, (str, os.PathLike)) else "array"
        if opts.signed and (background == "default" or background is None) and mask_arr is None:
            return d, info  # signed weights are the density as given
        raw = d
        d, model = with_background(d, background, mask_arr)
        info["background"] = None if model is None else model.as_dict()
        if (model is not None and background in ("default", "auto") and model.kept_fraction < MIN_KEPT
                and not _border_is_background(raw)):
            # an automatic level that keeps almost nothing explains no object: the object fills the field
            # of view (no background ring), so its raw values are its density
            d, _ = with_background(raw, None, mask_arr)
            reason = (f"the automatic level {model.level:.4g} kept only {model.kept_fraction:.2%} of the voxels: "
                      "the object fills the field of view, raw values used")
            info["background"] = {**model.as_dict(), "level": None, "method": "none", "reason": reason}
            d = replace(d, notes=d.notes + (reason,), check_values=False)  # its values were checked
        info["notes"] = list(d.notes)
    elif mask is not None:
        raise InputError("a mask applies to volumes only")
    elif background not in ("default", None):
        raise InputError("a background level applies to volumes only")
    return d, info


#: An automatic background level that keeps less than this fraction of a scan's voxels, on a scan whose
#: border is not background-like (:func:`_border_is_background`), is not used: the object fills the
#: field of view (a scan cropped to the head or the brain has no background ring).
MIN_KEPT = 0.005

#: The border of a scan's grid is background-like where its median is below this fraction of the scan's
#: bright voxels, i.e. air and noise around a head, not tissue cut by the field of view. The bright
#: voxels: the :data:`BRIGHT_VOXELS`-th brightest (at least 0.01% of the grid), inside the object even
#: where the object is 0.5% of the grid (the 99.5th percentile fell into the noise there, and a small
#: object in a noisy field was taken for one that fills it), and above a few hot voxels.
BORDER_RATIO = 0.2
BRIGHT_VOXELS = 64


def _border_is_background(vol: Volume) -> bool:
    """Whether the six faces of the grid look like background (their median far below the bright voxels).

    A scan cropped to its object has tissue on its border; a scan with a background ring has air."""
    from ..background import subsample, upper_percentile

    data = vol.data
    faces = [data[0], data[-1], data[:, 0], data[:, -1], data[:, :, 0], data[:, :, -1]]
    border = np.concatenate([np.asarray(f, dtype=float).ravel() for f in faces])
    sample = subsample(data)
    k = max(BRIGHT_VOXELS, 1e-4 * sample.size)
    top = upper_percentile(sample, max(50.0, 100.0 * (1.0 - k / max(sample.size, 1))))
    return not top > 0 or float(np.median(border)) < BORDER_RATIO * top


#: Central moments above this overflow the products pose and invariants form (squares of third-order
#: spherical moments); a scanner volume in HU over 10^7 voxels of (100 mm)^4 stays below 1e20.
MAX_MOMENT = 1e150

#: key of ``info`` holding a density whose value checks wait for its moment pass (removed by
#: :func:`_from_central`, which copies the density's notes into ``info["notes"]``)
_PENDING = "_pending_density"


def _raw_array_volume(obj: Any, background: Any, mask: Any) -> bool:
    """A plain 3-D numeric ndarray measured as it is (no background model, no mask)."""
    return (isinstance(obj, np.ndarray) and obj.ndim == 3 and obj.dtype.kind in "biuf" and mask is None
            and (background is None or (isinstance(background, str) and background == "default")))


def object_moments(
    obj: Any,
    order: int = 4,
    *,
    options: MeasureOptions | None = None,
    **measure: Any,
) -> ObjectMoments:
    """Central moments up to ``order`` (>= 3) of any accepted object (see :func:`prepare_density`).

    Parameters
    ----------
    obj : path, ndarray volume (I, J, K), ndarray points (N, 3), trimesh mesh, or an invpose density
    order : int
        Highest moment order (>= 3).
    options : MeasureOptions, optional
        How the object is measured (:class:`~invpose.density.MeasureOptions`).
    **measure
        The same options as keywords, over ``options`` (checked by name).

    Returns
    -------
    ObjectMoments


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995,
       eq. (6) (spherical from geometric moments) and eq. (21).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.objects3d import object_moments
    >>> pts, w = sample_points(n=500)
    >>> moms = object_moments(pts + [5.0, 0.0, 0.0], 4, weights=w)
    >>> moms.order, sorted(moms.spherical)[:3]
    (4, [(2, 0), (2, 2), (3, 1)])
    >>> print(np.round(moms.centroid, 9) + 0.0)
    [5. 0. 0.]
    """
    if isinstance(obj, ObjectMoments):
        return obj
    check_order(order, "pose and invariants")
    opts = measure_options(options, **measure)
    dens, info = prepare_density(obj, opts)
    Mc, c = moments_about_centroid(dens, order, exact=opts.exact)
    return _from_central(Mc, c, info)


def object_moments_from_geometric(M: np.ndarray) -> ObjectMoments:
    """:class:`ObjectMoments` from raw geometric moments ``M`` (about the world origin).

    Centring far from the origin loses digits at high order (cancellation); objects passed to
    :func:`object_moments` are centred from moments about a point of their own instead.

    Parameters
    ----------
    M : ndarray of shape (N+1, N+1, N+1), N >= 3
        Geometric moments about the world origin.

    Returns
    -------
    ObjectMoments

    Examples
    --------
    >>> from invpose.objects3d import object_moments_from_geometric
    >>> from invpose.datasets import sample_points
    >>> pts, w = sample_points(n=500)
    >>> moms = object_moments_from_geometric(invpose.geometric_moments(pts + [5.0, 0.0, 0.0], 4, weights=w))
    >>> print(np.round(moms.centroid, 9) + 0.0)
    [5. 0. 0.]
    """
    if not float(M[0, 0, 0]) > 0:
        raise InputError("the object has no positive mass")
    c = centroid(M)
    return _from_central(translate_moments(M, -c), c)


def _from_central(Mc: np.ndarray, c: np.ndarray, info: dict[str, Any] | None = None) -> ObjectMoments:
    if not (np.isfinite(Mc).all() and np.isfinite(c).all()) or float(np.max(np.abs(Mc))) > MAX_MOMENT:
        raise InputError("numbers too large (overflow): the object's moments exceed what pose and invariants can "
                         "square; rescale its values or coordinates")
    m0 = float(Mc[0, 0, 0])
    if not m0 > 0:
        raise InputError("the object has no positive mass")
    if m0 < 1e-290 or float(np.max(np.abs(Mc))) < 1e-290:
        raise InputError("numbers too small (underflow): the object's moments vanish in floating point; rescale its "
                         "values or coordinates")
    r2 = (Mc[2, 0, 0] + Mc[0, 2, 0] + Mc[0, 0, 2]) / m0
    if not r2 > 0:
        raise InputError("the object has no extent (all mass at one point)")
    order = Mc.shape[0] - 1
    Fs = {k: v for k, v in spherical_moment_set(Mc, order).items() if k[0] >= 2}
    info = dict(info or {})
    pending = info.pop(_PENDING, None)
    if pending is not None:  # its checks ran on the moment pass: their notes now
        info["notes"] = list(pending.notes)
    return ObjectMoments(Mc, c, m0, float(np.sqrt(r2)), Fs, info)
