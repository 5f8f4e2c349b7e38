"""Pose: the rotoreflection and translation that carry an object's normal form onto it.

``pose(obj)`` returns ``Pose(rotation, translation, ...)`` with ``x_world = rotation @ x_normal +
translation`` (the object is its normal form moved by the rotoreflection, whose action on the moments
is Canterakis (1995), eq. (23)); the translation is the centroid. The closed forms are the entries of
:data:`~invpose.objects3d._methods.METHODS` (``"principal"``: principal axes with third-order signs;
``"canterakis"``: the third-order normal form of Canterakis (1995), Sec. 5-6), combined by
their conditioning (measured in ``docs/objects3d.md``): ``method="auto"`` picks the first that applies
and falls back along the table when it is degenerate. :func:`invpose.align` refines the composed
rotation by least squares afterwards.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..density import MeasureOptions, measure_options
from ..errors import InputError
from ._methods import check_method, choose_method, fallback_order, normal_form_of
from ._moments_of import ObjectMoments, object_moments

#: A method name: ``"auto"`` or a key of :data:`~invpose.objects3d._methods.METHODS`.
Method = str
#: Below this (but above the degenerate threshold) a warning says the answer is fragile.
WEAK_TOL = 1e-3


@dataclass(frozen=True)
class Pose:
    """An object's pose relative to its normal form.

    Attributes
    ----------
    rotation : ndarray of shape (3, 3)
        Orthogonal; ``det = -1`` when the object is a mirrored normal form (``reflection``).
    translation : ndarray of shape (3,)
        The centroid, world coordinates.
    reflection : bool
    conditioning : float
        Scale-free size of the smallest quantity the chosen method divides by (0 = undetermined).
    degenerate : bool
    reason : str
        Why the pose is undetermined (empty when it is not).
    method : str
        The path taken: a key of :data:`~invpose.objects3d._methods.METHODS`.
    details : dict
        Per-method conditioning numbers and intermediate values.
    warnings : tuple of str

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> pts, w = sample_points(n=300)
    >>> p = invpose.pose(pts, weights=w)
    >>> p.rotation.shape, p.reflection, p.degenerate, bool(np.allclose(p.translation, pts.T @ w / w.sum()))
    ((3, 3), False, False, True)
    """

    rotation: np.ndarray
    translation: np.ndarray
    reflection: bool
    conditioning: float
    degenerate: bool
    reason: str = ""
    method: str = ""
    details: dict[str, Any] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()


def pose_from_moments(moms: ObjectMoments, *, method: Method = "auto", proper_only: bool = False) -> Pose:
    """:func:`pose` from precomputed :class:`ObjectMoments`.

    Parameters
    ----------
    moms : ObjectMoments
        From :func:`~invpose.objects3d._moments_of.object_moments` (order >= 3).
    method : str, keyword-only
        As :func:`pose`.
    proper_only : bool, keyword-only
        A proper rotation only (``det = +1``).

    Returns
    -------
    Pose


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995, Sec. 5-6.

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.objects3d import object_moments, pose_from_moments
    >>> pts, w = sample_points(n=500)
    >>> moms = object_moments(pts, 4, weights=w)
    >>> bool(np.allclose(pose_from_moments(moms).rotation, invpose.pose(pts, weights=w).rotation))
    True
    """
    chosen = choose_method([moms]) if check_method(method) == "auto" else method
    order = [chosen] + (fallback_order(chosen) if method == "auto" else [])
    first = None
    for name in order:
        p = _pose_by(moms, name, proper_only)
        if not p.degenerate:
            if first is not None:
                p = _with_warning(p, f"{first.method} was degenerate ({first.reason}); used {name}")
            return p
        first = first or p
    return first  # type: ignore[return-value]


def pose(
    obj: Any,
    *,
    allow_reflection: bool = False,
    proper_only: bool | None = None,
    method: Method = "auto",
    order: int = 4,
    options: MeasureOptions | None = None,
    **measure: Any,
) -> Pose:
    """The rotation (or, with ``allow_reflection``, rotoreflection) and translation carrying the
    object's normal form onto it.

    Parameters
    ----------
    obj : path, ndarray (I, J, K) volume, ndarray (N, 3) points, trimesh mesh, or an invpose density
    allow_reflection : bool
        Allow a mirrored normal form (``det(rotation) = -1``). Default: a proper rotation.
    proper_only : bool, optional
        Accepted for one release as a no-op alias of the default.
    method : {"auto", "principal", "canterakis"} or another key of :data:`~invpose.objects3d._methods.METHODS`
        The path (see the module docstring); ``"auto"`` decides by conditioning.
    order : int
        Moment order computed (>= 3).
    options : MeasureOptions, optional
        How the object is measured (:class:`~invpose.density.MeasureOptions`: ``mode``, ``background``,
        ``mask``, ``spacing``, ``affine``, ``weights``, ``signed``, ``force``, ``exact``); scanner
        volumes go through the background model by default.
    **measure
        The same options as keywords, over ``options``; an unknown name is an
        :class:`~invpose.errors.UnknownOptionError` (an ``InputError`` and a ``TypeError``).

    Returns
    -------
    Pose
        ``x_world = rotation @ x_normal + translation``; ``degenerate`` with a ``reason`` when the
        object's symmetry leaves the pose undetermined.


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995,
       Sec. 5-6 (the normal form) and eq. (23) (its action).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.rotations import angle_between, matrix_from_rotvec
    >>> pts, w = sample_points(n=500)
    >>> R = matrix_from_rotvec([0.2, 0.4, -0.3])
    >>> pa, pb = invpose.pose(pts, weights=w), invpose.pose(pts @ R.T + [1.0, 2.0, 3.0], weights=w)
    >>> pa.method, pa.degenerate, round(angle_between(pb.rotation @ pa.rotation.T, R), 6)
    ('principal', False, 0.0)
    >>> print(np.round(pb.translation - pa.translation, 6) + 0.0)
    [1. 2. 3.]
    """
    if proper_only and allow_reflection:
        raise InputError("proper_only and allow_reflection contradict each other")
    check_method(method)
    moms = object_moments(obj, order=order, options=measure_options(options, **measure))
    return pose_from_moments(moms, method=method, proper_only=not allow_reflection)


def _pose_by(moms: ObjectMoments, name: str, proper_only: bool) -> Pose:
    """The pose by one closed form, computed once per object and arguments (:meth:`ObjectMoments.cached`)."""
    return moms.cached(("pose", name, bool(proper_only)), lambda: _compute_pose(moms, name, proper_only))


def _compute_pose(moms: ObjectMoments, name: str, proper_only: bool) -> Pose:
    nf = normal_form_of(moms, name, proper_only)
    warnings: tuple[str, ...] = ()
    if not nf.degenerate and nf.conditioning < WEAK_TOL:
        warnings = (f"weakly determined pose ({name} conditioning {nf.conditioning:.2e}): sensitive to noise",)
    refl = bool(not nf.degenerate and np.linalg.det(nf.rotation) < 0)
    return Pose(nf.rotation, moms.centroid.copy(), refl, nf.conditioning, nf.degenerate, nf.reason, name,
                dict(nf.details), warnings)


def _with_warning(p: Pose, w: str) -> Pose:
    return replace(p, warnings=p.warnings + (w,))
