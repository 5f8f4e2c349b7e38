"""The camera rotation between two views of one region, and the warp of a view by a camera rotation.

Source: Kanatani (1987), Sec. 7 (eq. 7.3, the overlap test). The
features (eqs. 6.3-6.7, C.22) are in :mod:`invpose.camera._features`, the centred quantities and the
equivalence test (Thm 5) in :mod:`invpose.camera._equivalence` (re-exported here), the standard
position (Sec. 8) in :mod:`invpose.camera._standard`; :mod:`invpose.camera` exports them all.

Convention: ``camera_rotation(fa, fb)`` returns the ``R`` by which the camera turned from view a to
view b, so that ``a_b = R^T a_a``, ``B_b = R^T B_a R`` (Thm 1: a ray ``v`` is seen as ``R^T v``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..errors import DegenerateError, InputError
from ..imaging.warp import warp_projective
from ..rotations import matrix_from_quaternion, matrix_from_rotvec, rotor_between
from ._equivalence import (
    DEFAULT_EQUIVALENCE_FLOOR,
    DEFAULT_NOISE_FACTOR,
    Equivalence,
    _Centred,
    _centred,
    _noise,
    equivalence,
    shape_invariants,
)
from ._features import Features, rotate_tensor
from .pinhole import intrinsics, rotation_homography

__all__ = [
    "CameraRotation",
    "Equivalence",
    "camera_rotation",
    "estimate_camera_rotation",
    "equivalence",
    "shape_invariants",
    "warp_camera_rotation",
    "DEFAULT_EQUIVALENCE_FLOOR",
    "DEFAULT_NOISE_FACTOR",
]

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

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and
       Image Processing 39(3), 328-354, 1987, Sec. 7, eq. (7.3).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import estimate_camera_rotation, rotation_features
    >>> from invpose.camera.synthetic import polygon_region, render
    >>> region = polygon_region(np.array([[-20.0, -10.0], [25.0, -15.0], [15.0, 20.0], [-10.0, 18.0]]) + 47.5)
    >>> R = Rotation.from_rotvec(np.radians([4.0, -3.0, 20.0])).as_matrix()
    >>> fa = rotation_features(render(region, (96, 96), 120.0), 120.0)
    >>> fb = rotation_features(render(region, (96, 96), 120.0, R), 120.0)
    >>> est = estimate_camera_rotation(fa, fb)
    >>> est.rotation.shape, est.case, len(est.candidates), bool(est.residual < 0.01)
    ((3, 3), 'distinct', 4, True)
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
    """Smallest rotation R with ``R^T u`` parallel to ``v`` (i.e. ``R v || u``): the rotor from v to u."""
    return matrix_from_quaternion(rotor_between(v, u))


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


@dataclass(frozen=True)
class _Views:
    """What :func:`estimate_camera_rotation` compares: both views' features, centred quantities and
    eigenvector frames of ``B`` (eigenvalues ascending), the relative gaps of the view-averaged
    normalised eigenvalues, the equal-eigenvalue tolerance and the discretization noise."""

    fa: Features
    fb: Features
    ca: _Centred
    cb: _Centred
    S: float  # mean squared angular extent of the two views
    Ea: np.ndarray
    Eb: np.ndarray
    gap12: float
    gap23: float
    tol: float
    noise: float

    def cost(self, R: np.ndarray) -> float:
        return float(np.sum(_residuals(R, self.ca, self.cb, self.S) ** 2))


def _views(fa: Features, fb: Features, eig_tol: float | None) -> _Views:
    if abs(fa.focal - fb.focal) > 1e-9 * fa.focal:
        raise InputError("the two views must have the same focal length")
    ca, cb = _centred(fa), _centred(fb)
    noise = float(np.hypot(_noise(fa), _noise(fb)))
    tol = max(2e-3, 4 * noise) if eig_tol is None else float(eig_tol)
    sa, Ea = np.linalg.eigh(fa.B)
    sb, Eb = np.linalg.eigh(fb.B)
    s = 0.5 * (sa / sa.sum() + sb / sb.sum())
    gap12 = (s[1] - s[0]) / (s[1] + s[0])
    gap23 = (s[2] - s[1]) / (s[2] + s[1])
    return _Views(fa, fb, ca, cb, 0.5 * (ca.size2 + cb.size2), Ea, Eb, gap12, gap23, tol, noise)


#: Sign changes of the eigenvector frame of view b that keep it right-handed (case "distinct").
_SIGN_FLIPS = ([1, 1, 1], [-1, -1, 1], [-1, 1, -1], [1, -1, -1])


def _candidates(v: _Views, parallel_tol: float) -> tuple[str, list[np.ndarray]]:
    """The eigenvalue case and its candidate rotations, unranked (see :func:`estimate_camera_rotation`)."""
    if v.gap12 > v.tol and v.gap23 > v.tol:  # (7.3): R = R1 R2^T over the sign choices of R2
        R1 = _proper(v.Ea)
        return "distinct", [R1 @ (_proper(v.Eb) @ np.diag(signs)).T for signs in _SIGN_FLIPS]
    single = 2 if v.gap12 <= v.tol else 0  # index of the eigenvalue that is not repeated
    ea, eb = v.Ea[:, single], v.Eb[:, single]
    ua = v.ca.abar - (v.ca.abar @ ea) * ea
    ub = v.cb.abar - (v.cb.abar @ eb) * eb
    off = 0.5 * (np.linalg.norm(ua) + np.linalg.norm(ub)) / v.S**1.5
    if off <= parallel_tol:
        return "two-equal-higher", _free_angle_candidates(v, ea, eb)
    cands = [_frame_with_a(ea, v.fa.a) @ _frame_with_a(eb, v.fb.a).T]
    if abs(ea @ v.ca.abar) < 1e-3 * np.linalg.norm(v.ca.abar):  # a perpendicular to e1: two solutions
        cands.append(_frame_with_a(-ea, v.fa.a) @ _frame_with_a(-eb, v.fb.a).T)
    return "two-equal", cands


def _free_angle_candidates(v: _Views, ea: np.ndarray, eb: np.ndarray) -> list[np.ndarray]:
    """``a`` along the single axis: the local minima of the cost over the free angle (1 degree steps)."""
    Fa = _frame_with_a(ea, ea + _any_perp(ea))
    Fb0 = _frame_with_a(eb, eb + _any_perp(eb))
    sgn = 1.0 if (ea @ v.fa.a) * (eb @ v.fb.a) >= 0 else -1.0
    Fb0 = Fb0 @ np.diag([sgn, 1.0, sgn])
    ang = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    turns = matrix_from_rotvec(np.stack([ang, np.zeros_like(ang), np.zeros_like(ang)], axis=-1))
    rots = [Fa @ (Fb0 @ T).T for T in turns]
    costs = np.array([v.cost(R) for R in rots])
    local = np.flatnonzero((costs <= np.roll(costs, 1)) & (costs <= np.roll(costs, -1)))
    return [rots[i] for i in local[np.argsort(costs[local])]]


def _ranked(v: _Views, cands: list[np.ndarray]) -> tuple[list[np.ndarray], float]:
    """Candidates by cost, best first, and the margin ``(|r_2| - |r_1|) / noise`` (inf for one)."""
    costs = [v.cost(R) for R in cands]
    order = np.argsort(costs)
    cands = [cands[i] for i in order]
    costs = [costs[i] for i in order]
    margin = (np.sqrt(costs[1]) - np.sqrt(costs[0])) / v.noise if len(costs) > 1 else float("inf")
    return cands, margin


_FREE_ANGLE = (
    "B has two equal eigenvalues and a is parallel to the single axis: the rotation about "
    "that axis is undetermined (the weight-3 features do not fix it either)"
)
_HALF_TURN = (
    "two candidate rotations fit about equally (the region is nearly symmetric under a "
    "half-turn about its axis); pass the images for Kanatani's overlap test"
)


def _break_tie(
    case: str, cands: list[np.ndarray], images, fa: Features
) -> tuple[list[np.ndarray], bool, str, tuple | None]:
    """The best two candidates fit about equally: Kanatani's overlap test decides when it can.

    Returns the candidates (reordered by overlap), whether the choice stays degenerate, why, and the
    overlaps (None without images).
    """
    if case == "two-equal-higher":
        return cands, True, _FREE_ANGLE, None
    if images is None:
        return cands, True, _HALF_TURN, None
    overlap = [_overlap(images[0], images[1], R, fa) for R in cands]
    best = int(np.argmax(overlap))
    cands = [cands[best]] + [c for i, c in enumerate(cands) if i != best]
    overlap = [overlap[best]] + [o for i, o in enumerate(overlap) if i != best]
    if overlap[0] - max(overlap[1:]) < 1e-3:
        return cands, True, "two candidate rotations fit equally well, also by the overlap test", tuple(overlap)
    return cands, False, "", tuple(overlap)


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
    """Camera rotation between two views of one region (Kanatani (1987), Sec. 7, eq. (7.3)).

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

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Sec. 7, eq. (7.3), and App. C, eq. (C.22) (the weight-3 tensor).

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
    >>> from invpose.camera import estimate_camera_rotation
    >>> def angle_deg(R1, R2):  # angle of R1^T R2, degrees
    ...     return float(np.degrees(Rotation.from_matrix(R1.T @ R2).magnitude()))
    >>> est = estimate_camera_rotation(fa, fb)
    >>> est.case, est.degenerate, angle_deg(est.rotation, R) < 0.5
    ('distinct', False, True)
    """
    v = _views(features_a, features_b, eig_tol)
    if v.gap12 <= v.tol and v.gap23 <= v.tol:
        R = _rotation_between(features_a.a, features_b.a)
        return CameraRotation(R, True, "B is proportional to I: any rotation about a fits", "undetermined",
                              float(np.sqrt(v.cost(R) / 33)), 1.0, (R,))
    case, cands = _candidates(v, parallel_tol)
    cands, margin = _ranked(v, cands)
    degenerate, reason, overlap = False, "", None
    if margin < margin_tol:
        cands, degenerate, reason, overlap = _break_tie(case, cands, images, features_a)
    R = cands[0]
    if refine and not (degenerate and case != "distinct"):
        R = _refine(R, v.ca, v.cb, v.S)
    res = float(np.sqrt(np.mean(_residuals(R, v.ca, v.cb, v.S) ** 2)))
    return CameraRotation(R, degenerate, reason, case, res, float(margin), tuple(cands), overlap)


def _refine(R0: np.ndarray, ca: _Centred, cb: _Centred, S: float) -> np.ndarray:
    """Least squares over the rotation vector of a correction ``R = R0 exp([w]x)``."""
    fun = lambda w: _residuals(R0 @ matrix_from_rotvec(w), ca, cb, S)  # noqa: E731
    sol = least_squares(fun, np.zeros(3), method="lm", xtol=1e-14, ftol=1e-14)
    return R0 @ matrix_from_rotvec(sol.x)


def camera_rotation(features_a: Features, features_b: Features, *, strict: bool = False) -> np.ndarray:
    """Rotation matrix (3, 3) by which the camera turned from view a to view b.

    Kanatani (1987), Sec. 7.

    See :func:`estimate_camera_rotation` for the cases, the degenerate flag and the residual; with
    ``strict=True`` an undetermined rotation raises :class:`~invpose.errors.DegenerateError`.

    Parameters
    ----------
    features_a, features_b : Features
        From :func:`rotation_features` of the two views (same focal length).
    strict : bool
        Raise instead of returning an undetermined rotation.

    Returns
    -------
    ndarray of shape (3, 3)

    Raises
    ------
    DegenerateError
        With ``strict=True``, when the rotation is undetermined.

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Sec. 7.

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
    >>> from invpose.camera import camera_rotation
    >>> def angle_deg(R1, R2):  # angle of R1^T R2, degrees
    ...     return float(np.degrees(Rotation.from_matrix(R1.T @ R2).magnitude()))
    >>> angle_deg(camera_rotation(fa, fb), R) < 0.5
    True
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
    """The image seen after the camera turns by ``rotation``: warp by ``K R^T K^-1``.

    Kanatani (1987), Thm 1, eq. (2.2).

    Parameters
    ----------
    image : ndarray of shape (H, W) or (H, W, C)
        The view before the turn.
    rotation : ndarray of shape (3, 3)
        Camera rotation.
    focal : float
        Focal length in pixels.
    principal_point : (cx, cy), optional
        Default the image centre.
    interp : {"nearest", "bilinear"}
        Interpolation.
    output_shape : (H_out, W_out), optional
        Default the input's.
    fill : float
        Value of pixels that see nothing of the input.

    Returns
    -------
    ndarray of shape output_shape (+ (C,)), float64

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Thm 1, eq. (2.2).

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
    >>> from invpose.camera import warp_camera_rotation
    >>> warped = warp_camera_rotation(view_a, R, 120.0)
    >>> bool(np.abs(warped - view_b).mean() < 0.01)  # the rendered view b, up to interpolation
    True
    """
    img = np.asarray(image)
    H, W = img.shape[:2]
    cx, cy = ((W - 1) / 2.0, (H - 1) / 2.0) if principal_point is None else principal_point
    K = intrinsics(focal, cx, cy)
    return warp_projective(img, rotation_homography(K, rotation), output_shape, interp=interp, fill=fill)
