"""2-D image geometry: warps with nearest/bilinear interpolation, and the affine group of the lecture notes.

* :mod:`invpose.imaging.warp`: :func:`warp_projective`, :func:`warp_affine`, :func:`sample`
* :mod:`invpose.imaging.affine`: Euler z-x-z, planar motion ``k R(psi) diag(1, cos theta) R(phi)``,
  invariants of congruent, similar and affine maps (:func:`vector_angle`; ``angle_between`` is its deprecated
  old name)

Source (see ``docs/references.md``): "Die Gruppe der affinen Abbildungen" (The group of affine maps),
lecture notes, n.d. (in German): the affine group, Euler angles, planar motion, invariants and
interpolation.
"""

from __future__ import annotations

from .affine import (
    PlanarDecomposition,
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
    vector_angle,
)
from .affine import angle_between as angle_between  # deprecated alias of vector_angle (not in __all__)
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
    "vector_angle",
    "are_parallel",
    "parallel_ratio",
]
