"""Self-calibration with Pascal's theorem on the image of the absolute conic (Rosenhahn's method).

Rosenhahn (1999), Sec. 4.5 / 4.5.1, eqs. (4.106)-(4.167). Five points of the absolute conic
(eq. 4.58, dropping the zero fourth coordinate) are imaged by ``K`` (the rotation drops out, Lemma 4.2);
a sixth point ``c = K K^T l_c`` is the point of contact of a line ``l_c = p x (1, tau, 0)`` through the
epipole ``p`` (eq. 4.70); Pascal's theorem (4.106) says the three intersections of opposite sides of the
hexagon ``a', b, b', c, c', a`` are collinear, which fixes ``tau`` (a quadratic: the two complex tangents
from the epipole to the conic). The intersection points, pulled back by ``K`` (eq. 4.112),

    alpha_1 = [A'BC'] (K^T l_c) - [A'B (K^T l_c)] C',    alpha_2 = [B'(K^T l_c)A'] A - [B'(K^T l_c)A] A'

(eq. 4.117, 4.125, 4.128) do not depend on ``K`` any more: they are fixed by the motion (eq. 4.140-4.143
for the epipole ``s`` of the known motion, 4.163-4.166 in terms of ``E``). Comparing the values from
the measured epipole and a candidate ``K`` with those of the known motion gives the equations in
``k11, k13, k22, k23`` (section 4.5, steps 1-3).

What the equations say (checked numerically in ``tests/camera/selfcalib/test_pascal.py``): ``K^T l_c`` is a line
through the normalised epipole ``K^-1 p`` tangent to the absolute conic ``x.x = 0``, so the alpha's of
a candidate ``K`` equal the motion's exactly when ``K^-1 p ~ s``: the epipole must be the image of the
known direction to the other camera's centre. Per epipole that is two real equations; with the same
``K`` in both views a displacement gives four (both epipoles), with different ``K, K'`` two for the first
camera (section 4.5.1, which calibrates the first camera only). Epipoles at infinity (``p3 = 0``,
translation parallel to the image plane) make the polynomial trivial (section 4.4.2).

Numerics (section 5.3 of the thesis needed MAPLE and a 4-D grid): here the residual compares the
homogeneous complex points by the normalised cross product ``|a x b| / (|a| |b|)`` (scale-free, no
division by a coordinate that may vanish), image coordinates are normalised by the image size, and
the two tangent branches are matched to the motion's by the better of the two pairings.

Section 4.5.1 builds the tangent through the fundamental matrix instead (``l_c = F (1, tau', 0)^T``,
Lemma 4.4, :func:`pencil_invariants`), and its invariants (4.163)-(4.167) are written in terms of ``E``
(:func:`thesis_invariants_4_163`). Neither uses more than the epipole: ``F (1, tau', 0)^T`` runs through
the pencil of lines through the epipole (the column space of a rank-2 ``F``), so the tangents, and with
them the alphas, are the same as from the epipole (tested for arbitrary ``F`` with that epipole); and
(4.163)-(4.167) depend on ``E`` only through its first two columns, whose span is the pencil through
the normalised epipole (``v_3 = -|E_1 x E_2|^2``). The remaining five degrees of freedom of ``F`` never
enter. :func:`transfer_residuals` is *not* the thesis' method: a variant that also carries the tangents
through ``F`` to the other image (Kruppa's condition, written with the Pascal points).

The brackets and the Pascal points of the hexagon are those of :mod:`invpose.ga.projective`
(:func:`~invpose.ga.projective.bracket`, :func:`~invpose.ga.projective.pascal_points`).
"""

from __future__ import annotations

import numpy as np

from ...ga.projective import bracket, pascal_points

__all__ = [
    "PASCAL_POINTS",
    "conic_invariant",
    "tangent_lines",
    "motion_invariants",
    "epipole_invariants",
    "pascal_residuals",
    "pencil_invariants",
    "transfer_residuals",
    "thesis_invariants_4_140",
    "thesis_invariants_4_163",
]

#: A, B, A', B', C' of eq. (4.58) (their fourth, zero, coordinate dropped): five points of x.x = 0.
PASCAL_POINTS = {
    "A": np.array([1, 1j, 0]),
    "B": np.array([1j, 1, 0]),
    "A'": np.array([1j, 0, 1]),
    "B'": np.array([1, 0, 1j]),
    "C'": np.array([0, 1j, 1]),
}
_A, _B, _A2, _B2, _C2 = (PASCAL_POINTS[k] for k in ("A", "B", "A'", "B'", "C'"))


def conic_invariant() -> complex:
    """``Inv = [A'B'C'][ABC'] / ([AB'C'][A'BC'])`` (Rosenhahn (1999), eq. (4.67)) for the points (4.58): 2.

    Returns
    -------
    complex

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (4.58), (4.67).

    Examples
    --------
    >>> from invpose.camera.selfcalib.pascal import conic_invariant
    >>> conic_invariant()
    (2+0j)
    """
    return complex(
        bracket(_A2, _B2, _C2) * bracket(_A, _B, _C2) / (bracket(_A, _B2, _C2) * bracket(_A2, _B, _C2))
    )


def tangent_lines(p: np.ndarray, W: np.ndarray) -> np.ndarray:
    """The two (complex) lines through the point ``p`` tangent to the conic whose dual is ``W``.

    Rosenhahn (1999), eqs. (4.19)-(4.31), (4.70): ``l = p x (1, tau, 0)`` with
    ``l^T W l = k0 + k1 tau + k2 tau^2 = 0``. The root with ``Im(tau) >= 0`` comes first.

    Parameters
    ----------
    p : ndarray of shape (3,)
        Real homogeneous point (the epipole).
    W : ndarray of shape (3, 3)
        Dual conic (``K K^T`` for the image of the absolute conic; the identity for the absolute
        conic itself in normalised coordinates).

    Returns
    -------
    ndarray of shape (2, 3), complex

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (4.19)-(4.31), (4.70).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [0.3, 0.2, 1.0])  # X2 = R X1 + t
    >>> p = K @ (-R.T @ t)  # image 1's epipole
    >>> from invpose.camera.selfcalib.pascal import tangent_lines
    >>> W = K @ K.T
    >>> L = tangent_lines(p, W)
    >>> tangency = np.einsum("ni,ij,nj->n", L, W, L) / np.abs(W).max()  # l^T W l = 0
    >>> L.shape, bool(np.abs(L @ p).max() < 1e-9), bool(np.abs(tangency).max() < 1e-9)
    ((2, 3), True, True)
    """
    p = np.asarray(p, dtype=float)
    d0 = np.cross(p, [1.0, 0.0, 0.0])
    d1 = np.cross(p, [0.0, 1.0, 0.0])
    k0, k1, k2 = d0 @ W @ d0, 2 * d0 @ W @ d1, d1 @ W @ d1
    disc = np.sqrt(complex(k1 * k1 - 4 * k2 * k0))
    if abs(k2) > 1e-14 * (abs(k0) + abs(k1) + abs(k2)):
        taus = [(-k1 + disc) / (2 * k2), (-k1 - disc) / (2 * k2)]
        lines = [d0 + tau * d1 for tau in taus]
        if taus[0].imag < taus[1].imag:
            lines = lines[::-1]
    else:  # a root at tau = infinity: that line is p x (0, 1, 0)
        lines = [d1.astype(complex), d0 - (k0 / k1) * d1 if k1 != 0 else d0.astype(complex)]
    return np.array(lines)


def _alphas(m: np.ndarray) -> np.ndarray:
    """``alpha_1, alpha_2`` (eq. 4.117, 4.125, 4.128) for normalised tangent lines ``m = K^T l_c``.

    ``m`` is the pulled-back point of contact ``K^-1 c`` on ``x.x = 0``; the alphas are the meets
    ``(a' ^ b) v (c ^ c')`` and ``(b' ^ c) v (a ^ a')`` of the hexagon ``a', b, b', c, c', a`` (4.106):
    :func:`invpose.ga.projective.pascal_points` of that hexagon, its points 0 and 2 (unit length; the
    bracket form printed in (4.117) gives the same projective points, checked on random conics).

    Parameters
    ----------
    m : ndarray of shape (..., 3), complex

    Returns
    -------
    ndarray of shape (..., 2, 3), complex
        The two K-free Pascal points (homogeneous; NaN where ``m`` is not finite). The third,
        ``alpha_3 = (A ^ C') v (B' ^ B)``, is fixed by (4.58) alone.
    """
    m = np.asarray(m)
    if not np.all(np.isfinite(m)):  # a diverging solver step: NaN residuals, as before, not an error
        return np.full(m.shape[:-1] + (2, 3), np.nan, dtype=complex)
    hexagon = np.stack(np.broadcast_arrays(_A2, _B, _B2, m, _C2, _A), axis=-2)
    return pascal_points(hexagon)[..., ::2, :]


def motion_invariants(direction: np.ndarray) -> np.ndarray:
    """Pascal invariants of a known motion: the alpha's for the normalised epipole ``direction``.

    Image 1's epipole is ``K (-R^T t)`` and image 2's is ``K' t`` for ``X2 = R X1 + t``; pass
    ``-R^T t`` or ``t``. Rosenhahn (1999), eqs. (4.140)-(4.143) (there ``s``, ``r``) and
    (4.163)-(4.166) (the same in terms of ``E``, whose null vector is ``direction``).

    Returns
    -------
    ndarray of shape (2, 2, 3), complex
        ``[branch, point, xyz]``; branch 0 is the tangent with ``Im(tau) >= 0``.

    Parameters
    ----------
    direction : ndarray of shape (3,)
        Normalised epipole direction (``-R^T t`` for image 1, ``t`` for image 2).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.5, eqs. (4.117),
       (4.140)-(4.143), (4.163)-(4.166).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [0.3, 0.2, 1.0])  # X2 = R X1 + t
    >>> p = K @ (-R.T @ t)  # image 1's epipole
    >>> from invpose.camera.selfcalib.pascal import epipole_invariants, motion_invariants
    >>> a, b = motion_invariants(-R.T @ t), epipole_invariants(p, K)  # K drops out
    >>> gap = max(np.linalg.norm(np.cross(x, y)) for x, y in zip(a.reshape(-1, 3), b.reshape(-1, 3)))
    >>> a.shape, bool(gap < 1e-9)
    ((2, 2, 3), True)
    """
    s = np.asarray(direction, dtype=float)
    s = -s if s[2] < 0 else s
    return _alphas(tangent_lines(s, np.eye(3)))


def epipole_invariants(p: np.ndarray, K: np.ndarray) -> np.ndarray:
    """The alpha's from a measured epipole ``p`` (3,) and a candidate ``K``: shape (2, 2, 3) complex.

    Tangents from ``p`` to the image of the absolute conic (``W = K K^T``), ``m = K^T l_c``, then the
    Pascal points of the hexagon (Rosenhahn (1999), Sec. 4.5, step 2).

    Parameters
    ----------
    p : ndarray of shape (3,)
        Measured epipole (homogeneous pixels).
    K : ndarray of shape (3, 3)
        Candidate calibration.

    Returns
    -------
    ndarray of shape (2, 2, 3), complex
        ``[branch, point, xyz]``, as :func:`motion_invariants`.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.5, eqs. (4.106), (4.117),
       step 2.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [0.3, 0.2, 1.0])  # X2 = R X1 + t
    >>> p = K @ (-R.T @ t)  # image 1's epipole
    >>> from invpose.camera.selfcalib.pascal import epipole_invariants
    >>> a, b = epipole_invariants(p, K), epipole_invariants(-3.0 * p, K)  # the scale of p does not matter
    >>> bool(max(np.linalg.norm(np.cross(x, y)) for x, y in zip(a.reshape(-1, 3), b.reshape(-1, 3))) < 1e-9)
    True
    """
    p = np.asarray(p, dtype=float)
    p = -p if p[2] < 0 else p
    lines = tangent_lines(p, K @ K.T)
    return _alphas(lines @ K)  # rows: (K^T l)^T = l^T K


def _cross_sine(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    c = np.cross(a, b)
    return c / (np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1))[..., None]


def pascal_residuals(p: np.ndarray, K: np.ndarray, invariants: np.ndarray) -> np.ndarray:
    """Well-scaled residual of the Pascal equations for one epipole, (12,) real.

    For each branch and Pascal point the normalised cross product of the measured and the motion's
    homogeneous complex point (zero iff they are the same projective point); real and imaginary
    parts. The branch pairing with the smaller norm is used.

    Parameters
    ----------
    p : ndarray of shape (3,)
        Measured epipole (homogeneous pixels).
    K : ndarray of shape (3, 3)
        Candidate calibration.
    invariants : ndarray of shape (2, 2, 3), complex
        :func:`motion_invariants` of the known motion.

    Returns
    -------
    ndarray of shape (12,)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.5, steps 1-3.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [0.3, 0.2, 1.0])  # X2 = R X1 + t
    >>> p = K @ (-R.T @ t)  # image 1's epipole
    >>> from invpose.camera.selfcalib.pascal import motion_invariants, pascal_residuals
    >>> invariants = motion_invariants(-R.T @ t)
    >>> K_wrong = K.copy()
    >>> K_wrong[0, 0] = 800.0
    >>> right, wrong = pascal_residuals(p, K, invariants), pascal_residuals(p, K_wrong, invariants)
    >>> bool(np.abs(right).max() < 1e-12), bool(np.abs(wrong).max() > 1e-4)
    (True, True)
    """
    meas = epipole_invariants(p, K)
    r_same = _cross_sine(meas, invariants)
    r_swap = _cross_sine(meas, invariants[::-1])
    r = r_same if np.linalg.norm(r_same) <= np.linalg.norm(r_swap) else r_swap
    r = r.reshape(-1)
    return np.concatenate([r.real, r.imag])


def pencil_invariants(F: np.ndarray, K: np.ndarray) -> np.ndarray:
    """The alphas of section 4.5.1, step 4: tangents ``l = F^T (1, tau', 0)^T`` to the conic ``K K^T``.

    Rosenhahn (1999), eqs. (4.144)-(4.148) (Lemma 4.4) and step 4 after (4.167). The thesis writes
    ``m^T F m' = 0`` (its ``F`` is the transpose of ours, ``x2^T F x1 = 0``), so its ``F (1, tau', 0)^T``
    is ``F^T (1, tau', 0)^T`` here: the epipolar line in image 1 of the point ``(1, tau', 0)`` of image 2.
    ``tau'`` solves the tangency ``l^T K K^T l = 0`` (a quadratic), then the Pascal points of
    ``K^T l``. Equal to :func:`epipole_invariants` of the epipole ``e1`` (``F e1 = 0``): the lines
    ``F^T x`` form the pencil through ``e1``.

    Parameters
    ----------
    F : ndarray of shape (3, 3)
        Rank-2 fundamental matrix (``x2^T F x1 = 0``).
    K : ndarray of shape (3, 3)
        Candidate calibration of image 1.

    Returns
    -------
    ndarray of shape (2, 2, 3), complex
        ``[branch, point, xyz]``, branches in no particular order.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.5.1, Lemma 4.4, eqs.
       (4.144)-(4.148), step 4.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [0.3, 0.2, 1.0])  # X2 = R X1 + t
    >>> p = K @ (-R.T @ t)  # image 1's epipole
    >>> from invpose.camera.epipolar import fundamental_from_motion
    >>> from invpose.camera.selfcalib.pascal import epipole_invariants, pencil_invariants
    >>> a, b = pencil_invariants(fundamental_from_motion(K, K, R, t), K), epipole_invariants(p, K)
    >>> def sine(x, y):
    ...     return np.linalg.norm(np.cross(x, y)) / (np.linalg.norm(x) * np.linalg.norm(y))
    >>> pairings = (a, a[::-1])  # the branches may come in either order
    >>> bool(min(max(sine(x, y) for x, y in zip(c.reshape(-1, 3), b.reshape(-1, 3))) for c in pairings) < 1e-9)
    True
    """
    F = np.asarray(F, dtype=float)
    d0, d1 = F.T[:, 0], F.T[:, 1]  # F^T (1, tau', 0) = d0 + tau' d1
    W = K @ K.T
    k0, k1, k2 = d0 @ W @ d0, 2 * d0 @ W @ d1, d1 @ W @ d1
    disc = np.sqrt(complex(k1 * k1 - 4 * k2 * k0))
    lines = np.array([d0 + (-k1 + sg * disc) / (2 * k2) * d1 for sg in (1, -1)])
    return _alphas(lines @ K)


def transfer_residuals(F: np.ndarray, K: np.ndarray, invariants2: np.ndarray) -> np.ndarray:
    """Variant, not in the thesis: the tangents from image 1's epipole carried through ``F`` to image 2.

    The two tangents ``l1`` from ``e1`` (``F e1 = 0``) to the image of the absolute conic ``K K^T`` meet
    the line at infinity in ``x1 = l1 x (0, 0, 1)`` (the thesis' ``(1, tau, 0)``, Lemma 4.4); their
    epipolar lines ``F x1`` in image 2 must be the tangents there (Kruppa's condition, 4.19-4.31), so
    the Pascal points of ``K^T F x1`` must equal the motion's for image 2. Two real equations beyond
    the epipoles (a complex-conjugate pair of lines of the pencil): with both epipoles six of ``F``'s
    seven degrees of freedom are used. Same ``K`` in both images only.

    Parameters
    ----------
    F : ndarray of shape (3, 3)
        Fundamental matrix in the coordinates ``K`` refers to (``x2^T F x1 = 0``).
    K : ndarray of shape (3, 3)
        Candidate calibration (both images).
    invariants2 : ndarray of shape (2, 2, 3), complex
        :func:`motion_invariants` of image 2's epipole direction.

    Returns
    -------
    ndarray of shape (12,)
        As :func:`pascal_residuals`.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.3 (Kruppa's condition), Sec.
       4.5 (the Pascal points).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [0.3, 0.2, 1.0])  # X2 = R X1 + t
    >>> p = K @ (-R.T @ t)  # image 1's epipole
    >>> from invpose.camera.epipolar import fundamental_from_motion
    >>> from invpose.camera.selfcalib.pascal import motion_invariants, transfer_residuals
    >>> F = fundamental_from_motion(K, K, R, t)
    >>> bool(np.abs(transfer_residuals(F, K, motion_invariants(t))).max() < 1e-9)
    True
    """
    e1 = np.linalg.svd(F)[2][-1]
    e1 = -e1 if e1[2] < 0 else e1
    x1 = np.cross(tangent_lines(e1, K @ K.T), [0.0, 0.0, 1.0])
    meas = _alphas((F @ x1.T).T @ K)
    r_same = _cross_sine(meas, invariants2)
    r_swap = _cross_sine(meas, invariants2[::-1])
    r = r_same if np.linalg.norm(r_same) <= np.linalg.norm(r_swap) else r_swap
    r = r.reshape(-1)
    return np.concatenate([r.real, r.imag])


def thesis_invariants_4_140(s: np.ndarray) -> tuple[complex, complex]:
    """``alpha'_11, alpha'_21`` exactly as printed in Rosenhahn (1999), eqs. (4.140)-(4.141) for the epipole ``s``.

    Kept to check the printed formula: they are the inhomogeneous coordinates of ``alpha_2`` on the
    branch with ``Im(tau) < 0`` (``tests/camera/selfcalib/test_pascal.py``).

    Parameters
    ----------
    s : ndarray of shape (3,)
        The epipole direction (``s_3 > 0``).

    Returns
    -------
    alpha_11, alpha_21 : complex

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (4.140)-(4.141).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.pascal import motion_invariants, thesis_invariants_4_140
    >>> s = np.array([0.3, -0.2, 1.0])
    >>> a = motion_invariants(s)[1, 1]  # alpha_2 on the Im(tau) < 0 branch
    >>> a11, a21 = thesis_invariants_4_140(s)
    >>> bool(abs(a11 - a[0] / a[2]) < 1e-12), bool(abs(a21 - a[1] / a[2]) < 1e-12)
    (True, True)
    """
    s1, s2, s3 = (float(v) for v in s)
    q = np.sqrt(complex(s3**2 * (s1**2 + s2**2 + s3**2)))
    den = -1j * s3 * s1 * s2 - s3 * q - s3**3 - s3 * s1**2 + 1j * s1 * q + s2 * s3**2
    a11 = -(-s3 * s1 * s2 + 1j * s3 * q - 1j * s3**3 - 1j * s3 * s1**2 + s1 * q - 1j * s2 * s3**2) / den
    a21 = -2 * s3 * (s3**2 + s1**2) / den
    return complex(a11), complex(a21)


def thesis_invariants_4_163(E: np.ndarray) -> tuple[complex, complex, complex, complex]:
    """``alpha'_11, alpha'_12, alpha'_21, alpha'_22`` as printed in Rosenhahn (1999), (4.163)-(4.167).

    ``E`` in the thesis' convention (``m^T E m' = 0``, the transpose of ours; ``E = [t]_x R`` for the
    thesis' motion, left null vector ``s``, the first image's epipole direction). With
    ``P = |E_2|^2 E_1 - (E_1.E_2 + sqrt(v_3)) E_2`` (columns ``E_j``; ``v_3 = -|E_1 x E_2|^2``, eq. 4.167),
    the tangent from ``s`` to ``x.x = 0`` written as ``E (1, tau', 0)^T``, the printed fractions are
    ``i(iP_1 + P_2 - P_3) / (iP_1 - P_2 - P_3)``, ``-2 P_2 / (iP_1 - P_2 - P_3)``,
    ``(1 - i) P_1 / (-iP_1 - P_2 - iP_3)`` and ``-(P_1 - iP_3 - P_2) / (-iP_1 - P_2 - iP_3)``. Kept to
    check the printed formulas (``tests/camera/selfcalib/test_pascal.py``): the first two are ``alpha_2``'s
    inhomogeneous coordinates for that tangent, the last two the meet of the line ``A'B`` with the line
    through ``alpha_2`` and the printed ``alpha'_3 = (1 - i, 1 - i, 2)`` (the thesis' "alpha_1"); they
    reproduce the worked example (4.154)-(4.157). Only ``E_1, E_2`` enter: nothing but the epipole.

    Parameters
    ----------
    E : ndarray of shape (3, 3)
        Essential matrix in the thesis' convention.

    Returns
    -------
    alpha_11, alpha_12, alpha_21, alpha_22 : complex

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.5.1, eqs. (4.154)-(4.157),
       (4.163)-(4.167).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about
    >>> from invpose.camera.epipolar import skew
    >>> from invpose.camera.selfcalib.pascal import motion_invariants, thesis_invariants_4_163
    >>> R, t = motion_about("xy", [10.0, 20.0], [0.3, 0.2, 1.0])
    >>> a11, a12, _, _ = thesis_invariants_4_163(skew(t) @ R)
    >>> bool(min(abs(a11 - a[0] / a[2]) + abs(a12 - a[1] / a[2]) for a in motion_invariants(t)[:, 1]) < 1e-12)
    True
    """
    E = np.asarray(E, dtype=float)
    c0, c1 = E[:, 0], E[:, 1]
    v3 = -float(np.sum(np.cross(c0, c1) ** 2))
    q = np.sqrt(complex(v3))
    P1, P2, P3 = (c1 @ c1) * c0 - (c0 @ c1 + q) * c1
    d1 = 1j * P1 - P2 - P3
    d2 = -1j * P1 - P2 - 1j * P3
    a11 = 1j * (1j * P1 + P2 - P3) / d1
    a12 = -2 * P2 / d1
    a21 = (1 - 1j) * P1 / d2
    a22 = -(P1 - 1j * P3 - P2) / d2
    return complex(a11), complex(a12), complex(a21), complex(a22)
