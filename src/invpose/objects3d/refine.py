"""Least-squares refinement of a rotoreflection over spherical moments, scale-free and robust.

Given the spherical moments of two centred objects ``a`` and ``b`` and a starting ``R0`` with
``b ~ R0 . a``, minimize ``sum_(n,l) w_nl || C_l (D_l(R) Fa_nl - Fb_nl) ||^2`` over
``R = R0 expm([w]_x)`` (the determinant is kept), where ``D_l(R)`` is the action of
Canterakis (1995), eq. (23) (:func:`invpose.moments.spherical.action_matrix`) and ``C_l`` the
diagonal of ``c_l^m`` (eq. (8)), in which the action is unitary (so the residual is rotation invariant).

Scale-free: each object's order-``n`` moments are divided by *its own* ``m0 r^n`` (mass and rms
radius), so an intensity scale between two scans (mass x1000) or a slightly different size changes
nothing (before, both were divided by the first object's scale and the fit was biased by the mass
ratio). Robust: each subspace ``(n, l)`` is weighted by how consistent its rotation-invariant norm
``|F_nl|`` is between the two objects (:func:`_consistency_weights`): a subspace whose norms differ by
a fraction ``d`` can at best be fitted to within ``d``, and a cropped field of view or noise that
moves one subspace must not pull the rotation degrees away from what the others agree on. ``l = 0``
subspaces are invariant and left out.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import cache

import numpy as np

from ..moments.spherical import decompose_rotoreflection, invariant_norm, norm_weights
from .. import _kernels
from ..moments import wigner
from ..moments.wigner import generators
from ..rotations import compose_cayley_klein, matrix_from_cayley_klein

Moments = dict[tuple[int, int], np.ndarray]
#: A rotoreflection ``diag(1, 1, eps) P(a, b)`` as ``(a, b, eps)`` (Cayley-Klein parameters of ``P``).
Start = tuple[complex, complex, int]
#: Norm mismatch (relative) at which a subspace's weight has fallen to a half.
CONSISTENCY_SCALE = 0.05
#: Levenberg-Marquardt: at most this many accepted steps; stop below this step (radians) or when
#: the damping that still fails to lower the cost exceeds LAMBDA_MAX.
MAX_ITER = 50
STEP_TOL = 1e-13
LAMBDA_MAX = 1e8
#: A step this small (radians) that does not lower the cost is at the rounding floor: converged.
ROUNDING_STEP = 1e-9
#: Index pairs (i <= j) of the second derivatives, and the map of a 6-vector onto a symmetric 3x3.
_PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))
_SYM = np.array([[0, 1, 2], [1, 3, 4], [2, 4, 5]])
_TRIU = np.triu_indices(3)  # the pairs _PAIRS of a symmetric 3x3, in order
_NO_SUMS = np.empty(0)  # the compiled residual call without the normal-equation sums


@dataclass(frozen=True)
class Refinement:
    """Refined ``rotation`` (3, 3), the relative residual before and after, the step in degrees, and
    the rotation's standard uncertainty from the linearized residual (degrees, before calibration).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> pts, _ = sample_points(n=300)
    >>> res = invpose.align(pts, pts @ np.diag([1.0, -1.0, -1.0]).T, refine="moments")  # 180 deg about x
    >>> res.refine["method"], res.refine["moved_deg"] < 1e-6
    ('moments', True)
    """

    rotation: np.ndarray
    residual_before: float
    residual_after: float
    step_deg: float
    sigma_deg: float = float("nan")


def _consistency_weights(Fa: Moments, Fb: Moments, keys: list[tuple[int, int]],
                        scale: float = CONSISTENCY_SCALE) -> dict[tuple[int, int], float]:
    """Weight per subspace from the relative mismatch ``d`` of its invariant norms: ``1 / (1 + (d/s)^2)``.

    ``d = ||Fa| - |Fb|| / ((|Fa| + |Fb|) / 2)`` for the scale-normalized moments; 1 for congruent copies.
    """
    out = {}
    for k in keys:
        na, nb = invariant_norm(Fa[k]), invariant_norm(Fb[k])
        d = abs(na - nb) / max(0.5 * (na + nb), 1e-300)
        out[k] = 1.0 / (1.0 + (d / scale) ** 2)
    return out


class MomentMismatch:
    """The weighted, stacked difference ``C (D(R) F_a - F_b)`` over the spherical moments of ``orders``.

    Parameters
    ----------
    Fa, Fb : dict (n, l) -> complex ndarray (2l+1,)
        Spherical moments of the centred objects (:func:`~invpose.moments.spherical.spherical_moment_set`).
    scale_a, scale_b : dict n -> float
        ``m0 r^n`` per order of each object: each object's moments are divided by its own.
    orders : tuple of int
    robust : bool
        Weight subspaces by :func:`_consistency_weights` (else all weigh 1).

    Notes
    -----
    The subspaces of one degree ``l`` are stacked as columns (``A_l``, ``B_l``, each (2l+1, n_l)), so
    one unitary block (:func:`invpose.moments.wigner.unitary_block`, all degrees stacked in one
    evaluation: :func:`~invpose.moments.wigner.stacked_blocks`) acts on all of them at once, and
    the Jacobian with respect to ``R expm([w]_x)`` at ``w = 0`` is ``U_l(R) J_k A_l`` with the
    constant products ``J_k A_l`` of the generators (:func:`invpose.moments.wigner.generators`).

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995, eq. (23).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.objects3d import MomentMismatch, object_moments
    >>> pts, w = sample_points(n=300)
    >>> ma = object_moments(pts, 3, weights=w)
    >>> mm = MomentMismatch(ma.spherical, ma.spherical, {n: ma.scale(n) for n in range(4)})
    >>> float(np.abs(mm.vector(np.eye(3))).max()) < 1e-12, mm.jacobian(np.eye(3)).shape[1]
    (True, 3)
    """

    def __init__(self, Fa: Moments, Fb: Moments, scale_a: dict[int, float], scale_b: dict[int, float] | None = None,
                 orders: tuple[int, ...] = (2, 3), robust: bool = True) -> None:
        scale_b = scale_a if scale_b is None else scale_b
        self.keys = [k for k in Fa if k[0] in orders and k[1] > 0 and k in Fb]
        wa = {k: Fa[k] / scale_a[k[0]] for k in self.keys}
        wb = {k: Fb[k] / scale_b[k[0]] for k in self.keys}
        self.weights = _consistency_weights(wa, wb, self.keys) if robust else {k: 1.0 for k in self.keys}
        # unitary coordinates (c_l^m) times the subspace's weight (on the residual: sqrt)
        self.wa = {k: wa[k] * norm_weights(k[1]) * np.sqrt(self.weights[k]) for k in self.keys}
        self.wb = {k: wb[k] * norm_weights(k[1]) * np.sqrt(self.weights[k]) for k in self.keys}
        self.norm = float(np.linalg.norm(np.concatenate([np.abs(self.wb[k]) for k in self.keys]))) or 1.0
        self._stack(sorted({k[1] for k in self.keys}))

    def _stack(self, ls: list[int]) -> None:
        """The constant parts of :meth:`_parts`: per degree ``l`` the subspaces as columns ``A_l``
        (2l+1, n_l) with their derivative products ``G A_l`` (:func:`_derivative_generators`), placed
        block-diagonally under the stacked unitary blocks (:func:`~invpose.moments.wigner.stacked_blocks`,
        rows ``m = l..0``: ``c * hat F^-m = (-1)^m conj(c * hat F^m)``, eq. 7, so they carry all the
        information), and the flat indices of the residual (real parts, then imaginary parts of
        ``m > 0``, per degree) and of its 9 derivatives in the product's real view."""
        self._ls = tuple(ls)
        ns = tuple(sum(1 for k in self.keys if k[1] == l) for l in ls)
        offsets = wigner.block_offsets(self._ls, top=True)
        self._ridx, self._aidx, self._jidx = _layout(self._ls, ns)
        ks, a0s = list(itertools.accumulate((10 * n for n in ns), initial=0)), list(itertools.accumulate(ns, initial=0))
        self._rows = offsets[-1][0]
        self._AJ = np.zeros((offsets[-1][1], ks[-1]), dtype=complex)
        self._A = np.zeros((offsets[-1][1], a0s[-1]), dtype=complex)
        B_stack = np.zeros((offsets[-1][0], a0s[-1]), dtype=complex)
        for l, n, (r0, c0), k0, a0 in zip(ls, ns, offsets, ks, a0s):
            here = [k for k in self.keys if k[1] == l]
            A = np.array([self.wa[k] for k in here]).T
            d = 2 * l + 1
            # columns [A, G_1 A, ..., G_9 A] (column g n + j) in one product with the stacked (I, G)
            self._AJ[c0 : c0 + d, k0 : k0 + 10 * n] = (_with_identity(l) @ A).reshape(10, d, n).transpose(1, 0, 2) \
                .reshape(d, 10 * n)
            self._A[c0 : c0 + d, a0 : a0 + n] = A
            B_stack[r0 : r0 + l + 1, a0 : a0 + n] = np.array([self.wb[k][: l + 1] for k in here]).T
        self._target = B_stack.view(float).ravel()[self._aidx]
        m = len(self._target)
        # for the compiled path: residual and derivatives read in one pass (derivatives have no target)
        self._sel = np.concatenate([self._ridx, self._jidx.ravel()])
        self._sel_res = np.array(self._aidx)  # writable, as _sel: one compiled signature
        self._sel_target = np.concatenate([self._target, np.zeros(9 * m)])
        self._table = wigner.stacked_table(self._ls, top=True, unitary=True)

    def _parts(self, a: complex, b: complex, eps: int, jacobian: bool,
               red: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | None]:
        """Residual (m,) and, with ``jacobian``, its first (m, 3) and second (m, 6; pairs :data:`_PAIRS`)
        derivatives w.r.t. ``R expm([w]_x)`` at ``w = 0``, stacked as (m, 9). ``red`` (16,), with
        ``jacobian``: receives the sums of :meth:`_normal`."""
        kernel = _kernels.kernel("wigner", "acted_parts", 0.0)
        if kernel is not None:
            m = len(self._target)
            z = wigner.action_substitution(a, b, eps)
            n = len(self._sel) if jacobian else m
            out = np.empty(n)
            M = self._AJ if jacobian else self._A
            sel = self._sel if jacobian else self._sel_res
            kernel(*self._table, z, self._rows, M, sel, self._sel_target, 1.0 / self.norm, out,
                   _NO_SUMS if red is None else red)
            return out[:m], (out[m:].reshape(m, 9) if jacobian else None)
        U = wigner.stacked_blocks(self._ls, a, b, eps, top=True, unitary=True)
        if not jacobian:
            v = (U @ self._A).view(float).ravel()
            return (v[self._aidx] - self._target) / self.norm, None
        v = (U @ self._AJ).view(float).ravel()
        r, D = (v[self._ridx] - self._target) / self.norm, v[self._jidx] / self.norm
        if red is not None:
            J = D[:, :3]
            red[:] = [r @ r, *(r @ D), *(J.T @ J)[_TRIU]]
        return r, D

    def _normal(self, a: complex, b: complex, eps: int) -> tuple[np.ndarray, list[float]]:
        """The derivatives ``D`` (m, 9) of :meth:`_parts` and, as Python floats, the pieces of the normal
        equations: ``[r.r, r @ D (9), J^T J (6, pairs _PAIRS)]`` with ``J = D[:, :3]``."""
        red = np.empty(16)
        D = self._parts(a, b, eps, True, red)[1]
        return D, red.tolist()  # type: ignore[return-value]

    def vector(self, R: np.ndarray) -> np.ndarray:
        """Residual vector (real), relative to the size of b's weighted moments."""
        return self._parts(*decompose_rotoreflection(R), jacobian=False)[0]

    def jacobian(self, R: np.ndarray) -> np.ndarray:
        """Derivative (m, 3) of :meth:`vector` at ``R expm([w]_x)`` with respect to ``w`` at ``w = 0``."""
        return self._parts(*decompose_rotoreflection(R), jacobian=True)[1][:, :3]  # type: ignore[index]

    @staticmethod
    def starts(Rs: list[np.ndarray]) -> list[Start]:
        """``(a, b, eps)`` with ``R = diag(1, 1, eps) P(a, b)`` of several rotoreflections (3, 3)
        (:func:`~invpose.moments.spherical.decompose_rotoreflection` of each)."""
        return [decompose_rotoreflection(R) for R in Rs]

    def residual_at(self, start: Start) -> float:
        """:meth:`residual` of the rotoreflection ``(a, b, eps)`` (:meth:`starts`)."""
        return float(np.linalg.norm(self._parts(*start, False)[0]))

    def residuals_at(self, starts: list[Start]) -> list[float]:
        """:meth:`residual_at` of several rotoreflections ``(a, b, eps)`` in one batched evaluation."""
        if not starts:
            return []
        a, b, eps = (np.array(x) for x in zip(*starts))
        U = wigner.stacked_blocks(self._ls, a, b, eps, top=True, unitary=True)
        v = (U @ self._A).view(float).reshape(len(starts), -1)
        return [float(x) for x in np.linalg.norm(v[:, self._aidx] - self._target, axis=1) / self.norm]

    def residuals(self, Rs: list[np.ndarray]) -> list[float]:
        """:meth:`residual` of several rotoreflections (one decomposition and one evaluation for all)."""
        return self.residuals_at(self.starts(Rs))

    def residual(self, R: np.ndarray) -> float:
        """Relative residual ``|C (D(R) F_a - F_b)| / |C F_b|`` (0 for an exact alignment)."""
        return float(np.linalg.norm(self.vector(R)))

    def refine(self, R0: np.ndarray, start: Start | None = None) -> Refinement:
        """Levenberg-Marquardt over ``R = R0 expm([w]_x)`` (determinant kept) with the analytic
        Jacobian (:meth:`jacobian`), steps composed on the right; never worse than ``R0``.
        ``start``: ``R0``'s ``(a, b, eps)`` where :meth:`starts` has it already."""
        a0, b0, eps = decompose_rotoreflection(R0) if start is None else start
        aq, bq = 1.0 + 0j, 0j  # Cayley-Klein parameters of R0^T R
        D, red = self._normal(a0, b0, eps)
        cost0 = cost = red[0]
        lam = 0.0  # Marquardt's damping relative to diag(J^T J), used where a Newton step fails
        for _ in range(MAX_ITER):
            jtj = red[10:]  # J^T J, pairs _PAIRS
            if not all(map(math.isfinite, jtj)):
                break
            g = [-x for x in red[1:4]]
            H = [x + y for x, y in zip(jtj, red[4:10])]  # the full Hessian of cost / 2
            newton = lam == 0.0 and _positive_definite(H)
            while True:
                damped = [x * (1.0 + lam) if k in (0, 3, 5) else x for k, x in enumerate(jtj)]
                step = _solve3(H if newton else damped, g)
                size = math.sqrt(sum(x * x for x in step))
                if size < STEP_TOL:
                    break
                ta, tb = compose_cayley_klein(aq, bq, *_cayley_klein_of_rotvec(step, size))
                D_new, red_new = self._normal(*compose_cayley_klein(a0, b0, ta, tb), eps)
                cost_new = red_new[0]
                if cost_new < cost or lam > LAMBDA_MAX or size < ROUNDING_STEP:
                    break
                newton, lam = False, max(1e-6, 10.0 * lam)
            if size < STEP_TOL or not cost_new < cost:
                break
            aq, bq, D, red, cost = ta, tb, D_new, red_new, cost_new
            lam = 0.1 * lam if lam > 1e-5 else 0.0
        J = D[:, :3]
        nq = np.hypot(abs(aq), abs(bq))
        aq, bq = aq / nq, bq / nq
        R = R0 @ matrix_from_cayley_klein(aq, bq) if cost < cost0 else R0
        turned = float(np.degrees(2.0 * np.arctan2(np.hypot(aq.imag, abs(bq)), abs(aq.real))))
        step_deg = turned if cost < cost0 else 0.0
        r1 = float(np.sqrt(min(cost, cost0)))
        return Refinement(R, float(np.sqrt(cost0)), r1, step_deg, _sigma_deg(J, r1))


@cache
def _layout(ls: tuple[int, ...], ns: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Flat indices into the real views of the products of :meth:`MomentMismatch._parts` for degrees
    ``ls`` with ``ns`` subspaces each: the residual entries in ``U @ AJ`` (m,) and in ``U @ A`` (m,)
    (real parts of rows ``m = l..0``, then imaginary parts of ``m > 0``, degree after degree), and
    their 9 derivatives in ``U @ AJ`` (m, 9); computed once per layout."""
    offsets = wigner.block_offsets(ls, top=True)
    kcols, acols = 10 * sum(ns), sum(ns)
    ridx, aidx, jidx = [], [], []
    k0 = a0 = 0
    for l, n, (r0, _) in zip(ls, ns, offsets):
        for part, m_rows in ((0, range(l + 1)), (1, range(l))):
            for r in m_rows:
                for j in range(n):
                    ridx.append(2 * ((r0 + r) * kcols + k0 + j) + part)
                    aidx.append(2 * ((r0 + r) * acols + a0 + j) + part)
                    jidx.append([2 * ((r0 + r) * kcols + k0 + n * (1 + g) + j) + part for g in range(9)])
        k0, a0 = k0 + 10 * n, a0 + n
    out = (np.array(ridx), np.array(aidx), np.array(jidx).reshape(-1, 9))
    for x in out:
        x.setflags(write=False)
    return out


@cache
def _derivative_generators(l: int) -> np.ndarray:
    """The first and second derivatives of ``U(expm([w]_x))`` at ``w = 0`` in the unitary coordinates:
    the generators ``J_x, J_y, J_z`` (:func:`~invpose.moments.wigner.generators`), then, since
    ``U(expm(w)) = expm(sum_k w_k J_k)``, ``S_ij = (J_i J_j + J_j J_i) / 2`` for the pairs
    :data:`_PAIRS`. Complex, shape (9, 2l+1, 2l+1), read-only; computed once per degree ``l``."""
    J = generators(l)
    G = np.concatenate([J, np.array([0.5 * (J[i] @ J[j] + J[j] @ J[i]) for i, j in _PAIRS])])
    G.setflags(write=False)
    return G


#: Cramer's rule in :func:`_solve3` below this ``|det H| / |H|^3`` hands over to least squares.
SINGULAR_DET = 1e-12


@cache
def _with_identity(l: int) -> np.ndarray:
    """The identity and :func:`_derivative_generators` ``(l)`` stacked as one (10 (2l+1), 2l+1) matrix."""
    d = 2 * l + 1
    G = np.concatenate([np.eye(d, dtype=complex)[None], _derivative_generators(l)]).reshape(10 * d, d)
    G.setflags(write=False)
    return G


def _solve3(H: list[float], g: list[float]) -> list[float]:
    """``H x = g`` for the symmetric 3x3 normal equations, ``H`` given by its pairs :data:`_PAIRS`, by
    Cramer's rule (Python floats: no LAPACK call per iteration); least squares where ``H`` is
    singular or nearly so."""
    a, b, c, e, f, r = H
    u, v, w = g
    c0, c1, c2 = e * r - f * f, f * c - b * r, b * f - e * c  # cofactors of the first row
    det = a * c0 + b * c1 + c * c2
    if not abs(det) > SINGULAR_DET * max(map(abs, H)) ** 3:
        return np.linalg.lstsq(np.array(H)[_SYM], np.array(g), rcond=None)[0].tolist()
    x = (u * c0 + b * (f * w - v * r) + c * (v * f - e * w)) / det
    y = (a * (v * r - f * w) + u * c1 + c * (b * w - v * c)) / det
    z = (a * (e * w - v * f) + b * (v * c - b * w) + u * c2) / det
    return [x, y, z]


def _positive_definite(H: list[float]) -> bool:
    """Sylvester's criterion for the symmetric 3x3 ``H`` given by its pairs :data:`_PAIRS`: all leading
    principal minors positive."""
    a, b, c, d, e, f = H
    m2 = a * d - b * b
    return a > 0 and m2 > 0 and (m2 * f - a * e * e + 2 * b * c * e - d * c * c) > 0


def _cayley_klein_of_rotvec(w: list[float], t: float) -> tuple[complex, complex]:
    """``(a, b) = (q_w + j q_z, q_x + j q_y)`` of ``expm([w]_x)``, ``t = |w|``,
    ``q = (cos(t/2), sin(t/2) w/t)``."""
    s = 0.5 if t < 1e-8 else math.sin(0.5 * t) / t  # sin(t/2)/t -> 1/2
    x, y, z = w
    return complex(math.cos(0.5 * t), s * z), complex(s * x, s * y)


def _sigma_deg(jac: np.ndarray, r: float) -> float:
    """Standard uncertainty (degrees) of the rotation from the linearized residual ``jac`` (m, 3):
    ``sigma^2 = |r|^2 / (m - 3)`` per component, covariance ``sigma^2 (J^T J)^-1``, largest axis."""
    m = jac.shape[0]
    if m <= 3:
        return float("nan")
    ev = np.linalg.eigvalsh(jac.T @ jac)
    if not ev[0] > 0:
        return float("inf")
    s2 = r * r / (m - 3)
    return float(np.degrees(np.sqrt(s2 / ev[0])))
