"""3-D objects: pose, complete invariants and alignment from moments (Canterakis 1995).

* :func:`pose` -> :class:`Pose` (:mod:`~invpose.objects3d.pose`): the closed forms of
  :data:`~invpose.objects3d._methods.METHODS`, principal axes (:mod:`~invpose.objects3d.principal`) or
  the third-order normalization of Canterakis (1995), Sec. 5 (:mod:`~invpose.objects3d.canterakis`,
  Canterakis (1995), eq. (25) to eq. (32))
* :func:`invariants` -> :class:`Invariants`, :func:`invariant_distance`
  (:mod:`~invpose.objects3d.invariants`, Canterakis (1995), Sec. 6: the normal form's moments by eq. (24))
* :func:`align` (:mod:`~invpose.objects3d.align`) -> :class:`Alignment`
  (:mod:`~invpose.objects3d.alignment`), refined in the moments (:mod:`~invpose.objects3d.refine`) and
  optionally by intensity (:mod:`~invpose.objects3d.intensity`,
  SimpleITK, imported on first use)
* :func:`object_moments` -> :class:`ObjectMoments`: the moments every step above starts from
"""

from __future__ import annotations

from typing import Any

from .align import Alignment, align, align_moments
from .canterakis import CanterakisResult, canterakis_from_moments, canterakis_normalization
from .invariants import (
    Invariants,
    block_layout,
    compute_invariants,
    invariant_distance,
    invariant_labels,
    invariant_layout,
    invariants,
    invariants_from_moments,
)
from ._methods import METHODS, NormalizationMethod
from ._moments_of import ObjectMoments, object_moments, object_moments_from_geometric
from .pose import Pose, pose, pose_from_moments
from .principal import PrincipalResult, principal_axes_from_moments
from .refine import MomentMismatch, Refinement

# scipy.ndimage and SimpleITK: imported on first use of these names.
_INTENSITY = ("IntensityRefinement", "refine_intensity", "save_transform", "resample_into")

__all__ = [
    "Pose",
    "pose",
    "pose_from_moments",
    "METHODS",
    "NormalizationMethod",
    "Invariants",
    "invariants",
    "compute_invariants",
    "invariants_from_moments",
    "invariant_distance",
    "block_layout",
    "invariant_layout",
    "invariant_labels",
    "Alignment",
    "align",
    "align_moments",
    "ObjectMoments",
    "object_moments",
    "object_moments_from_geometric",
    "CanterakisResult",
    "canterakis_normalization",
    "canterakis_from_moments",
    "PrincipalResult",
    "principal_axes_from_moments",
    "MomentMismatch",
    "Refinement",
    *_INTENSITY,
]


def __getattr__(name: str) -> Any:
    if name in _INTENSITY:
        from . import intensity

        return getattr(intensity, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
