"""The moments a 3-D object contributes to pose, invariants and alignment, computed once."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..density import Density, as_density
from ..errors import InputError
from ..moments.geometric import centroid, moments_about_centroid, translate_moments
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
    """

    central: np.ndarray
    centroid: np.ndarray
    mass: float
    radius: float
    spherical: dict[tuple[int, int], np.ndarray]

    @property
    def order(self) -> int:
        return self.central.shape[0] - 1

    def scale(self, n: int) -> float:
        """``m0 r^n``: the natural size of order-``n`` moments."""
        return abs(self.mass) * self.radius**n


def object_moments(obj: Any, order: int = 4, **opts: Any) -> ObjectMoments:
    """Central moments up to ``order`` (>= 3) of any accepted object (see :func:`invpose.as_density`)."""
    if isinstance(obj, ObjectMoments):
        return obj
    if order < 3:
        raise InputError("pose and invariants need moments of order >= 3")
    dens: Density = as_density(obj, **{k: v for k, v in opts.items() if k in _DENSITY_OPTS})
    Mc, c = moments_about_centroid(dens, order, exact=bool(opts.get("exact", False)))
    return _from_central(Mc, c)


_DENSITY_OPTS = ("mode", "weights", "spacing", "affine", "signed", "force")


def object_moments_from_geometric(M: np.ndarray) -> ObjectMoments:
    """:class:`ObjectMoments` from raw geometric moments ``M`` (about the world origin).

    Centring far from the origin loses digits at high order (cancellation); objects passed to
    :func:`object_moments` are centred from moments about a point of their own instead.
    """
    if not float(M[0, 0, 0]) > 0:
        raise InputError("the object has no positive mass")
    c = centroid(M)
    return _from_central(translate_moments(M, -c), c)


def _from_central(Mc: np.ndarray, c: np.ndarray) -> ObjectMoments:
    m0 = float(Mc[0, 0, 0])
    if not np.isfinite(m0) or m0 <= 0:
        raise InputError("the object has no positive mass")
    r2 = (Mc[2, 0, 0] + Mc[0, 2, 0] + Mc[0, 0, 2]) / m0
    if not r2 > 0:
        raise InputError("the object has no extent (all mass at one point)")
    order = Mc.shape[0] - 1
    Fs = {k: v for k, v in spherical_moment_set(Mc, order).items() if k[0] >= 2}
    return ObjectMoments(Mc, c, m0, float(np.sqrt(r2)), Fs)
