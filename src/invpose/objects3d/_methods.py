"""The closed-form normalization methods of 3-D objects: one table that every caller reads.

:data:`METHODS` maps a name to a :class:`NormalizationMethod`, in priority order. It is the only
place that lists the methods:

* :func:`invpose.pose` and :func:`invpose.align` accept ``method=`` any of its names (or ``"auto"``);
* ``"auto"`` takes the first method whose :attr:`~NormalizationMethod.applies` test accepts every
  object, and falls back along the table when the chosen one is degenerate (:func:`fallback_order`);
* :func:`invpose.objects3d._hypotheses.candidates` collects every method's hypotheses;
* the CLI's ``--method`` choices and help text are built from the names and descriptions.

Adding a method means adding one entry here (``docs/extending.md``). The entries:

* ``"principal"``: principal axes (order 2) with third-order signs and parity
  (:mod:`~invpose.objects3d.principal`), used where the second-moment eigenvalues are well
  separated (relative gap > :data:`GAP_TOL`) and the axis signs well determined (> :data:`SIGN_TOL`):
  the more robust choice on resampled real data (measured in ``docs/objects3d.md``);
* ``"canterakis"``: the third-order normalization of Canterakis (1995), Sec. 5-6, eq. (25) to
  eq. (32) (:mod:`~invpose.objects3d.canterakis`), exact on exact data and the only closed form where
  the inertia ellipsoid is (nearly) a sphere; it applies to every object (the last resort of ``"auto"``).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from .canterakis import canterakis_normalization
from .principal import PrincipalResult, _eigen_gap, principal_axes_pair

if TYPE_CHECKING:
    from ._moments_of import ObjectMoments

#: Relative eigenvalue gap above which principal axes are used (method="auto").
GAP_TOL = 0.05
#: Normalized third-order size above which principal-axis signs are trusted (method="auto").
SIGN_TOL = 0.05
#: Principal axes count as defined (for sign hypotheses) above this relative eigenvalue gap.
AXES_TOL = 1e-3

#: A candidate rotation between two objects: ``(label, R)`` with ``R`` of shape (3, 3), ``x_b = R x_a``.
Hypothesis = tuple[str, np.ndarray]


@dataclass(frozen=True)
class NormalForm:
    """What one closed form says about one object.

    Attributes
    ----------
    rotation : ndarray of shape (3, 3)
        Orthogonal: ``object = rotation . normal form`` (``det = -1`` for a mirrored normal form).
    conditioning : float
        Scale-free size of the smallest quantity the method divides by (0 = undetermined).
    degenerate : bool
    reason : str
        Why the normal form is undetermined (empty when it is not).
    details : dict
        Per-method conditioning numbers and intermediate values (reported in ``Pose.details``).
    """

    rotation: np.ndarray
    conditioning: float
    degenerate: bool
    reason: str = ""
    details: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class NormalizationMethod:
    """One closed-form normalization method.

    Attributes
    ----------
    name : str
        The key in :data:`METHODS`, the ``method=`` value and the CLI's ``--method`` choice.
    normal_form : callable ``(moms: ObjectMoments, proper_only: bool) -> NormalForm``
        The object's normal form; with ``proper_only`` a proper rotation (``det = +1``).
    applies : callable ``(moms: list[ObjectMoments]) -> bool``
        The conditioning test of ``method="auto"``: True when the method is well conditioned for
        every object of the list (one object for a pose, two for an alignment).
    hypotheses : callable ``(ma: ObjectMoments, mb: ObjectMoments) -> list[Hypothesis]``
        Candidate rotations ``x_b = R x_a`` that the moment residual decides between
        (:mod:`~invpose.objects3d._hypotheses`); either parity, the caller keeps the ones it needs.
    description : str
        One line for the CLI's help text.
    """

    name: str
    normal_form: Callable[[ObjectMoments, bool], NormalForm]
    applies: Callable[[list[ObjectMoments]], bool]
    hypotheses: Callable[[ObjectMoments, ObjectMoments], list[Hypothesis]]
    description: str


def principal_axes_of(moms: ObjectMoments, proper_only: bool = False) -> PrincipalResult:
    """:func:`~invpose.objects3d.principal.principal_axes_from_moments` of ``moms.central``, computed
    once per object (:meth:`ObjectMoments.cached`)."""
    return moms.cached(("principal",), lambda: principal_axes_pair(moms.central))[1 if proper_only else 0]


def normal_form_of(moms: ObjectMoments, name: str, proper_only: bool) -> NormalForm:
    """The normal form of ``moms`` by method ``name``, computed once per object and arguments."""
    method = get_method(name)
    return moms.cached(("normal form", name, bool(proper_only)), lambda: method.normal_form(moms, bool(proper_only)))


def _principal_form(moms: ObjectMoments, proper_only: bool) -> NormalForm:
    res = principal_axes_of(moms, proper_only)
    return NormalForm(res.rotation, float(min(res.conditioning.values())), bool(res.degenerate), res.reason,
                      {"principal": dict(res.conditioning), "eigenvalues": res.eigenvalues.tolist()})


def _principal_applies(moms: list[ObjectMoments]) -> bool:
    for m in moms:
        pr = principal_axes_of(m)
        if not (_eigen_gap(pr.eigenvalues) > GAP_TOL and pr.conditioning["sign"] > SIGN_TOL):
            return False
    return True


def _principal_hypotheses(ma: ObjectMoments, mb: ObjectMoments) -> list[Hypothesis]:
    """Every sign choice of the principal axes, where both objects' axes are defined (gap > :data:`AXES_TOL`)."""
    va, vb = principal_axes_of(ma), principal_axes_of(mb)
    if not min(va.conditioning["gap"], vb.conditioning["gap"]) > AXES_TOL:
        return []
    out = []
    for d in itertools.product((1, -1), repeat=3):
        label = "principal" if d == (1, 1, 1) else f"principal (signs {d[0]:+d}{d[1]:+d}{d[2]:+d})"
        out.append((label, vb.rotation @ np.diag(np.array(d, dtype=float)) @ va.rotation.T))
    return out


def _canterakis_form(moms: ObjectMoments, proper_only: bool) -> NormalForm:
    # the spherical moments and the scale are already in moms: no second pass over M
    res = canterakis_normalization(moms.spherical[(3, 1)], moms.spherical[(3, 3)], moms.scale(3),
                                   proper_only=proper_only)
    return NormalForm(res.rotation, float(min(res.conditioning.values())), bool(res.degenerate), res.reason,
                      {"canterakis": dict(res.conditioning), "pre_rotated": res.pre_rotated, "lambda": res.lam})


def _canterakis_hypotheses(ma: ObjectMoments, mb: ObjectMoments) -> list[Hypothesis]:
    """Canterakis' proper normal forms, and the mirror image through b's centre in that frame."""
    qa, qb = normal_form_of(ma, "canterakis", True), normal_form_of(mb, "canterakis", True)
    if qa.degenerate or qb.degenerate:
        return []
    return [("canterakis-proper", qb.rotation @ qa.rotation.T),
            ("canterakis-mirrored", qb.rotation @ np.diag([1.0, 1.0, -1.0]) @ qa.rotation.T)]


#: The methods, in priority order (``method="auto"`` tries them in this order).
METHODS: dict[str, NormalizationMethod] = {
    "principal": NormalizationMethod(
        "principal", _principal_form, _principal_applies, _principal_hypotheses,
        "principal axes with third-order signs (used where the inertia eigenvalues are well separated)"),
    "canterakis": NormalizationMethod(
        "canterakis", _canterakis_form, lambda moms: True, _canterakis_hypotheses,
        "Canterakis' third-order normal form (exact; also for a spherical inertia ellipsoid)"),
}


def method_names() -> tuple[str, ...]:
    """The registered method names, in priority order."""
    return tuple(METHODS)


def get_method(name: str) -> NormalizationMethod:
    """The method called ``name``; :class:`~invpose.errors.InputError` naming the valid ones otherwise."""
    try:
        return METHODS[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown method {name!r}: use one of {', '.join(('auto', *METHODS))}") from None


def check_method(name: str) -> str:
    """``name`` when it is ``"auto"`` or a registered method, else :class:`~invpose.errors.InputError`."""
    if name != "auto":
        get_method(name)
    return name


def choose_method(moms: list[ObjectMoments]) -> str:
    """The first method in :data:`METHODS` whose conditioning test accepts every object (the last one
    when none does)."""
    return next((n for n, m in METHODS.items() if m.applies(moms)), list(METHODS)[-1])


def fallback_order(chosen: str) -> list[str]:
    """The other methods, in priority order: what ``"auto"`` tries when ``chosen`` is degenerate."""
    return [n for n in METHODS if n != chosen]


def method_help() -> str:
    """The CLI's ``--method`` help: ``auto`` and every method's description."""
    parts = [f"{n}: {m.description}" for n, m in METHODS.items()]
    return "closed form for the start; auto (default): the first of " + ", ".join(METHODS) + \
        " that is well conditioned for both objects; " + "; ".join(parts)
