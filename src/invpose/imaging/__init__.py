"""2-D image geometry: warps with nearest/bilinear interpolation, and 002's affine group.

* :mod:`invpose.imaging.warp`: :func:`warp_projective`, :func:`warp_affine`, :func:`sample`
* :mod:`invpose.imaging.affine`: Euler z-x-z, planar motion ``k R(psi) diag(1, cos theta) R(phi)``,
  invariants of congruent, similar and affine maps
"""

from __future__ import annotations

from .affine import (
    PlanarDecomposition,
    angle_between,
    are_parallel,
    decompose_planar,
    euler_zxz_from_matrix,
    euler_zxz_inverse,
    euler_zxz_matrix,
    is_congruent,
    is_similarity,
    lengths,
    parallel_ratio,
    planar_motion,
)
from .warp import sample, warp_affine, warp_projective

__all__ = [
    "sample",
    "warp_projective",
    "warp_affine",
    "euler_zxz_matrix",
    "euler_zxz_inverse",
    "euler_zxz_from_matrix",
    "planar_motion",
    "PlanarDecomposition",
    "decompose_planar",
    "is_congruent",
    "is_similarity",
    "lengths",
    "angle_between",
    "are_parallel",
    "parallel_ratio",
]
