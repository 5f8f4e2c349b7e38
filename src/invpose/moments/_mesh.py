"""Exact monomial moments of triangle meshes (solid and surface density) and of point sets.

Private helper of :mod:`invpose.moments.geometric`; everything here works in *local* coordinates
(vertices or points relative to a reference point chosen for conditioning) and returns moments about
that point; :func:`invpose.moments.geometric.translate_moments` shifts them exactly.

The simplex formula used for both mesh modes: for a d-simplex T with vertices v_0 .. v_d,

    int_T x^a dx = a! d! vol(T) / (|a| + d)!  *  sum_{k_0 + ... + k_d = a}  prod_j (|k_j|! / k_j!) v_j^{k_j}

(the multi-index sum runs over all ways of splitting the multi-index a into d + 1 multi-indices). It is
the coefficient of xi^a in  int_T (xi . x)^n / n! dx = d! vol(T) / (n + d)! h_n(xi . v_0, ..., xi . v_d)
(h_n the complete homogeneous symmetric polynomial), i.e. the moments of the standard simplex
int u^b du = b! / (|b| + d)! pushed through the simplex's affine map. The inner sum is the coefficient of
xi^a in prod_j 1 / (1 - xi . v_j), computed vertex by vertex with the recurrence
G_j = G_{j-1} + (xi . v_j) G_j, in place and degree by degree, vectorized over faces.
The four source texts do not contain this formula (Canterakis (1995), Sec. 3.1, only defines moments as
inner products with polynomials); it is verified numerically in tests/moments/test_geometric.py.
"""

from __future__ import annotations

from functools import cache
from math import factorial

import numpy as np

from .. import _kernels
from .._accel import column_mean
from ._volume import _row_parts, _run_parts

#: faces per chunk: the recurrence array (number of monomials x chunk) should stay in cache
_FACE_CHUNK = 8192


#: What the face kernel saves over the numpy path, seconds per face and monomial (order 20, 1771
#: monomials, 35k faces: 2 s of CPU in numpy, 0.7 s compiled).
MESH_SAVING_S = 2e-8


@cache
def monomials(order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All exponents (p, q, r) with p + q + r <= order, sorted by degree.

    Returns
    -------
    exps : ndarray of shape (L, 3), int
        The exponents; degree-n ones occupy ``exps[starts[n]:starts[n + 1]]``.
    starts : ndarray of shape (order + 2,), int
        Start of each degree in ``exps``.
    parents : ndarray of shape (3, L), int
        ``parents[i, l]`` is the row of ``exps[l] - e_i``, or ``L`` (a row of zeros) where
        ``exps[l, i] == 0``.
    """
    exps = [
        (p, q, n - p - q) for n in range(order + 1) for p in range(n, -1, -1) for q in range(n - p, -1, -1)
    ]
    arr = np.array(exps, dtype=np.int64).reshape(-1, 3)
    pos = {e: i for i, e in enumerate(exps)}
    L = len(exps)
    parents = np.full((3, L), L, dtype=np.int64)
    for l, e in enumerate(exps):
        for i in range(3):
            if e[i] > 0:
                f = list(e)
                f[i] -= 1
                parents[i, l] = pos[tuple(f)]
    starts = np.zeros(order + 2, dtype=np.int64)
    for n in range(order + 1):
        starts[n + 1] = starts[n] + (n + 1) * (n + 2) // 2
    for a in (arr, starts, parents):
        a.setflags(write=False)
    return arr, starts, parents


def to_tensor(flat: np.ndarray, order: int) -> np.ndarray:
    """Scatter moments listed as in :func:`monomials` into an (order + 1)^3 tensor (zeros elsewhere)."""
    exps, _, _ = monomials(order)
    out = np.zeros((order + 1,) * 3)
    out[exps[:, 0], exps[:, 1], exps[:, 2]] = flat
    return out


@cache
def _simplex_factors(order: int, d: int) -> np.ndarray:
    """a! / (|a| + d)! for every exponent of :func:`monomials` (order)."""
    exps, _, _ = monomials(order)
    f = [
        factorial(p) * factorial(q) * factorial(r) / factorial(p + q + r + d) for p, q, r in exps.tolist()
    ]
    return np.array(f)


@cache
def _update_plan(order: int) -> tuple[tuple[int, int, int, int, int], ...]:
    """Contiguous row ranges for ``G[alpha] += v_i G[alpha - e_i]``, degree by degree.

    With the order of :func:`monomials` (p descending, then q descending), in degree n the rows with
    p >= 1 are e_x + (all of degree n - 1) in order; and for each p < n, the degree-(n-1) block of
    that p feeds the first n - p rows of the degree-n block (via e_y) and the last n - p rows (via
    e_z). Returns tuples (axis, dst, src, length, n) of absolute row starts, in the order to apply.
    """
    _, starts, _ = monomials(order)
    plan = []
    for n in range(1, order + 1):
        plan.append((0, int(starts[n]), int(starts[n - 1]), n * (n + 1) // 2, n))
        for p in range(n):
            dst = int(starts[n]) + (n - p) * (n - p + 1) // 2
            src = int(starts[n - 1]) + (n - 1 - p) * (n - p) // 2
            plan.append((1, dst, src, n - p, n))
            plan.append((2, dst + 1, src, n - p, n))
    return tuple(plan)


def mesh_moment_sums(vertices: np.ndarray, faces: np.ndarray, mode: str, order: int) -> np.ndarray:
    """Sum over the mesh's simplices of ``int_T x^a`` (the formula of the module notes).

    Parameters
    ----------
    vertices : ndarray of shape (V, 3)
        Local coordinates (the apex of the solid tetrahedra is the origin).
    faces : ndarray of shape (F, 3), int
    mode : {"solid", "surface"}
        Solid: tetrahedra (0, v_0, v_1, v_2), weight ``det[v_0, v_1, v_2]`` (= 3! vol, signed), d = 3.
        Surface: triangles, weight twice the area, d = 2.
    order : int

    Returns
    -------
    ndarray of shape (L,)
        Moments in the order of :func:`monomials` (order).
    """
    _, starts, _ = monomials(order)
    L = int(starts[-1])
    plan = _update_plan(order)
    vt = np.ascontiguousarray(vertices.T)
    kernel = _kernels.kernel("mesh", "face_sums", MESH_SAVING_S * len(faces) * L)
    if kernel is not None:
        total = _kernel_sums(kernel, vt, np.ascontiguousarray(faces, dtype=np.int64), mode == "solid", plan, L)
        return total * _simplex_factors(order, 3 if mode == "solid" else 2)
    total = np.zeros(L)
    for c0 in range(0, len(faces), _FACE_CHUNK):
        f = faces[c0 : c0 + _FACE_CHUNK]
        c = [[vt[i].take(f[:, j]) for i in range(3)] for j in range(3)]  # c[corner][axis], (n_f,)
        if mode == "solid":
            (ax, ay, az), (bx, by, bz), (cx, cy, cz) = c
            w = ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)
        else:
            e1 = [c[1][i] - c[0][i] for i in range(3)]
            e2 = [c[2][i] - c[0][i] for i in range(3)]
            w = np.sqrt(
                (e1[1] * e2[2] - e1[2] * e2[1]) ** 2
                + (e1[2] * e2[0] - e1[0] * e2[2]) ** 2
                + (e1[0] * e2[1] - e1[1] * e2[0]) ** 2
            )
        G = np.zeros((L, len(f)))
        G[0] = 1.0
        buf = np.empty((max(1, order * (order + 1) // 2), len(f)))
        for corner in c:
            for axis, dst, src, k, _ in plan:
                b = buf[:k]
                np.multiply(G[src : src + k], corner[axis], out=b)
                G[dst : dst + k] += b
        total += G @ w
    return total * _simplex_factors(order, 3 if mode == "solid" else 2)


def _kernel_sums(kernel, vt: np.ndarray, faces: np.ndarray, solid: bool, plan: tuple, L: int) -> np.ndarray:
    """The face sums by the numba kernel (:mod:`._mesh_numba`), runs of faces on the thread pool."""
    rows = np.array([p[:4] for p in plan], dtype=np.int64).reshape(-1, 4)
    parts = _row_parts(len(faces), len(faces) * L * 4)  # threaded when the work is a few million updates

    def run(f0: int, f1: int) -> np.ndarray:
        total = np.zeros(L)
        kernel(vt, faces, solid, rows, total, f0, f1)
        return total

    return np.sum(_run_parts(run, parts), axis=0)


def mesh_local_moments(
    vertices: np.ndarray, faces: np.ndarray, mode: str, order: int
) -> tuple[np.ndarray, np.ndarray]:
    """Exact moments of a mesh about its vertex mean.

    Parameters
    ----------
    vertices : ndarray of shape (V, 3)
    faces : ndarray of shape (F, 3), int
    mode : {"solid", "surface"}
        ``"solid"``: unit density inside (signed tetrahedra from the vertex mean; a mesh whose
        signed volume is negative, i.e. wound inside out, is taken with the opposite orientation).
        ``"surface"``: unit area density on the triangles.
    order : int

    Returns
    -------
    moments : ndarray of shape (order + 1,) * 3
        Moments about ``origin``.
    origin : ndarray of shape (3,)
        The vertex mean.
    """
    origin = vertices.mean(axis=0)
    flat = mesh_moment_sums(vertices - origin, faces, mode, order)
    if mode == "solid" and flat[0] < 0:  # wound inside out
        flat = -flat
    return to_tensor(flat, order), origin


def points_local_moments(
    points: np.ndarray, weights: np.ndarray | None, order: int
) -> tuple[np.ndarray, np.ndarray]:
    """Moments ``sum_i w_i x^p y^q z^r`` of a point set about its (unweighted) mean.

    Parameters
    ----------
    points : ndarray of shape (N, 3)
    weights : ndarray of shape (N,) or None (unit weights)
    order : int

    Returns
    -------
    moments : ndarray of shape (order + 1,) * 3
    origin : ndarray of shape (3,)
    """
    origin = column_mean(points)
    n1 = order + 1
    out = np.zeros((n1 * n1, n1))
    for c0 in range(0, len(points), 65536):
        x = points[c0 : c0 + 65536] - origin
        pw = np.empty((len(x), 3, n1))  # (n, 3, n1): powers by products (``**`` took 75% of the time)
        pw[:, :, 0] = 1.0
        for k in range(1, n1):
            np.multiply(pw[:, :, k - 1], x, out=pw[:, :, k])
        px = pw[:, 0] if weights is None else pw[:, 0] * weights[c0 : c0 + 65536, None]
        pxy = (px[:, :, None] * pw[:, 1, None, :]).reshape(len(x), n1 * n1)
        out += pxy.T @ pw[:, 2]
    m = out.reshape(n1, n1, n1)
    p, q, r = np.indices(m.shape)
    m[p + q + r > order] = 0.0
    return m, origin
