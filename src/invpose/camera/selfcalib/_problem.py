"""The problem types of self-calibration: the input pairs and the checked problem that the methods share.

Below both :mod:`invpose.camera.selfcalib` (which builds them) and its ``_equations`` (which read them),
so that neither imports the other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._ml import KModel

__all__ = ["ImagePair", "Prepared", "Problem"]


@dataclass(frozen=True)
class ImagePair:
    """Correspondences between two images and, optionally, their relative motion.

    Attributes
    ----------
    x1, x2 : ndarray of shape (N, 2)
        Pixels (x right, y down) of the same scene points in image 1 and image 2.
    R : ndarray of shape (3, 3) or None
        Rotation with ``X2 = R X1 + t``.
    t : ndarray of shape (3,) or None
        Translation (any scale).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib import ImagePair
    >>> x1 = np.array([[10.0, 20.0], [30.0, 40.0]])
    >>> pair = ImagePair(x1, x1 + [5.0, 0.0])  # no motion: for the Kruppa method
    >>> pair.x2.tolist(), pair.R is None
    ([[15.0, 20.0], [35.0, 40.0]], True)
    """

    x1: np.ndarray
    x2: np.ndarray
    R: np.ndarray | None = None
    t: np.ndarray | None = None


@dataclass(frozen=True)
class Prepared:
    """One pair after step 1: its inlier pixels, ``F`` and the motion (``None`` for Kruppa)."""

    x1: np.ndarray
    x2: np.ndarray
    F: np.ndarray
    R: np.ndarray | None
    t: np.ndarray | None
    n_matches: int


@dataclass(frozen=True)
class Problem:
    """The checked input of :func:`~invpose.camera.selfcalib.calibrate`: prepared pairs, the model of ``K``
    and the pixel normalisation ``N`` (``x_n = N x``, image size ``s`` and centre ``c`` of the model)."""

    prep: list[Prepared]
    model: KModel
    N: np.ndarray
    method: str

    @property
    def known_motion(self) -> bool:
        return self.method == "pascal"
