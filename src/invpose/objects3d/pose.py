"""Pose: the rotoreflection and translation that carry an object's normal form onto it.

``pose(obj)`` returns ``Pose(rotation, translation, ...)`` with ``x_world = rotation @ x_normal +
translation``; the translation is the centroid. Two closed forms are combined by their conditioning
(measured in ``docs/objects3d.md``):

* ``"principal"``: principal axes (order 2) with third-order signs and parity
  (:mod:`~invpose.objects3d.principal`), chosen where the second-moment eigenvalues are well separated
  (relative gap > ``gap_tol``): the more robust choice on resampled real data;
* ``"canterakis"``: the third-order normalization of 000 Sec. 5-6
  (:mod:`~invpose.objects3d.canterakis`), exact on exact data and the only closed form where the
  inertia ellipsoid is (nearly) a sphere.

``method="auto"`` picks the first that applies and falls back to the other when the first is
degenerate. :func:`invpose.align` refines the composed rotation by least squares afterwards.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ..errors import InputError
from .canterakis import canterakis_normalization
from .moments_of import ObjectMoments, object_moments
from .principal import PrincipalResult, eigen_gap, principal_axes_from_moments

Method = Literal["auto", "principal", "canterakis"]
#: Relative eigenvalue gap above which principal axes are used (method="auto").
GAP_TOL = 0.05
#: Normalized third-order size above which principal-axis signs are trusted (method="auto").
SIGN_TOL = 0.05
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
        ``"principal"`` or ``"canterakis"``: the path taken.
    details : dict
        Per-method conditioning numbers and intermediate values.
    warnings : tuple of str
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


def choose_method(moms: list[ObjectMoments], gap_tol: float = GAP_TOL) -> str:
    """``"principal"`` when every object's second-moment eigenvalue gap exceeds ``gap_tol`` and its
    principal-axis signs are well determined, else ``"canterakis"``."""
    for m in moms:
        pr = principal_axes_of(m)
        if not (eigen_gap(pr.eigenvalues) > gap_tol and pr.conditioning["sign"] > SIGN_TOL):
            return "canterakis"
    return "principal"


def pose_from_moments(moms: ObjectMoments, *, method: Method = "auto", proper_only: bool = False) -> Pose:
    """:func:`pose` from precomputed :class:`ObjectMoments`."""
    chosen = choose_method([moms]) if method == "auto" else method
    order = [chosen] + ([m for m in ("principal", "canterakis") if m != chosen] if method == "auto" else [])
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
    mode: str = "auto",
    background: Any = "default",
    mask: Any = None,
    spacing: Any = None,
    affine: Any = None,
    weights: Any = None,
    signed: bool = False,
    force: bool = False,
    exact: bool = False,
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
    method : {"auto", "principal", "canterakis"}
        The path (see the module docstring); ``"auto"`` decides by conditioning.
    order : int
        Moment order computed (>= 3).
    mode, background, mask, spacing, affine, weights, signed, force, exact
        How the object is measured (:func:`~invpose.objects3d.moments_of.object_moments`): scanner
        volumes go through the background model by default.

    Returns
    -------
    Pose
        ``x_world = rotation @ x_normal + translation``; ``degenerate`` with a ``reason`` when the
        object's symmetry leaves the pose undetermined.
    """
    if proper_only and allow_reflection:
        raise InputError("proper_only and allow_reflection contradict each other")
    moms = object_moments(obj, order=order, mode=mode, background=background, mask=mask, spacing=spacing,
                          affine=affine, weights=weights, signed=signed, force=force, exact=exact)
    return pose_from_moments(moms, method=method, proper_only=not allow_reflection)


def principal_axes_of(moms: ObjectMoments, proper_only: bool = False) -> PrincipalResult:
    """:func:`~invpose.objects3d.principal.principal_axes_from_moments` of ``moms.central``, computed
    once per object (:meth:`ObjectMoments.cached`)."""
    return moms.cached(("principal", proper_only), lambda: principal_axes_from_moments(moms.central, proper_only=proper_only))


def _pose_by(moms: ObjectMoments, name: str, proper_only: bool) -> Pose:
    """The pose by one closed form, computed once per object and arguments (:meth:`ObjectMoments.cached`)."""
    return moms.cached(("pose", name, bool(proper_only)), lambda: _compute_pose(moms, name, proper_only))


def _compute_pose(moms: ObjectMoments, name: str, proper_only: bool) -> Pose:
    if name == "canterakis":
        # the spherical moments and the scale are already in moms: no second pass over M
        res = canterakis_normalization(moms.spherical[(3, 1)], moms.spherical[(3, 3)], moms.scale(3), proper_only=proper_only)
        cond = float(min(res.conditioning.values()))
        details: dict[str, Any] = {"canterakis": dict(res.conditioning), "pre_rotated": res.pre_rotated, "lambda": res.lam}
        R = res.rotation
    elif name == "principal":
        res = principal_axes_of(moms, proper_only)  # type: ignore[assignment]
        cond = float(min(res.conditioning.values()))
        details = {"principal": dict(res.conditioning), "eigenvalues": res.eigenvalues.tolist()}  # type: ignore[attr-defined]
        R = res.rotation
    else:
        raise ValueError(f"unknown method {name!r}: use auto, principal or canterakis")
    warnings: tuple[str, ...] = ()
    if not res.degenerate and cond < WEAK_TOL:
        warnings = (f"weakly determined pose ({name} conditioning {cond:.2e}): sensitive to noise",)
    refl = bool(not res.degenerate and np.linalg.det(R) < 0)
    return Pose(R, moms.centroid.copy(), refl, cond, bool(res.degenerate), res.reason, name, details, warnings)


def _with_warning(p: Pose, w: str) -> Pose:
    return Pose(p.rotation, p.translation, p.reflection, p.conditioning, p.degenerate, p.reason, p.method, p.details, p.warnings + (w,))
