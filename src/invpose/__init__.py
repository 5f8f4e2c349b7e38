"""invpose: pose and invariants under rotation groups, without point correspondences.

Public API (stable names, see ``docs/``):

* :func:`geometric_moments`, :func:`spherical_moments`
* :func:`pose` -> :class:`Pose`, :func:`invariants`, :func:`invariant_distance`
* :func:`align` -> :class:`Alignment`
* subpackages :mod:`invpose.camera`, :mod:`invpose.eye`, :mod:`invpose.ga`, :mod:`invpose.imaging`,
  and modules :mod:`invpose.rotations`, :mod:`invpose.io`, :mod:`invpose.datasets`
"""

from __future__ import annotations

__version__ = "0.1.0"

from .errors import DegenerateError, InputError  # noqa: E402
from .density import Mesh, PointSet, Volume, as_density  # noqa: E402

__all__ = [
    "__version__",
    "InputError",
    "DegenerateError",
    "Volume",
    "Mesh",
    "PointSet",
    "as_density",
]

from .moments.geometric import (  # noqa: E402
    central_moments,
    centroid,
    geometric_moments,
    image_moments,
    linear_transform_moments,
    moments_about_centroid,
    translate_moments,
)
from .moments.spherical import spherical_moments  # noqa: E402
from .objects3d.pose import Pose, pose  # noqa: E402
from .objects3d.invariants import Invariants, compute_invariants, invariant_distance, invariants  # noqa: E402
from .objects3d.align import Alignment, align  # noqa: E402

__all__ += [
    "geometric_moments",
    "central_moments",
    "moments_about_centroid",
    "centroid",
    "translate_moments",
    "linear_transform_moments",
    "image_moments",
    "spherical_moments",
    "Pose",
    "pose",
    "invariants",
    "compute_invariants",
    "Invariants",
    "invariant_distance",
    "Alignment",
    "align",
]

#: Subpackages and modules loaded on first attribute access (``invpose.eye``), not by ``import invpose``.
_SUBMODULES = (
    "camera", "eye", "ga", "imaging", "rotations", "io", "datasets", "moments", "objects3d", "density", "background",
    "retrieval",
)


def __getattr__(name: str):  # lazy subpackages: `import invpose; invpose.eye.listing_plane(...)`
    if name in _SUBMODULES:
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
