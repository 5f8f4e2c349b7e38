"""The numba kernel of :func:`invpose.moments._mesh.mesh_moment_sums` (imported only with numba).

The same recurrence as the numpy path (the module notes of :mod:`invpose.moments._mesh`), a few faces
at a time: the monomial values ``G`` of the simplices (``L x LANES`` numbers, in cache) are built
corner by corner with the row ranges of ``_update_plan`` and added with the simplices' weights. The numpy path
holds ``G`` for a chunk of faces (``L x chunk``), which leaves the cache at high orders (L = 1771 at
order 20). No fast-math flag: the arithmetic is the numpy path's, in the same order per face.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["face_sums"]


#: faces per step: the SIMD lanes of the inner loops (G is (L, LANES), in L1/L2 cache)
LANES = 8


def _face_sums(vt, faces, solid, plan, total, f0, f1):  # pragma: no cover - compiled by numba
    """Add ``sum_faces w_T G_T`` over faces ``f0 .. f1-1`` to ``total`` (L,).

    vt (3, V) vertex coordinates, faces (F, 3), plan (P, 4) rows (axis, dst, src, length). The faces
    go :data:`LANES` at a time (the innermost loops run over the lanes and vectorize); a last,
    partial step pads with weight-0 copies of its first face.
    """
    L = total.shape[0]
    G = np.empty((L, LANES))
    c = np.empty((3, 3, LANES))  # corner, axis, lane
    w = np.empty(LANES)
    for s0 in range(f0, f1, LANES):
        for lane in range(LANES):
            fi = min(s0 + lane, f1 - 1)
            for j in range(3):
                for i in range(3):
                    c[j, i, lane] = vt[i, faces[fi, j]]
        for lane in range(LANES):
            a0, a1, a2 = c[0, 0, lane], c[0, 1, lane], c[0, 2, lane]
            b0, b1, b2 = c[1, 0, lane], c[1, 1, lane], c[1, 2, lane]
            d0, d1, d2 = c[2, 0, lane], c[2, 1, lane], c[2, 2, lane]
            if solid:
                wl = a0 * (b1 * d2 - b2 * d1) + a1 * (b2 * d0 - b0 * d2) + a2 * (b0 * d1 - b1 * d0)
            else:
                e10, e11, e12 = b0 - a0, b1 - a1, b2 - a2
                e20, e21, e22 = d0 - a0, d1 - a1, d2 - a2
                wl = np.sqrt((e11 * e22 - e12 * e21) ** 2 + (e12 * e20 - e10 * e22) ** 2 + (e10 * e21 - e11 * e20) ** 2)
            w[lane] = wl if s0 + lane < f1 else 0.0
        G[:] = 0.0
        G[0, :] = 1.0
        for j in range(3):
            for p in range(plan.shape[0]):
                x = c[j, plan[p, 0]]
                dst = plan[p, 1]
                src = plan[p, 2]
                for t in range(plan[p, 3]):
                    gd = G[dst + t]
                    gs = G[src + t]
                    for lane in range(LANES):
                        gd[lane] += x[lane] * gs[lane]
        for t in range(L):
            acc = 0.0
            for lane in range(LANES):
                acc += w[lane] * G[t, lane]
            total[t] += acc


try:
    #: ``face_sums(vt, faces, solid, plan, total, f0, f1)``: see :func:`_face_sums`
    face_sums = numba.njit(nogil=True, cache=True, error_model="numpy")(_face_sums)
except RuntimeError:  # pragma: no cover - no writable cache location: compile in each process
    face_sums = numba.njit(nogil=True, error_model="numpy")(_face_sums)
