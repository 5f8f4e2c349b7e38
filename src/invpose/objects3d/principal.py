"""Principal axes (order 2) with signs and parity from third-order moments.

The classical normalization: the eigenvectors of the central second-moment (covariance) matrix give
the axes, up to sign; third-order moments fix the signs. It is undefined where eigenvalues coincide
(an inertia ellipsoid of revolution, or a sphere), which is exactly where Canterakis' third-order
method (:mod:`invpose.objects3d.canterakis`) is needed; on resampled real data it is usually the
more robust of the two where the eigenvalues are well separated (measured in ``docs/objects3d.md``).

Sign rule for axis ``e_i`` (eigenvalues descending): the sign of the skewness ``T_iii`` when it is
not small, else the sign of the dipole component ``sum_j T_ijj`` (both flip with ``e_i`` only).
With ``proper_only`` the third axis is ``e_1 x e_2``; otherwise its sign is fixed the same way and
``det = -1`` reports a reflection.

The dipole ``sum_j T_ijj`` is the third-order spherical moment ``hat F_31`` of Canterakis (1995), eq. (6) in
Cartesian form (Sec. 5.1: ``2C`` is its length, ``2C lambda`` its z component), the vector Canterakis'
normalization starts from.
"""

from __future__ import annotations

import math

from dataclasses import dataclass

import numpy as np

DEGENERATE_TOL = 1e-7


@dataclass(frozen=True)
class PrincipalResult:
    """Principal-axes frame: ``rotation`` (3, 3) has the axes as columns (object = R . normal form).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.objects3d import object_moments, principal_axes_from_moments
    >>> pts, w = sample_points(n=300)
    >>> pr = principal_axes_from_moments(object_moments(pts, 3, weights=w).central)
    >>> pr.rotation.shape, bool(np.all(np.diff(pr.eigenvalues) >= 0) or np.all(np.diff(pr.eigenvalues) <= 0))
    ((3, 3), True)
    """

    rotation: np.ndarray
    eigenvalues: np.ndarray
    conditioning: dict[str, float]
    degenerate: bool
    reason: str = ""


def _covariance_from_moments(M: np.ndarray) -> np.ndarray:
    """Second central moments divided by the mass, (3, 3), from central moments ``M``."""
    m0 = M[0, 0, 0]
    S = np.array(
        [
            [M[2, 0, 0], M[1, 1, 0], M[1, 0, 1]],
            [M[1, 1, 0], M[0, 2, 0], M[0, 1, 1]],
            [M[1, 0, 1], M[0, 1, 1], M[0, 0, 2]],
        ]
    )
    return S / m0


def _third_order_tensor(M: np.ndarray) -> np.ndarray:
    """Symmetric tensor ``T[i, j, k] = integral f x_i x_j x_k`` (3, 3, 3) from moments ``M``."""
    return M[_TENSOR_EXPONENTS]


def _exponents() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each ``(i, j, k)`` the exponents ``(e_x, e_y, e_z)`` of ``x_i x_j x_k``, as index arrays (3, 3, 3)."""
    ijk = np.indices((3, 3, 3)).reshape(3, -1).T
    e = np.array([np.bincount(t, minlength=3) for t in ijk]).T.reshape(3, 3, 3, 3)
    return e[0], e[1], e[2]


_TENSOR_EXPONENTS = _exponents()


def _eigen_gap(eigenvalues: np.ndarray) -> float:
    """Smallest relative gap ``min(l1 - l2, l2 - l3) / l1`` of descending eigenvalues."""
    l1, l2, l3 = eigenvalues
    return float(min(l1 - l2, l2 - l3) / l1) if l1 > 0 else 0.0


def principal_axes_from_moments(M: np.ndarray, *, proper_only: bool = False,
                                tol: float = DEGENERATE_TOL) -> PrincipalResult:
    """Principal axes frame with third-order sign fixing, from central moments ``M`` (order >= 3).

    Parameters
    ----------
    M : ndarray of shape (N+1, N+1, N+1), N >= 3
        Central geometric moments.
    proper_only : bool, keyword-only
        Third axis ``e_1 x e_2`` (``det = +1``).
    tol : float, keyword-only
        Relative eigenvalue gap below which the axes count as undetermined.

    Returns
    -------
    PrincipalResult
        ``rotation`` with the axes as columns (eigenvalues descending).


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995,
       eq. (6) (the dipole hat F_31 that fixes the axis signs).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.objects3d import principal_axes_from_moments
    >>> from invpose.rotations import angle_between, matrix_from_rotvec
    >>> pts, w = sample_points(n=500)
    >>> M = invpose.central_moments(pts, 3, weights=w)
    >>> R = matrix_from_rotvec([0.2, 0.4, -0.3])
    >>> a, b = principal_axes_from_moments(M), principal_axes_from_moments(invpose.linear_transform_moments(M, R))
    >>> a.degenerate, round(angle_between(b.rotation @ a.rotation.T, R), 6)
    (False, 0.0)
    """
    return principal_axes_pair(M, tol=tol)[1 if proper_only else 0]


def principal_axes_pair(M: np.ndarray, *, tol: float = DEGENERATE_TOL) -> tuple[PrincipalResult, PrincipalResult]:
    """:func:`principal_axes_from_moments` of ``M`` without and with ``proper_only``, from one eigen
    decomposition and one sign fixing (the first two axes' signs are the same in both).

    Parameters
    ----------
    M : ndarray of shape (N+1, N+1, N+1), N >= 3
        Central geometric moments.
    tol : float, keyword-only
        As :func:`principal_axes_from_moments`.

    Returns
    -------
    tuple of PrincipalResult
        ``(rotoreflection allowed, proper only)``.

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.objects3d.principal import principal_axes_pair
    >>> pts, w = sample_points(n=500)
    >>> free, proper = principal_axes_pair(invpose.central_moments(pts, 3, weights=w))
    >>> bool(np.allclose(free.rotation[:, :2], proper.rotation[:, :2])), round(float(np.linalg.det(proper.rotation)), 9)
    (True, 1.0)
    """
    cov = _covariance_from_moments(M)
    w, V = np.linalg.eigh(cov)
    w, V = w[::-1], V[:, ::-1]
    gap = _eigen_gap(w)
    T = _third_order_tensor(M)
    m0 = float(M[0, 0, 0])
    # of the third-order tensor in the eigenframe, Tn = T(V, V, V) / m0, only Tn[i, i, i] and the traces
    # sum_j Tn[i, j, j] = V^T (sum_q T[:, q, q]) / m0 (V orthogonal) are needed (as Python floats)
    diag3 = np.einsum("pqr,pi,qi,ri->i", T, V, V, V).tolist()
    traces = (V.T @ np.einsum("pqq->p", T)).tolist()
    total = float(np.sum(w))
    signs, sizes = [], []
    for d3, tr, wi in zip(diag3, traces, w.tolist()):
        if not wi > 1e-14 * total:  # no extent along this axis (a flat or a thin object): its sign is undetermined
            sizes.append(0.0)
            signs.append(1.0)
            continue
        sig = math.sqrt(wi)
        skew = d3 / m0 / sig**3
        dip = tr / m0 / (sig * total)
        val = skew if abs(skew) > 0.05 else (dip if abs(dip) > abs(skew) else skew)
        sizes.append(abs(val))
        signs.append(1.0 if val >= 0 else -1.0)
    R = V * signs
    Rp = R.copy()
    (x1, y1, z1), (x2, y2, z2) = R[:, 0].tolist(), R[:, 1].tolist()
    Rp[:, 2] = (y1 * z2 - z1 * y2, z1 * x2 - x1 * z2, x1 * y2 - y1 * x2)  # e_1 x e_2
    return (_principal_result(R, w, gap, min(sizes), tol), _principal_result(Rp, w, gap, min(sizes[:2]), tol))


def _principal_result(R: np.ndarray, w: np.ndarray, gap: float, sign: float, tol: float) -> PrincipalResult:
    cond = {"gap": gap, "sign": sign}
    if not gap > tol:
        return PrincipalResult(R, w, cond, True, "principal axes undefined: two second-moment eigenvalues coincide")
    if not sign > tol:
        return PrincipalResult(R, w, cond, True, "an axis sign is undetermined: its third-order moments vanish")
    return PrincipalResult(R, w, cond, False)
