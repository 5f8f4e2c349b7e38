"""Camera self-calibration: the entry point :func:`calibrate` (Kruppa or Pascal, then ML refinement).

Rosenhahn (1999), Chs. 4-5. ``K = [[k11, k12, k13], [0, k22, k23], [0, 0, 1]]`` (pixels);
each pair holds corresponding pixels ``x1, x2`` and, for the Pascal method, the known relative motion
``X2 = R X1 + t``. Steps:

1. ``F`` per pair (:func:`invpose.camera.epipolar.estimate_fundamental`: RANSAC, Hartley's 8-point, eq. 5.3).
2. The method: ``pascal`` (:mod:`invpose.camera.selfcalib.pascal`, needs the motions) or ``kruppa``
   (:mod:`invpose.camera.selfcalib.kruppa`, Hartley's form (Hartley (1997)), >= 3 pairs, no motion, started
   from Bougnoux's focal length (Bougnoux (1998))). Both are nonlinear least
   squares in normalised units, solved by Levenberg-Marquardt from the few best of a coarse set of
   starts (a focal-length sweep with the principal point at the image centre, plus for Pascal the
   closed-form solution of its equivalent linear equations), not by a grid search.
3. Maximum-likelihood refinement (:mod:`invpose.camera.selfcalib._ml`): the Sampson error of all inlier
   correspondences over ``K`` (motion known, or refined jointly for Kruppa).
4. Identifiability from the ML Hessian: parameters with a standard deviation above
   ``max_rel_std * k11`` are named undetermined and the result is ``degenerate``.

References
----------
.. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
   Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Chs. 4-5.
.. [2] R. I. Hartley, "Kruppa's equations derived from the fundamental matrix", IEEE Trans. PAMI 19(2),
   133-135, 1997.
.. [3] S. Bougnoux, "From projective to Euclidean space under any practical situation, a criticism of
   self-calibration", ICCV 1998.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any
from collections.abc import Sequence

import numpy as np
from scipy.optimize import least_squares

from ...errors import InputError
from ._problem import ImagePair, Prepared as _Prepared, Problem as _Problem
from ._equations import kruppa_equations, pascal_equations
from ._ml import KModel, ml_refine
from ..epipolar import estimate_fundamental, sampson_residuals, skew

__all__ = ["ImagePair", "Calibration", "calibrate", "weak_parameters"]

METHODS = ("pascal", "kruppa")


@dataclass(frozen=True)
class Calibration:
    """Result of :func:`calibrate`.

    Attributes
    ----------
    K : ndarray of shape (3, 3)
        Calibration (of every image, or of the first image of each pair with different intrinsics).
    residual : float
        RMS Sampson residual (pixels) of the inlier correspondences under ``K`` (and the motions).
    degenerate : bool
        True when the data do not determine ``K`` (critical motion, too little data): do not trust it.
    reason : str
        Why it is degenerate ("" otherwise).
    method : str
        ``"pascal"`` or ``"kruppa"``.
    undetermined : tuple of str
        Names of the entries of ``K`` that are not determined.
    std : dict
        Standard deviation (pixels) of each free entry of ``K``, from the ML Hessian.
    conditioning : float
        Condition number of the ML Hessian block of ``K`` (normalised units).
    K_method : ndarray (3, 3)
        The method's own estimate before the ML refinement.
    method_residual : float
        RMS of the method's residuals (dimensionless) at ``K_method``.
    method_undetermined : tuple of str
        Entries the method's own equations leave undetermined (null space of their Jacobian).
    K2 : list of ndarray (3, 3)
        Second camera of each pair (equal to ``K`` with ``same_intrinsics``).
    n_pairs, n_matches : int
        Pairs used and inlier correspondences in total.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Secs. 4.3-4.5.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib import calibrate
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> pair = synthetic_pair(K, *motion_about("xy", [10.0, 20.0], [0.3, 0.2, 1.0]), 60, rng=np.random.default_rng(0))
    >>> cal = calibrate([pair], "pascal", (512, 512), ransac=False)
    >>> cal.method, cal.K.shape, sorted(cal.as_dict())[:3]
    ('pascal', (3, 3), ['K', 'K_method', 'conditioning'])
    """

    K: np.ndarray
    residual: float
    degenerate: bool
    reason: str
    method: str
    undetermined: tuple = ()
    std: dict = field(default_factory=dict)
    conditioning: float = float("inf")
    K_method: np.ndarray | None = None
    method_residual: float = float("nan")
    method_undetermined: tuple = ()
    K2: list = field(default_factory=list)
    n_pairs: int = 0
    n_matches: int = 0

    def as_dict(self) -> dict[str, Any]:
        """Plain-Python summary (the CLI's JSON payload)."""
        return {
            "K": np.asarray(self.K).tolist(),
            "residual": self.residual,
            "degenerate": self.degenerate,
            "reason": self.reason,
            "method": self.method,
            "undetermined": list(self.undetermined),
            "std": dict(self.std),
            "conditioning": self.conditioning,
            "K_method": None if self.K_method is None else np.asarray(self.K_method).tolist(),
            "method_residual": self.method_residual,
            "method_undetermined": list(self.method_undetermined),
            "n_pairs": self.n_pairs,
            "n_matches": self.n_matches,
        }


def _as_pair(p: Any) -> ImagePair:
    if isinstance(p, ImagePair):
        return p
    if isinstance(p, dict):
        return ImagePair(p["x1"], p["x2"], p.get("R"), p.get("t"))
    p = tuple(p)
    if len(p) in (2, 4):
        return ImagePair(*p)
    raise InputError("a pair is (x1, x2) or (x1, x2, R, t)")


def _prepare(pair: ImagePair, need_motion: bool, ransac: bool, threshold: float) -> _Prepared:
    x1 = np.asarray(pair.x1, dtype=float)
    x2 = np.asarray(pair.x2, dtype=float)
    if x1.ndim != 2 or x1.shape[1:] != (2,) or x1.shape != x2.shape:
        raise InputError(f"correspondences must be two (N, 2) arrays, got {x1.shape} and {x2.shape}")
    if not (np.all(np.isfinite(x1)) and np.all(np.isfinite(x2))):
        raise InputError("correspondences must be finite")
    if len(x1) < 8:
        raise InputError(f"a pair needs at least 8 correspondences, got {len(x1)}")
    R, t = _motion(pair, need_motion)
    est = estimate_fundamental(x1, x2, ransac=ransac, threshold=threshold)
    inl = est.inliers
    if inl.sum() < 8:
        raise InputError("fewer than 8 inlier correspondences")
    return _Prepared(x1[inl], x2[inl], est.F, R, t, int(inl.sum()))


def _motion(pair: ImagePair, need_motion: bool) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The pair's checked motion ``(R, t)``, or ``(None, None)`` where none is given (and none needed)."""
    if pair.R is None and pair.t is None:
        if need_motion:
            raise InputError("the Pascal method needs the relative motion (R, t) of every pair")
        return None, None
    if pair.R is None or pair.t is None:
        raise InputError("a motion needs both R and t")
    R = np.asarray(pair.R, dtype=float)
    t = np.asarray(pair.t, dtype=float).reshape(-1)
    if R.shape != (3, 3) or t.shape != (3,) or not (np.all(np.isfinite(R)) and np.all(np.isfinite(t))):
        raise InputError("R must be a finite (3, 3) matrix and t a finite 3-vector")
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0:
        raise InputError("R must be a rotation matrix (orthonormal, det +1)")
    if np.linalg.norm(t) == 0:
        raise InputError("t must be non-zero: a pure rotation has no epipolar geometry")
    return R, t


def weak_parameters(jac: np.ndarray, names: Sequence[str], rtol: float = 1e-7) -> tuple[str, ...]:
    """Parameters in the (numerical) null space of a Jacobian (M, P): component > 0.3 in an eigenvector
    of ``J^T J`` whose eigenvalue is below ``rtol`` times the largest.

    Parameters
    ----------
    jac : ndarray of shape (M, P)
        Jacobian of the residuals.
    names : sequence of str
        The ``P`` parameter names.
    rtol : float
        Relative eigenvalue threshold.

    Returns
    -------
    tuple of str
        The names of the undetermined parameters.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib import weak_parameters
    >>> J = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]])  # nothing depends on k13
    >>> weak_parameters(J, ["k11", "k22", "k13"])
    ('k13',)
    """
    H = jac.T @ jac
    ev, V = np.linalg.eigh(H)
    weak = V[:, ev <= rtol * max(ev[-1], 1e-300)]
    if weak.shape[1] == 0:
        return ()
    w = np.sqrt((weak**2).sum(axis=1))
    return tuple(n for n, c in zip(names, w) if c > 0.3)


def _num_jac(fun, x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian of ``fun`` at ``x``."""
    cols = []
    for i in range(len(x)):
        d = np.zeros_like(x)
        d[i] = h
        cols.append((fun(x + d) - fun(x - d)) / (2 * h))
    return np.stack(cols, axis=1)


def _lm_from_starts(fun, starts: list[np.ndarray], n_best: int = 3):
    costs = []
    for p in starts:
        try:
            r = fun(p)
            costs.append(float(r @ r) if np.all(np.isfinite(r)) else np.inf)
        except (np.linalg.LinAlgError, ValueError, ZeroDivisionError):
            costs.append(np.inf)
    order = np.argsort(costs)[:n_best]
    best = None
    for i in order:
        if not np.isfinite(costs[i]):
            continue
        try:
            res = least_squares(fun, starts[i], method="lm", x_scale="jac", max_nfev=400)
        except (np.linalg.LinAlgError, ValueError):
            continue
        if np.all(np.isfinite(res.fun)) and (best is None or res.cost < best.cost):
            best = res
    return best


def calibrate(
    pairs: Sequence[Any],
    method: str = "pascal",
    image_size: tuple[int, int] | None = None,
    *,
    zero_skew: bool = True,
    aspect: float | None = None,
    same_intrinsics: bool = True,
    refine: bool = True,
    ransac: bool = True,
    threshold: float = 1.0,
    max_rel_std: float = 0.1,
    noise_floor: float = 0.5,
    pascal_transfer: bool = False,
) -> Calibration:
    """Self-calibrate ``K`` from image pairs.

    Parameters
    ----------
    pairs : sequence of ImagePair, (x1, x2) or (x1, x2, R, t)
        Correspondences ``x1, x2``, ndarrays of shape (N, 2) (N >= 8; N >= 15 for RANSAC), and for
        ``"pascal"`` the motions ``R`` (3, 3), ``t`` (3,).
    method : {"pascal", "kruppa"}
        Pascal-theorem method (known motion, one pair can suffice) or Kruppa's equations (no motion,
        >= 3 pairs).
    image_size : (W, H)
        Image size in pixels (normalisation and the default principal point ``((W-1)/2, (H-1)/2)``).
    zero_skew : bool
        Fix ``k12 = 0`` (default; Rosenhahn (1999), eq. (4.158)).
    aspect : float or None
        Known ``k22 / k11``.
    same_intrinsics : bool
        One ``K`` for all images (default). Otherwise every pair's first image shares ``K`` and each
        second image has its own ``K'`` (Rosenhahn (1999), Sec. 4.5.1: the first camera is calibrated).
    refine : bool
        Run the maximum-likelihood refinement (default; without it ``K = K_method``).
    ransac : bool
        Reject outliers for ``F`` first (OpenCV USAC-MAGSAC++).
    threshold : float
        RANSAC inlier threshold in pixels.
    max_rel_std : float
        Entries with a standard deviation above ``max_rel_std * k11`` are undetermined.
    noise_floor : float
        Smallest pixel noise assumed in the standard deviations.
    pascal_transfer : bool
        Variant, not the thesis' method (only with ``same_intrinsics``): add to the Pascal equations of
        the two epipoles those of the tangents carried through ``F`` into the other image
        (:func:`invpose.camera.selfcalib.pascal.transfer_residuals`, Kruppa's condition in Pascal form). The
        published method uses the epipoles only (``docs/selfcalib.md``).

    Returns
    -------
    Calibration
        ``K`` (3, 3), the Sampson residual, the degeneracy flag and reason, and the method's own estimate.

    Raises
    ------
    InputError
        Unknown method, missing motions, too few pairs or correspondences, malformed arrays.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Secs. 4.3-4.5 (Kruppa's equations,
       the Pascal-theorem method).
    .. [2] R. I. Hartley, "Kruppa's equations derived from the fundamental matrix", IEEE Trans. PAMI 19(2), 133-135,
       1997.
    .. [3] S. Bougnoux, "From projective to Euclidean space under any practical situation, a criticism of
       self-calibration", ICCV 1998.
    .. [4] P. D. Sampson, "Fitting conic sections to 'very scattered' data: an iterative refinement of the Bookstein
       algorithm", Computer Graphics and Image Processing 18(1), 97-108, 1982.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> from invpose.camera.selfcalib import calibrate
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [0.3, 0.2, 1.0])  # known motion, X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 60, noise=0.2, rng=np.random.default_rng(0))
    >>> cal = calibrate([pair], "pascal", (512, 512), ransac=False)
    >>> cal.degenerate, bool(np.abs(cal.K - K).max() < 5.0)  # pixels
    (False, True)
    """
    pb = _problem(pairs, method, image_size, zero_skew=zero_skew, aspect=aspect, ransac=ransac, threshold=threshold)
    if method == "pascal":
        fun, starts = pascal_equations(pb, same_intrinsics, pascal_transfer)
    else:
        fun, starts = kruppa_equations(pb)
    fit = _method_fit(pb, fun, starts)
    if not refine:
        und = tuple(fit.undetermined)
        return Calibration(K=fit.K, residual=float("nan"), degenerate=bool(und), reason=_reason(und, method),
                           undetermined=und, K2=[fit.K] * len(pb.prep), **_method_fields(pb, fit))
    best = _ml_fit(pb, fit, same_intrinsics=same_intrinsics, noise_floor=noise_floor, max_rel_std=max_rel_std)
    return _report(pb, fit, best, noise_floor)


def _problem(pairs, method, image_size, *, zero_skew, aspect, ransac, threshold) -> _Problem:
    """Step 1: check the arguments, estimate ``F`` per pair (RANSAC), build the ``K`` model."""
    if method not in METHODS:
        raise InputError(f"method must be one of {METHODS}, got {method!r}")
    if image_size is None or len(image_size) != 2 or min(image_size) <= 0:
        raise InputError("image_size must be (W, H) with positive entries")
    pairs = [_as_pair(p) for p in pairs]
    if not pairs:
        raise InputError("no image pairs given")
    if method == "kruppa" and len(pairs) < 3:
        raise InputError(f"Kruppa's equations need at least 3 pairs (displacements), got {len(pairs)}")
    if aspect is not None and not (np.isfinite(aspect) and aspect > 0):
        raise InputError("aspect must be positive")
    prep = [_prepare(p, method == "pascal", ransac, threshold) for p in pairs]
    model = KModel(image_size, zero_skew=zero_skew, aspect=aspect)
    N = np.array([[1 / model.s, 0, -model.c[0] / model.s], [0, 1 / model.s, -model.c[1] / model.s], [0, 0, 1.0]])
    return _Problem(prep, model, N, method)


@dataclass(frozen=True)
class _MethodFit:
    K: np.ndarray  # the method's own estimate (K_method)
    residual: float  # RMS of its residuals (dimensionless)
    undetermined: tuple  # entries in the null space of its Jacobian


def _method_fit(pb: _Problem, fun, starts: list[np.ndarray]) -> _MethodFit:
    """Step 2, solved: Levenberg-Marquardt from the best starts; undetermined entries are put back to
    the neutral start's value and checked again there."""
    model = pb.model
    res = _lm_from_starts(fun, starts)
    if res is None:
        return _MethodFit(_best_default(pb.prep, model, pb.known_motion), float("nan"), model.names)
    m_und = weak_parameters(res.jac, model.names)
    x = res.x
    if m_und:  # undetermined entries drift anywhere: a neutral value, and re-check there
        x0 = model.from_K(_best_default(pb.prep, model, pb.known_motion))
        x = np.array([x0[i] if n in m_und else x[i] for i, n in enumerate(model.names)])
        m_und = weak_parameters(_num_jac(fun, x), model.names)
    K = model.to_K(x)
    return _MethodFit(K, float(np.sqrt(np.mean(res.fun**2))), m_und if _plausible(K, model) else tuple(model.names))


def _ml_fit(pb: _Problem, fit: _MethodFit, *, same_intrinsics: bool, noise_floor: float, max_rel_std: float):
    """Step 3: maximum-likelihood refinement from the method's ``K`` (when plausible) and from the best
    default ``K`` (a second start against a wrong minimum); the plausible result of lower RMS, or None."""
    model = pb.model
    cands = [fit.K] if _plausible(fit.K, model) else []
    cands.append(_best_default(pb.prep, model, pb.known_motion))
    best = None
    for K0 in cands:
        try:
            r = ml_refine(pb.prep, K0, model, same_intrinsics=same_intrinsics, known_motion=pb.known_motion,
                          noise_floor=noise_floor, max_rel_std=max_rel_std)
        except (np.linalg.LinAlgError, ValueError):
            continue
        if _plausible(r.K, model) and (best is None or r.rms < best.rms):
            best = r
    return best


def _method_fields(pb: _Problem, fit: _MethodFit) -> dict[str, Any]:
    return dict(method=pb.method, K_method=fit.K, method_residual=fit.residual,
                method_undetermined=tuple(fit.undetermined), n_pairs=len(pb.prep),
                n_matches=sum(pr.n_matches for pr in pb.prep))


def _report(pb: _Problem, fit: _MethodFit, best, noise_floor: float) -> Calibration:
    """Step 4: the :class:`Calibration`, degenerate where the ML Hessian leaves entries undetermined or
    the Sampson RMS is far above that of the free fundamental-matrix fit (a wrong minimum, or poses
    that do not fit the matches)."""
    if best is None:
        und = pb.model.names
        return Calibration(K=fit.K, residual=float("nan"), degenerate=True, reason=_reason(und, pb.method),
                           undetermined=und, **_method_fields(pb, fit))
    und = best.undetermined
    reason = _reason(und, pb.method)
    f_rms = float(np.sqrt(np.mean(np.concatenate(
        [sampson_residuals(pr.F, pr.x1, pr.x2) ** 2 for pr in pb.prep]))))
    if best.rms > 3.0 * max(f_rms, noise_floor):
        und = und or tuple(pb.model.names)
        reason = (f"residual {best.rms:.3g} px is far above the fundamental-matrix fit ({f_rms:.3g} px): "
                  "no consistent K (wrong motions, outliers, or no convergence)")
    return Calibration(K=best.K, residual=best.rms, degenerate=bool(und), reason=reason, undetermined=und,
                       std=best.std, conditioning=best.conditioning, K2=best.K2, **_method_fields(pb, fit))


def _best_default(prep, model: KModel, known: bool) -> np.ndarray:
    """The focal length (principal point at the centre) with the smallest ML cost, for a start."""
    best, bestK = np.inf, model.default_K()
    if not known:
        return bestK
    for f in np.geomspace(0.3, 5.0, 9) * model.s:
        K = model.default_K(f)
        Ki = np.linalg.inv(K)
        c = sum(float(np.sum(sampson_residuals(Ki.T @ skew(pr.t) @ pr.R @ Ki, pr.x1, pr.x2) ** 2)) for pr in prep)
        if c < best:
            best, bestK = c, K
    return bestK


def _plausible(K: np.ndarray, model: KModel) -> bool:
    """Positive focal lengths within [0.05, 50] image sizes, principal point within 3 image sizes."""
    f = np.array([K[0, 0], K[1, 1]])
    c = np.array([K[0, 2] - model.c[0], K[1, 2] - model.c[1]])
    return bool(np.all(np.isfinite(K)) and np.all(f > 0.05 * model.s) and np.all(f < 50 * model.s)
                and np.all(np.abs(c) < 3 * model.s))


def _reason(und: Sequence[str], method: str) -> str:
    if not und:
        return ""
    return (
        f"the motion(s) do not determine {', '.join(und)} (near-singular maximum-likelihood Hessian: "
        f"critical motion or too few/too noisy correspondences for the {method} method)"
    )
