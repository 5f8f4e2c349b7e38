"""Complete O(3) (or SO(3)) invariants: the spherical moments of the normal form (Canterakis (1995), Sec. 6).

Once the pose ``R`` of an object is known (Canterakis' third-order normalization), the spherical
moments of its normal form ``R^-1 . f`` are invariant, and together they determine the object's
moments up to the group action: a complete system (Canterakis (1995), Sec. 6; they are computed here through the
action Canterakis (1995), eq. (23) with ``R^-1``, which is the same as the coefficient comparison with
eq. (24)).

Layout of the invariant vector: the mass ``F_00`` first, then for ``n = 2..order``,
``l = n, n-2, ..``: the real parts of ``hat F_nl^m`` for ``m = l..0``, then the imaginary parts for
``m = l..1`` (``m < 0`` follow from eq. (7), and ``hat F_nl^0`` is real): :func:`invariant_layout` and
:func:`invariant_labels`, pure functions of the order.

* ``reflection_invariant=False`` (default): the SO(3) normal form (``eps = +1``); the imaginary parts
  then tell an object from its mirror image ("diskriminant", Canterakis (1995), end of Sec. 5.2);
* ``reflection_invariant=True``: the O(3) normal form (``eps = sgn Im I_33^2``): equal for mirrored copies;
* ``scale_invariant=True``: each order divided by ``m0 r^n`` (``r`` the rms radius), mass -> 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np

from ..density import MeasureOptions, measure_options
from ..errors import DegenerateError, InputError
from ..moments.spherical import invariant_norm, norm_weights, transform_moment_set
from ._moments_of import ObjectMoments, object_moments
from .pose import pose_from_moments


@dataclass(frozen=True)
class Invariants:
    """Complete invariants of one object.

    Attributes
    ----------
    values : ndarray of shape (K,)
        The invariant vector (NaN when ``degenerate``).
    labels : tuple of str
        Names, e.g. ``"F_3,3^2 im"``.
    norms : ndarray of shape (B,)
        ``|F_nl|`` per subspace (:func:`~invpose.moments.spherical.invariant_norm`, Canterakis (1995), eq. 8-9):
        classical (incomplete) O(3) invariants, always defined.
    degenerate : bool
    reason : str
    order : int

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> pts, w = sample_points(n=300)
    >>> inv = invpose.compute_invariants(pts, 3, weights=w)
    >>> inv.order, inv.degenerate, len(inv.values) == len(inv.labels), inv.labels[0]
    (3, False, True, 'F_0,0^0 re')
    """

    values: np.ndarray
    labels: tuple[str, ...]
    norms: np.ndarray
    degenerate: bool
    reason: str
    order: int


def invariant_layout(order: int) -> tuple[tuple[int, int], ...]:
    """The subspaces ``(n, l)`` of the invariant vector, in its order (the mass ``F_00`` comes first, alone).

    ``Q_n = M_nn + M_n,n-2 + ... + M_n0 (n even) or M_n1 (n odd)``
    (Canterakis (1995), Sec. 3.1, the decomposition before eq. (1)): for ``n = 2..order``,
    ``l = n, n-2, ..`` down to 0 or 1. Each ``(n, l)`` holds the spherical moments ``hat F_nl^m``
    (Canterakis (1995), eq. (5)), ``m = -l..l``; ``n = 1`` is absent (the centroid is the origin
    of the normal form). A pure function of the order: nothing is measured.

    Parameters
    ----------
    order : int
        Highest moment order ``n`` (>= 3).

    Returns
    -------
    tuple of (n, l)
        Length ``sum_{n=2..order} (n // 2 + 1)``.


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995, Sec. 3.1 and eq. (5).

    Examples
    --------
    >>> from invpose.objects3d import invariant_layout
    >>> invariant_layout(4)
    ((2, 2), (2, 0), (3, 3), (3, 1), (4, 4), (4, 2), (4, 0))
    """
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 3:
        raise InputError(f"the invariants need an integer order >= 3, got {order!r}")
    return tuple((n, l) for n in range(2, int(order) + 1) for l in range(n, -1, -2))


def invariant_labels(order: int) -> tuple[str, ...]:
    """Names of the entries of the invariant vector (:attr:`Invariants.labels`), a pure function of the order.

    ``"F_0,0^0 re"`` (the mass), then for each ``(n, l)`` of :func:`invariant_layout`: ``"F_n,l^m re"``
    for ``m = l..0`` and ``"F_n,l^m im"`` for ``m = l..1``: the real and imaginary parts of ``hat F_nl^m``
    (Canterakis (1995), eq. (5)); ``m < 0`` follow from eq. (7), and ``hat F_nl^0`` is real.

    Parameters
    ----------
    order : int
        Highest moment order ``n`` (>= 3).

    Returns
    -------
    tuple of str
        Length ``1 + sum (2 l + 1)`` over :func:`invariant_layout` ``(order)``.

    Examples
    --------
    >>> from invpose.objects3d import invariant_labels
    >>> labels = invariant_labels(3)
    >>> len(labels), labels[:3], labels[-1]
    (17, ('F_0,0^0 re', 'F_2,2^2 re', 'F_2,2^1 re'), 'F_3,1^1 im')
    """
    return _labels(invariant_layout(order))


@cache
def _labels(layout: tuple[tuple[int, int], ...]) -> tuple[str, ...]:
    labels = ["F_0,0^0 re"]
    for n, l in layout:
        labels += [f"F_{n},{l}^{m} re" for m in range(l, -1, -1)]
        labels += [f"F_{n},{l}^{m} im" for m in range(l, 0, -1)]
    return tuple(labels)


def invariants_from_moments(
    moms: ObjectMoments, order: int | None = None, *, reflection_invariant: bool = False, scale_invariant: bool = False
) -> Invariants:
    """:class:`Invariants` from precomputed :class:`ObjectMoments` (order >= 3).

    Parameters
    ----------
    moms : ObjectMoments
        From :func:`~invpose.objects3d._moments_of.object_moments`.
    order : int, optional
        Highest order ``n`` (>= 3); the order of ``moms`` by default.
    reflection_invariant, scale_invariant : bool, keyword-only
        As :func:`invariants`.

    Returns
    -------
    Invariants


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995, Sec. 6 and eq. (24).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.objects3d import invariants_from_moments, object_moments
    >>> pts, w = sample_points(n=500)
    >>> inv = invariants_from_moments(object_moments(pts, 4, weights=w))
    >>> bool(np.allclose(inv.values, invpose.invariants(pts, 4, weights=w)))
    True
    """
    order = moms.order if order is None else order
    keys, labels = invariant_layout(order), invariant_labels(order)
    sc = {n: (moms.scale(n) if scale_invariant else 1.0) for n in range(order + 1)}
    norms = np.array([invariant_norm(moms.spherical[k]) / sc[k[0]] for k in keys])
    p = pose_from_moments(moms, method="canterakis", proper_only=not reflection_invariant)
    if p.degenerate:
        vals = np.full(len(labels), np.nan)
        return Invariants(vals, labels, norms, True, p.reason, order)
    normal = transform_moment_set({k: moms.spherical[k] for k in keys}, p.rotation.T)
    parts = [np.array([moms.mass / sc[0]])]
    for n, l in keys:
        F = normal[(n, l)][: l + 1] / sc[n]  # m = l..0
        parts += [F.real, F.imag[:-1]]
    return Invariants(np.concatenate(parts), labels, norms, False, "", order)


def compute_invariants(
    obj: Any,
    order: int = 4,
    *,
    reflection_invariant: bool = False,
    scale_invariant: bool = False,
    options: MeasureOptions | None = None,
    **measure: Any,
) -> Invariants:
    """Complete invariants of an object up to ``order`` (>= 3) with their degeneracy report.

    Parameters
    ----------
    obj : volume, points, mesh or density (see :func:`invpose.as_density`)
    order : int
        Highest moment order ``n`` (>= 3).
    reflection_invariant, scale_invariant : bool, keyword-only
        As :func:`invariants`.
    options : MeasureOptions, optional
        How the object is measured (:class:`~invpose.density.MeasureOptions`: ``mode``, ``background``,
        ``mask``, ``spacing``, ``affine``, ``weights``, ``signed``, ``force``, ``exact``); scanner
        volumes go through the background model by default.
    **measure
        The same options as keywords, over ``options``; an unknown name is an
        :class:`~invpose.errors.UnknownOptionError` (an ``InputError`` and a ``TypeError``).

    Returns
    -------
    Invariants
        ``values`` and ``labels``; ``degenerate`` with a ``reason`` (and the classical norms) where the
        normal form is undetermined, instead of raising.


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995, Sec. 6.

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> pts, w = sample_points(n=500)
    >>> inv = invpose.compute_invariants(pts, 3, weights=w)
    >>> inv.degenerate, len(inv.values) == len(inv.labels)
    (False, True)
    """
    invariant_layout(order)  # the order checked by name before anything is read
    moms = object_moments(obj, order=max(order, 3), options=measure_options(options, **measure))
    return invariants_from_moments(moms, order, reflection_invariant=reflection_invariant,
                                   scale_invariant=scale_invariant)


def invariants(
    obj: Any,
    order: int = 4,
    *,
    reflection_invariant: bool = False,
    scale_invariant: bool = False,
    options: MeasureOptions | None = None,
    **measure: Any,
) -> np.ndarray:
    """Complete invariants of an object: the spherical moments of its normal form (Canterakis (1995), Sec. 6).

    Parameters
    ----------
    obj : volume, points, mesh or density (see :func:`invpose.as_density`)
    order : int
        Highest moment order ``n`` (>= 3).
    reflection_invariant : bool
        Invariant under O(3) (mirror images equal) instead of SO(3).
    scale_invariant : bool
        Divide order ``n`` by ``m0 r^n``.
    mode, spacing, affine, weights, signed, force, exact, background, mask : keyword-only
        How the object is measured (:func:`~invpose.objects3d._moments_of.object_moments`).

    Returns
    -------
    ndarray of shape (K,)
        See the module docstring for the layout; :func:`compute_invariants` gives the labels.

    Raises
    ------
    DegenerateError
        When the object's symmetry leaves the normal form undetermined (use
        :func:`compute_invariants` to get the classical norms instead).


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995,
       Sec. 6 (complete invariants) and eq. (24).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.rotations import matrix_from_rotvec
    >>> pts, w = sample_points(n=500)
    >>> moved = pts @ matrix_from_rotvec([0.2, 0.4, -0.3]).T + [1.0, 2.0, 3.0]
    >>> a, b = invpose.invariants(pts, 4, weights=w), invpose.invariants(moved, 4, weights=w)
    >>> a.shape, bool(np.allclose(a, b))
    ((32,), True)
    """
    inv = compute_invariants(obj, order, reflection_invariant=reflection_invariant, scale_invariant=scale_invariant,
                             options=measure_options(options, **measure))
    if inv.degenerate:
        raise DegenerateError(inv.reason)
    return inv.values


def distance_between(a: Invariants, b: Invariants) -> float:
    """Euclidean distance of two invariant vectors (use scale-invariant ones to compare shapes).

    Parameters
    ----------
    a, b : Invariants
        Of the same order and group (:func:`compute_invariants`); where either is degenerate, their
        classical norms ``|F_nl|`` are compared instead.

    Returns
    -------
    float
        ``|a.values - b.values|`` (>= 0).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.objects3d.invariants import distance_between
    >>> pts, w = sample_points(n=300)
    >>> opts = dict(weights=w, scale_invariant=True, reflection_invariant=True)  # O(3), scale-free
    >>> ia = invpose.compute_invariants(pts, 4, **opts)
    >>> ib = invpose.compute_invariants(3.0 * pts[:, ::-1], 4, **opts)  # a scaled mirror image
    >>> distance_between(ia, ia), distance_between(ia, ib) < 1e-9
    (0.0, True)
    """
    if a.labels != b.labels:
        raise ValueError("invariants of different orders cannot be compared")
    if a.degenerate or b.degenerate:
        return float(np.linalg.norm(a.norms - b.norms))
    return float(np.linalg.norm(a.values - b.values))


def invariant_distance(
    a: Any,
    b: Any,
    order: int = 4,
    *,
    reflection_invariant: bool = True,
    options: MeasureOptions | None = None,
    **measure: Any,
) -> float:
    """Distance between the scale-invariant complete invariants of two objects (0 for congruent copies).

    Falls back to the classical norms ``|hat F_nl|`` when either object is degenerate.

    Parameters
    ----------
    a, b : volume, points, mesh or density (see :func:`invpose.as_density`)
    order : int
        Highest moment order ``n`` (>= 3).
    reflection_invariant : bool, keyword-only
        Mirror images at distance 0 (default) or not.
    options : MeasureOptions, optional
        How both objects are measured (:class:`~invpose.density.MeasureOptions`: ``mode``, ``background``,
        ``mask``, ``spacing``, ``affine``, ``weights``, ``signed``, ``force``, ``exact``); scanner
        volumes go through the background model by default.
    **measure
        The same options as keywords, over ``options``; an unknown name is an
        :class:`~invpose.errors.UnknownOptionError` (an ``InputError`` and a ``TypeError``).

    Returns
    -------
    float
        Euclidean distance of the scale-invariant invariants (>= 0).


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995, Sec. 6.

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.rotations import matrix_from_rotvec
    >>> pts, _ = sample_points(n=500)
    >>> moved = 2.0 * pts @ matrix_from_rotvec([0.2, 0.4, -0.3]).T  # rotated and scaled
    >>> invpose.invariant_distance(pts, moved) < 1e-9, invpose.invariant_distance(pts, pts ** 2) > 0.1
    (True, True)
    """
    opts = measure_options(options, **measure)
    ia = compute_invariants(a, order, reflection_invariant=reflection_invariant, scale_invariant=True, options=opts)
    ib = compute_invariants(b, order, reflection_invariant=reflection_invariant, scale_invariant=True, options=opts)
    return distance_between(ia, ib)


def block_layout(order: int) -> tuple[tuple[tuple[int, int], ...], np.ndarray]:
    """Which subspace each entry of the invariant vector belongs to, and its unitary weight.

    Parameters
    ----------
    order : int
        Highest moment order ``n`` (>= 3).

    Returns
    -------
    keys : tuple of (n, l)
        The subspaces in the order of the vector (the mass ``F_00`` is not among them).
    weights : ndarray of shape (K,)
        ``c_l^m`` (Canterakis (1995), eq. 8), times ``sqrt 2`` for ``m > 0`` (which stands for ``m`` and ``-m``, eq. 7),
        0 for the mass: with them the entries of subspace ``(n, l)`` have the Euclidean norm ``|F_nl|``
        (:func:`~invpose.moments.spherical.invariant_norm`), so that ``weights * values`` are
        coordinates in which noise on the moments is measured alike for every ``m``.


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995, eq. (7)-(9).

    Examples
    --------
    >>> from invpose.objects3d import block_layout
    >>> keys, weights = block_layout(3)
    >>> keys, weights.shape  # the mass, then n = 2 (l = 2, 0) and n = 3 (l = 3, 1)
    (((2, 2), (2, 0), (3, 3), (3, 1)), (17,))
    """
    keys = invariant_layout(order)
    w = [np.zeros(1)]
    for _n, l in keys:
        c = norm_weights(l)[: l + 1]  # m = l..0
        c = c * np.where(np.arange(l, -1, -1) > 0, np.sqrt(2.0), 1.0)
        w += [c, c[:-1]]
    return keys, np.concatenate(w)


def block_index(order: int) -> np.ndarray:
    """Subspace number (position in :func:`block_layout` ``keys``) of each invariant entry, -1 for the mass.

    Parameters
    ----------
    order : int
        Highest moment order ``n`` (>= 3).

    Returns
    -------
    ndarray of shape (K,), int
        As long as the invariant vector of ``order``.

    Examples
    --------
    >>> from invpose.objects3d.invariants import block_index
    >>> print(block_index(3))  # the mass, F_22 (5), F_20 (1), F_33 (7), F_31 (3)
    [-1  0  0  0  0  0  1  2  2  2  2  2  2  2  3  3  3]
    """
    keys = invariant_layout(order)
    out = [-1]
    for b, (_n, l) in enumerate(keys):
        out += [b] * (2 * l + 1)
    return np.array(out)
