"""Images under camera rotation (Kanatani (1987)) and the pinhole camera (Rosenhahn (1999), Ch. 4).

* :func:`rotation_features` -> :class:`Features` (C, a, B, weight-3 tensor T), :func:`rotation_invariants`
  (Kanatani's seven invariants, eq. (7.4); ``invariants`` is its deprecated old name)
* :func:`pair_weights`, :func:`pair_models`, :func:`estimate_region_model` -> :class:`RegionModel`: a real
  image's background model (gain- and offset-free weights, clipping); ``rotation_features(..., background="auto")``
* :func:`equivalence` -> :class:`Equivalence`, :func:`shape_invariants`
* :func:`camera_rotation` (matrix) and :func:`estimate_camera_rotation` -> :class:`CameraRotation`
* :func:`standard_position` -> :class:`StandardPosition`, :func:`standard_position_image`,
  :func:`warp_camera_rotation`
* points and lines: :func:`rotate_points` (Kanatani's Thm 1), :func:`rotate_lines` (Thm 2), Lemmas 2-3, App. A
* :mod:`invpose.camera.pinhole` (K, P = K [R | t], the rotation homography), and
  :mod:`invpose.camera.synthetic` (anti-aliased synthetic views for tests and examples)

Self-calibration lives in :mod:`invpose.camera.selfcalib` (``calibrate``, ``Calibration``, ``ImagePair``
are also reachable here, imported on first use) and :mod:`invpose.camera.epipolar`.

Sources (see ``docs/references.md``): K. Kanatani, "Camera rotation invariance of image characteristics",
Computer Vision, Graphics, and Image Processing 39(3), 328-354, 1987; B. Rosenhahn, "Modellierung
dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter mittels Geometrischer
Algebra", diploma thesis, Universitaet Kiel, 1999.
"""

from __future__ import annotations

from ._features import Features, harmonic_part, rotate_tensor, rotation_features, rotation_invariants
from ._features import invariants as invariants  # deprecated alias of rotation_invariants (not in __all__)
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
    "rotation_invariants",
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
