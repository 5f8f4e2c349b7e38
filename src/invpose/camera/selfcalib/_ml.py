"""Maximum-likelihood refinement of ``K`` and the identifiability check shared by every method.

The final step of every self-calibration method: minimise the Sampson error of all
correspondences (:func:`invpose.camera.epipolar.sampson_residuals`, the first-order ML cost for
Gaussian pixel noise) over the free entries of ``K`` with

* the motion known: ``F_i = K'^-T [t_i]_x R_i K^-1`` (Rosenhahn (1999), eq. 4.161), or
* the motion unknown (Kruppa): jointly over ``K`` and each pair's rotation and translation direction,
  started from the decomposition of ``E_i = K^T F_i K`` (eq. 5.1).

Identifiability: the Gauss-Newton Hessian ``J^T J`` at the optimum gives the covariance of the
parameters (noise variance estimated from the residual, with a floor). Critical motions make it
(nearly) singular: then the parameters along the weak eigenvectors have a huge standard deviation and
are named as undetermined, and the answer is flagged degenerate instead of a confident ``K``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from collections.abc import Sequence

import numpy as np
from scipy.optimize import least_squares

from ...rotations import matrix_from_rotvec
from ..epipolar import decompose_essential, essential_from_fundamental, sampson_residuals, skew

__all__ = ["KModel", "MLResult", "ml_refine", "identifiability"]


class KModel:
    """Free entries of ``K`` in normalised units (image size ``s = max(W, H)``, centre ``c``).

    Parameters (in this order, those that are free): ``k11/s``, ``k22/s`` (absent with a known
    ``aspect = k22/k11``), ``(k13 - cx)/s``, ``(k23 - cy)/s``, ``k12/s`` (absent with zero skew).
    """

    def __init__(self, image_size: tuple[float, float], *, zero_skew: bool = True, aspect: float | None = None):
        w, h = float(image_size[0]), float(image_size[1])
        self.s = max(w, h)
        self.c = ((w - 1) / 2.0, (h - 1) / 2.0)
        self.aspect = None if aspect is None else float(aspect)
        self.zero_skew = zero_skew
        names = ["k11", "k22", "k13", "k23", "k12"]
        if aspect is not None:
            names.remove("k22")
        if zero_skew:
            names.remove("k12")
        self.names = tuple(names)

    @property
    def n(self) -> int:
        return len(self.names)

    def to_K(self, p: np.ndarray) -> np.ndarray:
        d = dict(zip(self.names, np.asarray(p, dtype=float)))
        k11 = d["k11"] * self.s
        k22 = d["k22"] * self.s if "k22" in d else self.aspect * k11  # type: ignore[operator]
        k12 = d.get("k12", 0.0) * self.s
        k13 = d["k13"] * self.s + self.c[0]
        k23 = d["k23"] * self.s + self.c[1]
        return np.array([[k11, k12, k13], [0.0, k22, k23], [0.0, 0.0, 1.0]])

    def from_K(self, K: np.ndarray) -> np.ndarray:
        K = np.asarray(K, dtype=float) / K[2, 2]
        d = {
            "k11": K[0, 0] / self.s,
            "k22": K[1, 1] / self.s,
            "k13": (K[0, 2] - self.c[0]) / self.s,
            "k23": (K[1, 2] - self.c[1]) / self.s,
            "k12": K[0, 1] / self.s,
        }
        return np.array([d[n] for n in self.names])

    def default_K(self, focal: float | None = None) -> np.ndarray:
        f = self.s if focal is None else focal
        a = 1.0 if self.aspect is None else self.aspect
        return np.array([[f, 0.0, self.c[0]], [0.0, a * f, self.c[1]], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class MLResult:
    """Outcome of :func:`ml_refine`.

    Attributes
    ----------
    K : ndarray (3, 3)
        Refined calibration of the first image of every pair (and of both with ``same_intrinsics``).
    K2 : list of ndarray (3, 3)
        Per pair, the second image's ``K`` (equal to ``K`` with ``same_intrinsics``).
    motions : list of (R, t)
        Per pair, the (given or refined) relative motion, ``t`` of unit length when refined.
    rms : float
        RMS Sampson residual in pixels.
    std : dict
        Standard deviation (pixels) of each free parameter of ``K``.
    conditioning : float
        Condition number of the Hessian block of ``K`` in normalised units (inf when singular).
    undetermined : tuple of str
        Parameters of ``K`` the data do not determine.
    """

    K: np.ndarray
    K2: list = field(default_factory=list)
    motions: list = field(default_factory=list)
    rms: float = float("nan")
    std: dict = field(default_factory=dict)
    conditioning: float = float("inf")
    undetermined: tuple = ()


def identifiability(
    jac: np.ndarray,
    resid: np.ndarray,
    k_index: Sequence[int],
    names: Sequence[str],
    scale: float,
    focal: float,
    *,
    noise_floor: float = 0.5,
    max_rel_std: float = 0.1,
    null_rtol: float = 1e-10,
) -> tuple[dict, float, tuple]:
    """Standard deviations, conditioning and undetermined parameters from a least-squares Jacobian.

    Parameters
    ----------
    jac : ndarray of shape (M, P)
        Jacobian of the residuals (pixels) with respect to all parameters.
    resid : ndarray of shape (M,)
        Residuals at the optimum (pixels).
    k_index : sequence of int
        Columns of ``jac`` that belong to ``K`` (normalised units, multiplied by ``scale`` for pixels).
    names : sequence of str
        Names of those parameters.
    scale : float
        Pixels per normalised unit.
    focal : float
        Focal length (pixels) the standard deviations are compared with.
    noise_floor : float
        Smallest pixel noise assumed (exact synthetic data would otherwise look infinitely certain).
    max_rel_std : float
        A parameter whose standard deviation exceeds ``max_rel_std * focal`` is undetermined.
    null_rtol : float
        Eigenvalues of ``J^T J`` below ``null_rtol`` times the largest span the exact null space;
        parameters with a component > 0.3 in it are undetermined (standard deviation inf).

    Returns
    -------
    std : dict name -> float (pixels)
    conditioning : float
    undetermined : tuple of str
    """
    m, p = jac.shape
    sigma2 = max(float(resid @ resid) / max(m - p, 1), noise_floor**2)
    H = jac.T @ jac
    ev, V = np.linalg.eigh(H)
    top = max(ev[-1], 1e-300)
    null = ev <= null_rtol * top
    k_index = list(k_index)
    # exact (structural) null directions: the parameters they move are undetermined
    w = np.sqrt((V[np.ix_(k_index, np.flatnonzero(null))] ** 2).sum(axis=1))
    und_null = {n for n, c in zip(names, w) if c > 0.3}
    cov = (V[:, ~null] / ev[~null]) @ V[:, ~null].T * sigma2
    std_n = np.sqrt(np.maximum(np.diag(cov)[k_index], 0.0))
    std = {n: (float("inf") if n in und_null else float(sd * scale)) for n, sd in zip(names, std_n)}
    # conditioning of the K block after eliminating the nuisance parameters (Schur complement)
    Hk = H[np.ix_(k_index, k_index)]
    other = [i for i in range(p) if i not in k_index]
    if other:
        Ho = H[np.ix_(other, other)]
        Hko = H[np.ix_(k_index, other)]
        Hk = Hk - Hko @ np.linalg.pinv(Ho, rcond=1e-12) @ Hko.T
    evk = np.linalg.eigvalsh(0.5 * (Hk + Hk.T))
    cond = float(evk[-1] / evk[0]) if evk[0] > 0 else float("inf")
    undetermined = tuple(n for n in names if n in und_null or std[n] > max_rel_std * focal)
    return std, cond, undetermined


def _pose_params(R0: np.ndarray, t0: np.ndarray):
    t0 = np.asarray(t0, float) / np.linalg.norm(t0)
    # basis of the tangent plane of the sphere at t0
    a = np.eye(3)[np.argmin(np.abs(t0))]
    b1 = np.cross(t0, a)
    b1 /= np.linalg.norm(b1)
    b2 = np.cross(t0, b1)

    def build(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        R = matrix_from_rotvec(q[:3]) @ R0
        t = t0 + q[3] * b1 + q[4] * b2
        return R, t / np.linalg.norm(t)

    return build


def _start(pairs: Sequence, K0: np.ndarray, K2_0: list, model: KModel, same_intrinsics: bool, known_motion: bool):
    """The start ``[K, K'_i (different intrinsics), pose_i (motion unknown)]`` and the pose builders
    (None with known motion; an unknown pose starts from ``E = K0^T F K0``)."""
    p_parts = [model.from_K(K0)]
    if not same_intrinsics:
        p_parts += [model.from_K(k) for k in K2_0]
    if known_motion:
        return np.concatenate(p_parts), None
    builders = []
    for pr in pairs:
        E = essential_from_fundamental(pr.F, K0, K0)
        R0, t0, _ = decompose_essential(E, pr.x1, pr.x2, K0, K0)
        builders.append(_pose_params(R0, t0))
        p_parts.append(np.zeros(5))
    return np.concatenate(p_parts), builders


def _unpacker(pairs: Sequence, model: KModel, same_intrinsics: bool, builders: list | None):
    """``p -> (K, [K'_i], [(R_i, t_i)])`` for the parameter layout of :func:`_start`."""
    npairs, nk = len(pairs), model.n
    off_m = nk * (1 if same_intrinsics else 1 + npairs)

    def unpack(p: np.ndarray):
        K = model.to_K(p[:nk])
        K2 = [K] * npairs if same_intrinsics else [model.to_K(p[nk * (i + 1) : nk * (i + 2)]) for i in range(npairs)]
        if builders is None:
            mot = [(np.asarray(pr.R, float), np.asarray(pr.t, float)) for pr in pairs]
        else:
            mot = [builders[i](p[off_m + 5 * i : off_m + 5 * i + 5]) for i in range(npairs)]
        return K, K2, mot

    return unpack


def _sampson(pairs: Sequence, unpack):
    """The residual function: Sampson errors (pixels) of all pairs under ``F = K'^-T [t]x R K^-1``."""

    def fun(p: np.ndarray) -> np.ndarray:
        K, K2, mot = unpack(p)
        Ki = np.linalg.inv(K)
        out = []
        for pr, k2, (R, t) in zip(pairs, K2, mot):
            F = np.linalg.inv(k2).T @ skew(t) @ R @ Ki
            out.append(sampson_residuals(F, pr.x1, pr.x2))
        return np.concatenate(out)

    return fun


def ml_refine(
    pairs: Sequence,
    K0: np.ndarray,
    model: KModel,
    *,
    same_intrinsics: bool = True,
    K2_0: Sequence[np.ndarray] | None = None,
    known_motion: bool = True,
    noise_floor: float = 0.5,
    max_rel_std: float = 0.1,
) -> MLResult:
    """Minimise the Sampson error of all correspondences over ``K`` (and what else is unknown).

    Parameters
    ----------
    pairs : sequence
        Objects with ``x1, x2`` (N, 2) pixel arrays and, when ``known_motion``, ``R`` (3, 3) and ``t``
        (3,) with ``X2 = R X1 + t``; without motion they need ``F`` (3, 3) for the start.
    K0 : ndarray (3, 3)
        Start.
    model : KModel
        Which entries of ``K`` are free.
    same_intrinsics : bool
        One ``K`` for every image; otherwise ``K`` is the (shared) first camera and each pair's second
        camera has its own ``K'`` (started from ``K2_0`` or ``K0``).
    known_motion : bool
        Motion given (fixed) or refined jointly (started from ``E = K^T F K``).
    """
    K2_0 = list(K2_0) if K2_0 is not None else [K0] * len(pairs)
    p0, builders = _start(pairs, K0, K2_0, model, same_intrinsics, known_motion)
    unpack = _unpacker(pairs, model, same_intrinsics, builders)
    fun = _sampson(pairs, unpack)
    nres = sum(len(pr.x1) for pr in pairs)
    method = "lm" if nres >= len(p0) else "trf"
    res = least_squares(fun, p0, method=method, x_scale="jac", max_nfev=100 * (len(p0) + 1))
    Kfit = model.to_K(res.x)
    # compare standard deviations with the smaller fitted focal length (a wrongly huge focal length
    # must not make its own uncertainty look small); fall back to the start if the fit is not positive
    focal_ref = min(Kfit[0, 0], Kfit[1, 1])
    focal_ref = focal_ref if focal_ref > 0 else abs(float(K0[0, 0]))
    std, cond, und = identifiability(
        res.jac, res.fun, range(model.n), model.names, model.s, focal_ref,
        noise_floor=noise_floor, max_rel_std=max_rel_std,
    )
    x = res.x.copy()
    for i, n in enumerate(model.names):
        if not np.isfinite(std[n]):  # exactly free: it drifted along the null space; report the start
            x[i] = p0[i]
    K, K2, mot = unpack(x)
    rms = float(np.sqrt(np.mean(res.fun**2)))
    return MLResult(K=K, K2=list(K2), motions=mot, rms=rms, std=std, conditioning=cond, undetermined=und)
