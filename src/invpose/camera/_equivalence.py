"""Centred features of a region and the equivalence test of two views (Kanatani 1987, Sec. 7, Thm 5).

Source: Kanatani (1987), Sec. 7 (Thm 5, the equivalence of two regions under a camera
rotation); the features (eqs. 6.3-6.7, C.22) are in :mod:`invpose.camera._features`. Private: the
public names are re-exported by :mod:`invpose.camera.rotation` and :mod:`invpose.camera`.

Well-conditioned derived quantities (all functions of C, a, B, T, so still invariant/equivariant):
with ``beta = Tr B`` (``= C / f^3``), the mean direction ``abar = a / beta`` (length just below 1), the
*centred* tensor ``K = B / beta - abar abar^T`` (the covariance of the ray directions: two eigenvalues
``~ (angular extent)^2`` and one ``~ (angular extent)^4``) and the centred third moment ``kappa`` of
the directions. Kanatani's (7.4) invariants are dominated by the solid angle when the region is small
(at f = 1000 px a 2000 px region spans ~0.05 rad and its shape enters ``Tr B^2`` at the 1e-4 level),
so the equivalence score and the refinement use these centred quantities instead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._features import Features

#: Smallest equivalence threshold on the score (relative units), see docs/camera.md.
DEFAULT_EQUIVALENCE_FLOOR = 5e-3
#: The threshold is ``max(floor, DEFAULT_NOISE_FACTOR * noise)``, noise from the region perimeters.
DEFAULT_NOISE_FACTOR = 4.0


# --------------------------------------------------------------------------------------------------
# centred quantities


@dataclass(frozen=True)
class _Centred:
    beta: float  # Tr B = C / f^3
    abar: np.ndarray  # (3,) mean direction
    K: np.ndarray  # (3, 3) covariance of directions
    kappa: np.ndarray  # (3, 3, 3) centred third moment of directions
    lam: np.ndarray  # eigenvalues of K, descending
    vec: np.ndarray  # eigenvectors of K (columns), matching lam
    size2: float  # lam[0] + lam[1], the squared angular extent


def _centred(F: Features) -> _Centred:
    beta = float(np.trace(F.B))
    m1 = F.a / beta
    m2 = F.B / beta
    m3 = F.T / beta
    K = m2 - np.outer(m1, m1)
    sym = np.einsum("ij,k->ijk", m2, m1)
    kappa = m3 - (sym + np.einsum("ijk->ikj", sym) + np.einsum("ijk->kij", sym)) + 2 * np.einsum(
        "i,j,k->ijk", m1, m1, m1
    )
    lam, vec = np.linalg.eigh(K)
    lam, vec = lam[::-1], vec[:, ::-1]
    return _Centred(beta, m1, K, kappa, lam, vec, float(lam[0] + lam[1]))


def shape_invariants(features: Features) -> np.ndarray:
    """Well-conditioned invariants used by :func:`equivalence`, shape (6,).

    ``[beta, lam1, lam2, lam3, |abar . k1|, |abar . k2|]`` with ``beta = Tr B = C / f^3`` (the solid
    angle over f), ``lam`` the eigenvalues of the centred tensor ``K = B / beta - abar abar^T``
    (descending) and ``k1, k2`` its eigenvectors. They are functions of Kanatani's invariants
    (Kanatani (1987), eq. (7.4)) (``lam1 + lam2 + lam3 = 1 - |abar|^2``), computed without their
    cancellation.

    Parameters
    ----------
    features : Features
        From :func:`rotation_features`.

    Returns
    -------
    ndarray of shape (6,)

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Secs. 6-7, eq. (7.4).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import rotation_features
    >>> from invpose.camera.synthetic import polygon_region, render
    >>> region = polygon_region(np.array([[-20.0, -10.0], [25.0, -15.0], [15.0, 20.0], [-10.0, 18.0]]) + 47.5)
    >>> R = Rotation.from_rotvec(np.radians([4.0, -3.0, 20.0])).as_matrix()  # the camera turns by R
    >>> view_a, view_b = render(region, (96, 96), 120.0), render(region, (96, 96), 120.0, R)
    >>> fa, fb = rotation_features(view_a, 120.0), rotation_features(view_b, 120.0)
    >>> from invpose.camera import shape_invariants
    >>> np.allclose(shape_invariants(fa), shape_invariants(fb), rtol=5e-3)
    True
    """
    c = _centred(features)
    return np.array([c.beta, *c.lam, abs(c.abar @ c.vec[:, 0]), abs(c.abar @ c.vec[:, 1])])


# --------------------------------------------------------------------------------------------------
# equivalence


@dataclass(frozen=True)
class Equivalence:
    """Result of :func:`equivalence`.

    Attributes
    ----------
    score : float
        Largest normalized difference of the shape invariants (relative units; 0 for equal regions).
    equivalent : bool
        ``score <= threshold``.
    threshold : float
        The decision threshold used.
    components : dict
        The normalized differences: ``area`` (relative solid angle), ``lam1``, ``lam2`` (eigenvalues of
        the centred tensor over their sum), ``skew1``, ``skew2`` (mean-direction offsets over the
        extent, weight 1/10).
    noise : float
        Estimated relative noise of the pair (region perimeters and, for real images, imaging).

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and
       Image Processing 39(3), 328-354, 1987, Sec. 7, Thm 5.

    Examples
    --------
    >>> from invpose.camera import equivalence, rotation_features
    >>> from invpose.camera.synthetic import ellipse_region, render
    >>> f = rotation_features(render(ellipse_region((31.5, 31.5), (12.0, 6.0), 0.3), (64, 64), 100.0), 100.0)
    >>> eq = equivalence(f, f)
    >>> eq.equivalent, eq.score, sorted(eq.components)
    (True, 0.0, ['area', 'lam1', 'lam2', 'skew1', 'skew2'])
    """

    score: float
    equivalent: bool
    threshold: float
    components: dict
    noise: float


def _noise(F: Features) -> float:
    """Relative noise of a region's features from pixelization: 0.3 sqrt(perimeter) / area (pixels).

    A boundary pixel's coverage is uncertain by about +-1/2 (uniform: sd 0.29) for a hard mask; the
    errors of the ~perimeter boundary pixels add up like a random walk.
    """
    return 0.3 * np.sqrt(max(F.boundary, 1.0)) / max(F.support, 1.0)


def equivalence(
    features_a: Features, features_b: Features, threshold: float | None = None
) -> Equivalence:
    """Can the two regions be one stationary object seen after a camera rotation?

    Kanatani (1987), Sec. 7, Thm 5.

    The score compares the solid angle and the eigenvalues of the centred tensor (the invariant
    principal values of Sec. 6) and, with a tenth of the weight, the mean-direction offsets (the
    relation of a to B, Kanatani's ``a^T B a``, ``a^T B^2 a``):
    ``score = max(|d beta| / beta, |d lam1| / S, |d lam2| / S, |d s1| / 10, |d s2| / 10)`` with
    ``S = lam1 + lam2`` and ``s_i = |abar . k_i| / sqrt(S)`` averaged over the two views.

    Parameters
    ----------
    features_a, features_b : Features
        From :func:`rotation_features` of the two views (same focal length).
    threshold : float, optional
        Default ``max(DEFAULT_EQUIVALENCE_FLOOR, DEFAULT_NOISE_FACTOR * noise)`` where noise combines
        the perimeter-based discretization noise of the two regions and their ``imaging_noise`` (real
        images through a background model; see docs/camera.md).

    Returns
    -------
    Equivalence

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Sec. 7, Thm 5.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import rotation_features
    >>> from invpose.camera.synthetic import polygon_region, render
    >>> region = polygon_region(np.array([[-20.0, -10.0], [25.0, -15.0], [15.0, 20.0], [-10.0, 18.0]]) + 47.5)
    >>> R = Rotation.from_rotvec(np.radians([4.0, -3.0, 20.0])).as_matrix()  # the camera turns by R
    >>> view_a, view_b = render(region, (96, 96), 120.0), render(region, (96, 96), 120.0, R)
    >>> fa, fb = rotation_features(view_a, 120.0), rotation_features(view_b, 120.0)
    >>> from invpose.camera import equivalence
    >>> equivalence(fa, fb).equivalent
    True
    >>> other = polygon_region(np.array([[-20.0, -10.0], [25.0, -15.0], [25.0, 20.0], [-10.0, 18.0]]) + 47.5)
    >>> equivalence(fa, rotation_features(render(other, (96, 96), 120.0), 120.0)).equivalent
    False
    """
    ca, cb = _centred(features_a), _centred(features_b)
    S = 0.5 * (ca.size2 + cb.size2)
    sa = np.abs(ca.abar @ ca.vec[:, :2]) / np.sqrt(ca.size2)
    sb = np.abs(cb.abar @ cb.vec[:, :2]) / np.sqrt(cb.size2)
    comps = {
        "area": abs(ca.beta - cb.beta) / (0.5 * (ca.beta + cb.beta)),
        "lam1": abs(ca.lam[0] - cb.lam[0]) / S,
        "lam2": abs(ca.lam[1] - cb.lam[1]) / S,
        "skew1": abs(sa[0] - sb[0]) / 10.0,
        "skew2": abs(sa[1] - sb[1]) / 10.0,
    }
    noise = float(np.linalg.norm([_noise(features_a), _noise(features_b),
                                  features_a.imaging_noise, features_b.imaging_noise]))
    thr = max(DEFAULT_EQUIVALENCE_FLOOR, DEFAULT_NOISE_FACTOR * noise) if threshold is None else float(threshold)
    score = float(max(comps.values()))
    return Equivalence(score, bool(score <= thr), thr, {k: float(v) for k, v in comps.items()}, noise)
