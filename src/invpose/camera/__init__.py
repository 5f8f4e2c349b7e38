"""Images under camera rotation (Kanatani 1987, 001_5f55b09f299bd8cb.txt) and the pinhole camera.

* :func:`rotation_features` -> :class:`Features` (C, a, B, weight-3 tensor T), :func:`invariants` (7.4)
* :func:`pair_weights`, :func:`pair_models`, :func:`estimate_region_model` -> :class:`RegionModel`: a real
  image's background model (gain- and offset-free weights, clipping); ``rotation_features(..., background="auto")``
* :func:`equivalence` -> :class:`Equivalence`, :func:`shape_invariants`
* :func:`camera_rotation` (matrix) and :func:`estimate_camera_rotation` -> :class:`CameraRotation`
* :func:`standard_position` -> :class:`StandardPosition`, :func:`standard_position_image`,
  :func:`warp_camera_rotation`
* points and lines: :func:`rotate_points` (Thm 1), :func:`rotate_lines` (Thm 2), Lemmas 2-3, App. A
* :mod:`invpose.camera.pinhole` (K, P = K [R | t], the rotation homography), and
  :mod:`invpose.camera.synthetic` (anti-aliased synthetic views for tests and examples)

Self-calibration lives in :mod:`invpose.camera.selfcalib` (``calibrate``, ``Calibration``, ``ImagePair``
are also reachable here, imported on first use) and :mod:`invpose.camera.epipolar`.
"""

from __future__ import annotations

from ._features import Features, harmonic_part, invariants, rotate_tensor, rotation_features
from ._projective import (
    axes_from_point_and_line,
    conjugate_point,
    dual_line,
    dual_point,
    line_from_vector,
    point_from_vector,
    rotate_lines,
    rotate_points,
    vector_from_line,
    vector_from_point,
)
from ._region import RegionModel, estimate_region_model, pair_models, pair_weights
from .pinhole import intrinsics, project, projection_matrix, rotation_homography
from ._standard import StandardPosition, standard_position, standard_position_image
from .rotation import (
    CameraRotation,
    Equivalence,
    camera_rotation,
    equivalence,
    estimate_camera_rotation,
    shape_invariants,
    warp_camera_rotation,
)

__all__ = [
    "Features",
    "rotation_features",
    "invariants",
    "harmonic_part",
    "rotate_tensor",
    "Equivalence",
    "equivalence",
    "shape_invariants",
    "CameraRotation",
    "camera_rotation",
    "estimate_camera_rotation",
    "StandardPosition",
    "standard_position",
    "standard_position_image",
    "warp_camera_rotation",
    "rotate_points",
    "rotate_lines",
    "point_from_vector",
    "vector_from_point",
    "line_from_vector",
    "vector_from_line",
    "dual_point",
    "dual_line",
    "conjugate_point",
    "axes_from_point_and_line",
    "intrinsics",
    "projection_matrix",
    "project",
    "rotation_homography",
    "RegionModel",
    "estimate_region_model",
    "pair_models",
    "pair_weights",
]

_SELFCALIB = ("calibrate", "Calibration", "ImagePair")


def __getattr__(name: str):  # self-calibration names, imported on first use (keeps import light)
    if name in _SELFCALIB:
        from . import selfcalib

        return getattr(selfcalib, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
