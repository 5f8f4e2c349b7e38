"""Equivalence of two regions, the camera rotation between two views, and the standard position.

Source: 001_5f55b09f299bd8cb.txt (Kanatani, CVGIP 1987) Sec. 7 (Thm 5, eq. 7.3, the overlap test),
Sec. 8 (standard position). The features (eqs. 6.3-6.7, C.22) are in :mod:`invpose.camera._features`.

Convention: ``camera_rotation(fa, fb)`` returns the ``R`` by which the camera turned from view a to
view b, so that ``a_b = R^T a_a``, ``B_b = R^T B_a R`` (Thm 1: a ray ``v`` is seen as ``R^T v``).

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
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from ..errors import DegenerateError, InputError
from ..imaging.warp import warp_projective
from ._features import Features, rotate_tensor, rotation_features
from .pinhole import intrinsics, rotation_homography

__all__ = [
    "CameraRotation",
    "Equivalence",
    "StandardPosition",
    "camera_rotation",
    "estimate_camera_rotation",
    "equivalence",
    "shape_invariants",
    "standard_position",
    "standard_position_image",
    "warp_camera_rotation",
    "DEFAULT_EQUIVALENCE_FLOOR",
    "DEFAULT_NOISE_FACTOR",
]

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
    (descending) and ``k1, k2`` its eigenvectors. They are functions of Kanatani's invariants (7.4)
    (``lam1 + lam2 + lam3 = 1 - |abar|^2``), computed without their cancellation.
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
    """Can the two regions be one stationary object seen after a camera rotation? (Sec. 7, Thm 5).

    The score compares the solid angle and the eigenvalues of the centred tensor (the invariant
    principal values of Sec. 6) and, with a tenth of the weight, the mean-direction offsets (the
    relation of a to B, Kanatani's ``a^T B a``, ``a^T B^2 a``):
    ``score = max(|d beta| / beta, |d lam1| / S, |d lam2| / S, |d s1| / 10, |d s2| / 10)`` with
    ``S = lam1 + lam2`` and ``s_i = |abar . k_i| / sqrt(S)`` averaged over the two views.

    Parameters
    ----------
    features_a, features_b : Features
    threshold : float, optional
        Default ``max(DEFAULT_EQUIVALENCE_FLOOR, DEFAULT_NOISE_FACTOR * noise)`` where noise combines
        the perimeter-based discretization noise of the two regions and their ``imaging_noise`` (real
        images through a background model; see docs/camera.md).

    Returns
    -------
    Equivalence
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


# --------------------------------------------------------------------------------------------------
# camera rotation (Sec. 7)


@dataclass(frozen=True)
class CameraRotation:
    """Result of :func:`estimate_camera_rotation`.

    Attributes
    ----------
    rotation : ndarray of shape (3, 3)
        Camera rotation from view a to view b (``a_b = R^T a_a``); for a degenerate case one rotation
        that maps ``a_a`` to ``a_b``.
    degenerate : bool
        True when the rotation is undetermined (a free angle, or two candidates fit equally well).
    reason : str
        Why it is degenerate ("" otherwise).
    case : str
        ``"distinct"`` (three distinct eigenvalues: sign candidates chosen by a and the weight-3
        tensor), ``"two-equal"`` (Kanatani's construction with a), ``"two-equal-higher"`` (a parallel to
        the single axis; the weight-3 tensor fixes the angle), ``"undetermined"``.
    residual : float
        RMS of the normalized feature residuals after the fit (about the relative discretization
        noise for equivalent regions; large when the regions are not equivalent).
    margin : float
        Separation of the best two candidates, ``(|r_2| - |r_1|) / noise`` with ``|r|`` the residual
        norm and noise the perimeter-based discretization noise (``inf`` with a single candidate).
    candidates : tuple of ndarray
        The candidate rotations considered (before refinement), best first.
    overlap : tuple of float or None
        Kanatani's overlap test (``sum min / sum max`` of the warped view a and view b) for the
        candidates, when the images were given and the choice was close.
    """

    rotation: np.ndarray
    degenerate: bool
    reason: str
    case: str
    residual: float
    margin: float
    candidates: tuple
    overlap: tuple | None = None


def _residuals(R: np.ndarray, ca: _Centred, cb: _Centred, S: float, w_kappa: float = 1.0) -> np.ndarray:
    iu = np.triu_indices(3)
    ra = (R.T @ ca.abar - cb.abar) / np.sqrt(S)
    rK = (R.T @ ca.K @ R - cb.K)[iu] / S
    rk = (rotate_tensor(ca.kappa, R) - cb.kappa)[_SYM3] * (w_kappa / S**1.5)
    return np.concatenate([ra, rK, rk])


_SYM3 = tuple(np.array(i) for i in zip(*[(i, j, k) for i in range(3) for j in range(i, 3) for k in range(j, 3)]))


def _proper(E: np.ndarray) -> np.ndarray:
    return E if np.linalg.det(E) > 0 else E @ np.diag([1.0, 1.0, -1.0])


def _rotation_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Smallest rotation R with ``R^T u`` parallel to ``v`` (i.e. ``R v || u``)."""
    u = u / np.linalg.norm(u)
    v = v / np.linalg.norm(v)
    axis = np.cross(v, u)
    s, c = np.linalg.norm(axis), float(v @ u)
    if s < 1e-15:
        return np.eye(3) if c > 0 else Rotation.from_rotvec(np.pi * _any_perp(u)).as_matrix()
    return Rotation.from_rotvec(axis / s * np.arctan2(s, c)).as_matrix()


def _any_perp(u: np.ndarray) -> np.ndarray:
    p = np.cross(u, [1.0, 0.0, 0.0] if abs(u[0]) < 0.9 else [0.0, 1.0, 0.0])
    return p / np.linalg.norm(p)


def _frame_with_a(e: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Kanatani's frame for two equal eigenvalues: ``e1 = e`` (a . e1 > 0), ``e2 = e1 x a / |.|``, ``e3``."""
    e1 = e if e @ a >= 0 else -e
    e2 = np.cross(e1, a)
    e2 /= np.linalg.norm(e2)
    return np.stack([e1, e2, np.cross(e1, e2)], axis=1)


def _overlap(image_a, image_b, R, fa: Features) -> float:
    K = intrinsics(fa.focal, *fa.principal_point)
    warped = warp_projective(image_a, rotation_homography(K, R), np.asarray(image_b).shape[:2])
    b = np.asarray(image_b, dtype=float)
    den = np.maximum(warped, b).sum()
    return float(np.minimum(warped, b).sum() / den) if den > 0 else 0.0


def estimate_camera_rotation(
    features_a: Features,
    features_b: Features,
    *,
    refine: bool = True,
    images: tuple[np.ndarray, np.ndarray] | None = None,
    eig_tol: float | None = None,
    parallel_tol: float = 0.05,
    margin_tol: float = 3.0,
) -> CameraRotation:
    """Camera rotation between two views of one region (001_5f55b09f299bd8cb.txt Sec. 7, eq. 7.3).

    Cases (with the eigenvalues of B ascending, ``sigma_3`` the largest):

    * three distinct eigenvalues: ``R = R1 R2^T`` (7.3) with R1, R2 the right-handed eigenvector
      frames of B_a, B_b; the four sign choices of R2 are ranked by how well ``R^T a_a`` matches
      ``a_b`` together with the weight-3 tensor (C.22); when the best two are close (``margin <
      margin_tol``) and ``images`` are given, Kanatani's overlap test decides;
    * two equal eigenvalues: ``e1`` the single eigenvector, ``e2 = e1 x a / |e1 x a|``,
      ``e3 = e1 x e2`` (R1, R2 from these frames); if a is parallel to e1 the weight-3 tensor fixes the
      free angle about e1 when it can, otherwise the case is degenerate;
    * B proportional to I: degenerate.

    Finally R is refined by least squares over the mean direction, the centred tensor and the
    centred weight-3 tensor (normalized by the region's angular extent).

    Parameters
    ----------
    features_a, features_b : Features
        From :func:`rotation_features` of the two views (same focal length).
    refine : bool
        Run the least-squares refinement.
    images : (image_a, image_b), optional
        The two images, for the overlap test.
    eig_tol : float, optional
        Relative eigenvalue gap below which two eigenvalues count as equal; default
        ``max(2e-3, 4 * noise)``.
    parallel_tol : float
        Offset of ``a`` from the single eigenvector, relative to ``extent^3``, below which they count
        as parallel.
    margin_tol : float
        Separation (in noise units) below which the best two candidates count as tied.

    Returns
    -------
    CameraRotation
    """
    fa, fb = features_a, features_b
    if abs(fa.focal - fb.focal) > 1e-9 * fa.focal:
        raise InputError("the two views must have the same focal length")
    ca, cb = _centred(fa), _centred(fb)
    S = 0.5 * (ca.size2 + cb.size2)
    noise = float(np.hypot(_noise(fa), _noise(fb)))
    tol = max(2e-3, 4 * noise) if eig_tol is None else float(eig_tol)
    sa, Ea = np.linalg.eigh(fa.B)
    sb, Eb = np.linalg.eigh(fb.B)
    s = 0.5 * (sa / sa.sum() + sb / sb.sum())
    gap12 = (s[1] - s[0]) / (s[1] + s[0])
    gap23 = (s[2] - s[1]) / (s[2] + s[1])
    cost = lambda R: float(np.sum(_residuals(R, ca, cb, S) ** 2))  # noqa: E731
    degenerate, reason, overlap = False, "", None
    fallback = _rotation_between(fa.a, fb.a)

    if gap12 <= tol and gap23 <= tol:
        return CameraRotation(fallback, True, "B is proportional to I: any rotation about a fits", "undetermined",
                              float(np.sqrt(cost(fallback) / 33)), 1.0, (fallback,))
    if gap12 > tol and gap23 > tol:
        case = "distinct"
        R1 = _proper(Ea)
        cands = []
        for signs in ([1, 1, 1], [-1, -1, 1], [-1, 1, -1], [1, -1, -1]):
            R2 = _proper(Eb) @ np.diag(signs)
            cands.append(R1 @ R2.T)
    else:
        single = 2 if gap12 <= tol else 0  # index of the eigenvalue that is not repeated
        ea, eb = Ea[:, single], Eb[:, single]
        ua = ca.abar - (ca.abar @ ea) * ea
        ub = cb.abar - (cb.abar @ eb) * eb
        off = 0.5 * (np.linalg.norm(ua) + np.linalg.norm(ub)) / S**1.5
        if off > parallel_tol:
            case = "two-equal"
            cands = [_frame_with_a(ea, fa.a) @ _frame_with_a(eb, fb.a).T]
            if abs(ea @ ca.abar) < 1e-3 * np.linalg.norm(ca.abar):  # a perpendicular to e1: two solutions
                cands.append(_frame_with_a(-ea, fa.a) @ _frame_with_a(-eb, fb.a).T)
        else:
            case = "two-equal-higher"
            Fa = _frame_with_a(ea, ea + _any_perp(ea))
            Fb0 = _frame_with_a(eb, eb + _any_perp(eb))
            sgn = 1.0 if (ea @ fa.a) * (eb @ fb.a) >= 0 else -1.0
            Fb0 = Fb0 @ np.diag([sgn, 1.0, sgn])
            ang = np.linspace(0, 2 * np.pi, 360, endpoint=False)
            rots = [Fa @ (Fb0 @ Rotation.from_rotvec([t, 0, 0]).as_matrix()).T for t in ang]
            costs = np.array([cost(R) for R in rots])
            local = np.flatnonzero((costs <= np.roll(costs, 1)) & (costs <= np.roll(costs, -1)))
            local = local[np.argsort(costs[local])]
            cands = [rots[i] for i in local]

    costs = [cost(R) for R in cands]
    order = np.argsort(costs)
    cands = [cands[i] for i in order]
    costs = [costs[i] for i in order]
    # separation of the best two candidates in units of the discretization noise
    margin = (np.sqrt(costs[1]) - np.sqrt(costs[0])) / noise if len(costs) > 1 else float("inf")
    if margin < margin_tol:
        if case == "two-equal-higher":
            degenerate = True
            reason = (
                "B has two equal eigenvalues and a is parallel to the single axis: the rotation about "
                "that axis is undetermined (the weight-3 features do not fix it either)"
            )
        elif images is not None:
            overlap = tuple(_overlap(images[0], images[1], R, fa) for R in cands)
            best = int(np.argmax(overlap))
            cands = [cands[best]] + [c for i, c in enumerate(cands) if i != best]
            overlap = (overlap[best],) + tuple(o for i, o in enumerate(overlap) if i != best)
            if overlap[0] - max(overlap[1:]) < 1e-3:
                degenerate = True
                reason = "two candidate rotations fit equally well, also by the overlap test"
        else:
            degenerate = True
            reason = (
                "two candidate rotations fit about equally (the region is nearly symmetric under a "
                "half-turn about its axis); pass the images for Kanatani's overlap test"
            )
    R = cands[0]
    if refine and not (degenerate and case != "distinct"):
        R = _refine(R, ca, cb, S)
    res = float(np.sqrt(np.mean(_residuals(R, ca, cb, S) ** 2)))
    return CameraRotation(R, degenerate, reason, case, res, float(margin), tuple(cands), overlap)


def _refine(R0: np.ndarray, ca: _Centred, cb: _Centred, S: float) -> np.ndarray:
    """Least squares over the rotation vector of a correction ``R = R0 exp([w]x)``."""
    fun = lambda w: _residuals(R0 @ Rotation.from_rotvec(w).as_matrix(), ca, cb, S)  # noqa: E731
    sol = least_squares(fun, np.zeros(3), method="lm", xtol=1e-14, ftol=1e-14)
    return R0 @ Rotation.from_rotvec(sol.x).as_matrix()


def camera_rotation(features_a: Features, features_b: Features, *, strict: bool = False) -> np.ndarray:
    """Rotation matrix (3, 3) by which the camera turned from view a to view b (Sec. 7).

    See :func:`estimate_camera_rotation` for the cases, the degenerate flag and the residual; with
    ``strict=True`` an undetermined rotation raises :class:`~invpose.errors.DegenerateError`.
    """
    est = estimate_camera_rotation(features_a, features_b)
    if strict and est.degenerate:
        raise DegenerateError(est.reason)
    return est.rotation


def warp_camera_rotation(
    image: np.ndarray,
    rotation: np.ndarray,
    focal: float,
    principal_point: tuple[float, float] | None = None,
    *,
    interp: str = "bilinear",
    output_shape: tuple[int, int] | None = None,
    fill: float = 0.0,
) -> np.ndarray:
    """The image seen after the camera turns by ``rotation`` (Thm 1, eq. 2.2): warp by ``K R^T K^-1``."""
    img = np.asarray(image)
    H, W = img.shape[:2]
    cx, cy = ((W - 1) / 2.0, (H - 1) / 2.0) if principal_point is None else principal_point
    K = intrinsics(focal, cx, cy)
    return warp_projective(img, rotation_homography(K, rotation), output_shape, interp=interp, fill=fill)


# --------------------------------------------------------------------------------------------------
# standard position (Sec. 8)


@dataclass(frozen=True)
class StandardPosition:
    """Result of :func:`standard_position`.

    Attributes
    ----------
    rotation : ndarray of shape (3, 3)
        Camera rotation that brings the region to the standard position: ``R^T B R`` diagonal with the
        largest value last, ``(R^T a)_3 > 0``; x along the larger of the two other principal values;
        the remaining half-turn about the optical axis fixed by the weight-3 tensor (skewness along x
        made positive).
    sigma : ndarray of shape (3,)
        The principal values ``(sigma_1 >= sigma_2, sigma_3)`` (sigma_3 the largest).
    features : Features
        The features after that rotation.
    degenerate : bool
    reason : str
    """

    rotation: np.ndarray
    sigma: np.ndarray
    features: Features
    degenerate: bool
    reason: str


def standard_position(features: Features, *, eig_tol: float = 2e-3) -> StandardPosition:
    """The camera rotation to Kanatani's standard position (001_5f55b09f299bd8cb.txt Sec. 8)."""
    s, E = np.linalg.eigh(features.B)
    E = E[:, [1, 0, 2]]  # sigma_1 >= sigma_2 (x along the major invariant axis), sigma_3 largest
    s = s[[1, 0, 2]]
    if features.a @ E[:, 2] < 0:
        E[:, 2] *= -1
    E = _proper(E @ np.diag([1.0, 1.0, 1.0]))
    if np.linalg.det(E) < 0:
        E[:, 1] *= -1
    degenerate, reason = False, ""
    moved = features.transformed(E)
    c = _centred(moved)
    skew = float(c.kappa[0, 0, 0])
    if skew < 0:
        E = E @ np.diag([-1.0, -1.0, 1.0])
        moved = features.transformed(E)
    gap = (s[0] - s[1]) / (s[0] + s[1])
    if gap <= eig_tol:
        degenerate, reason = True, "two equal invariant principal values: the axes in the image are undetermined"
    elif abs(skew) / c.size2**1.5 < 1e-4:
        degenerate, reason = True, "the region is symmetric: the half-turn about the optical axis is undetermined"
    return StandardPosition(E, s, moved, degenerate, reason)


def standard_position_image(
    image: np.ndarray,
    focal: float,
    principal_point: tuple[float, float] | None = None,
    *,
    interp: str = "bilinear",
) -> tuple[np.ndarray, StandardPosition]:
    """The image warped to the standard position (Sec. 8), and the :class:`StandardPosition`."""
    feats = rotation_features(image, focal, principal_point)
    sp = standard_position(feats)
    warped = warp_camera_rotation(image, sp.rotation, focal, feats.principal_point, interp=interp)
    return warped, sp
