"""Binocular camera heads (Rosenhahn (1999), Sec. 3.2.2): which rotations occur between cameras.

Two heads:

* **Listing head** (each camera has its own tilt-vergence unit and obeys Listing's law with the same
  start position; the cameras are mounted parallel and only shifted): the Listing planes of the two
  cameras are parallel, and the rotation between the cameras, ``q_R q_L^-1`` in the head frame, is the
  Listing saccade ``S(b_R, b_L)`` (3.10)-(3.15). Its rotation vector lies in the displacement plane of
  the left gaze (normal ``c_s + b_L``): a 2-D set ("die Rotation zwischen den Kameras ist stets in einer
  Ebene zu suchen").
* **Classic stereo head** (a common tilt unit about the baseline axis, one vergence unit per camera):
  the relative rotation is always about the tilted vergence axis, a 1-D set. The camera orientations
  are Helmholtz gimbals without torsion, which do *not* obey Listing's law (false torsion).

Camera coordinates are the eye frame (x along the optical axis); orientations map camera to head.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import InputError
from ._quat import C_S, gibbs, qconj, qmul, qnormalize, unit
from .listing import displacement_plane_normal, saccade


@dataclass(frozen=True)
class AdmissibleRotations:
    """A linear subspace of rotation (Gibbs) vectors, head frame, holding every admissible rotation.

    Attributes
    ----------
    basis : ndarray of shape (3, k)
        Orthonormal columns spanning the subspace (``k = 2``: a plane, ``k = 1``: an axis).
    kind : str
        ``"plane"`` (Listing head) or ``"axis"`` (common-tilt head).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.2.

    Examples
    --------
    >>> from invpose.eye import listing_head_rotations
    >>> plane = listing_head_rotations([1.0, 0.0, 0.0])  # the left camera at the start position
    >>> plane.kind, plane.dimension, bool(plane.contains([0.9, 0.0, 0.3, 0.0]))  # a turn about y: admissible
    ('plane', 2, True)
    """

    basis: np.ndarray
    kind: str

    @property
    def dimension(self) -> int:
        """Number of degrees of freedom of the relative rotation (2 or 1)."""
        return int(self.basis.shape[1])

    def distance(self, q: np.ndarray) -> np.ndarray:
        """Distance (...) of the Gibbs vectors of rotations (..., 4) from the subspace (Gibbs units)."""
        g = gibbs(qnormalize(q))
        return np.linalg.norm(g - (g @ self.basis) @ self.basis.T, axis=-1)

    def contains(self, q: np.ndarray, atol: float = 1e-9) -> np.ndarray:
        """Whether each rotation (..., 4) is admissible (its Gibbs vector within ``atol`` of the set)."""
        return self.distance(q) <= atol


@dataclass(frozen=True)
class HeadPose:
    """Orientations of the two cameras of a head and the relative pose between them.

    Attributes
    ----------
    left, right : ndarray of shape (4,)
        Camera orientations (camera -> head).
    head_rotation : ndarray of shape (4,)
        ``q_R q_L^-1``: the head-frame rotation that turns the left camera's orientation into the right's.
    rotation : ndarray of shape (3, 3)
        ``R`` with ``X_right = R X_left + t`` in camera coordinates (ARCHITECTURE two-view convention).
    translation : ndarray of shape (3,)
        ``t = R_R^T (c_L - c_R)`` for camera centres ``c_L, c_R`` in the head frame.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.2.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import listing_head_pose
    >>> head = listing_head_pose([1.0, 0.0, 0.0], [1.0, 0.0, 0.0])  # both cameras at the start position
    >>> np.allclose(head.rotation, np.eye(3)), head.translation.tolist()
    (True, [0.0, 1.0, 0.0])
    """

    left: np.ndarray
    right: np.ndarray
    head_rotation: np.ndarray
    rotation: np.ndarray
    translation: np.ndarray


def listing_head_rotations(gaze_left: np.ndarray, c_s: np.ndarray = C_S) -> AdmissibleRotations:
    """Rotations between the cameras of a Listing head whose left camera looks along ``gaze_left``.

    Rosenhahn (1999), Sec. 3.2.2 with (3.15)/(3.20): the plane through the origin with normal ``c_s + gaze_left``
    (the left camera's displacement plane, turned by half the gaze angle).

    Parameters
    ----------
    gaze_left : ndarray of shape (3,)
        Gaze of the left camera in the head frame (normalized here).
    c_s : ndarray of shape (3,)
        Common start position, default ``(1, 0, 0)``.

    Returns
    -------
    AdmissibleRotations
        ``kind == "plane"``, ``basis`` of shape (3, 2).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.2, eqs. (3.15), (3.20).

    Examples
    --------
    >>> from invpose.eye import listing_head_pose, listing_head_rotations
    >>> head = listing_head_pose([1.0, 0.2, 0.0], [1.0, -0.2, 0.1])
    >>> bool(listing_head_rotations([1.0, 0.2, 0.0]).contains(head.head_rotation))
    True
    """
    n = displacement_plane_normal(gaze_left, c_s)
    return AdmissibleRotations(_complement(n), "plane")


def common_tilt_head_rotations(tilt: float, *, degrees: bool = False) -> AdmissibleRotations:
    """Rotations between the cameras of a classic stereo head at a given common tilt.

    Rosenhahn (1999), Sec. 3.2.2: both cameras sit on one tilt unit (about the head's y axis, the baseline) and each
    has a vergence unit about its tilted vertical axis ``Ry(tilt) e_z``; the relative rotation is about
    that axis only. Listing's law does not apply.

    Parameters
    ----------
    tilt : float
        Common tilt about the head's y axis (radians, or degrees with ``degrees=True``).
    degrees : bool
        Whether ``tilt`` is in degrees.

    Returns
    -------
    AdmissibleRotations
        ``kind == "axis"``, ``basis`` of shape (3, 1): the tilted vergence axis.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.2.

    Examples
    --------
    >>> from invpose.eye import common_tilt_head_pose, common_tilt_head_rotations
    >>> head = common_tilt_head_pose(10.0, 5.0, -5.0, degrees=True)
    >>> bool(common_tilt_head_rotations(10.0, degrees=True).contains(head.head_rotation))
    True
    """
    axis = Rotation.from_euler("y", tilt, degrees=degrees).apply([0.0, 0.0, 1.0])
    return AdmissibleRotations(axis[:, None], "axis")


def listing_head_pose(
    gaze_left: np.ndarray,
    gaze_right: np.ndarray,
    baseline: np.ndarray = (0.0, -1.0, 0.0),
    c_s: np.ndarray = C_S,
) -> HeadPose:
    """Pose of a Listing head whose cameras look along ``gaze_left`` and ``gaze_right`` (head frame).

    Each camera's orientation is ``S(b)`` (Rosenhahn (1999), eq. (3.9)); ``baseline`` is the right
    camera's centre minus the left's (head frame; default one unit to the right, -y).

    Parameters
    ----------
    gaze_left, gaze_right : ndarray of shape (3,)
        Gazes of the two cameras in the head frame (normalized here).
    baseline : ndarray of shape (3,)
        Right camera centre minus left camera centre, head frame.
    c_s : ndarray of shape (3,)
        Common start position.

    Returns
    -------
    HeadPose
        Orientations, the head-frame relative rotation and the two-view ``(R, t)``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.2, eqs. (3.9)-(3.15).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import listing_head_pose, saccade_between
    >>> head = listing_head_pose([1.0, 0.2, 0.0], [1.0, -0.2, 0.1])
    >>> np.allclose(head.head_rotation, saccade_between([1.0, -0.2, 0.1], [1.0, 0.2, 0.0]))
    True
    """
    return _pose(saccade(gaze_left, c_s), saccade(gaze_right, c_s), baseline)


def common_tilt_head_pose(
    tilt: float,
    vergence_left: float,
    vergence_right: float,
    baseline: np.ndarray = (0.0, -1.0, 0.0),
    *,
    degrees: bool = False,
) -> HeadPose:
    """Pose of a classic stereo head: camera ``i`` has orientation ``Ry(tilt) Rz(vergence_i)``.

    The classic stereo head of Rosenhahn (1999), Sec. 3.2.2 (one tilt unit, two vergence units).

    Parameters
    ----------
    tilt : float
        Common tilt about the head's y axis (the baseline).
    vergence_left, vergence_right : float
        Vergence of each camera about its tilted vertical axis.
    baseline : ndarray of shape (3,)
        Right camera centre minus left camera centre, head frame.
    degrees : bool
        Whether the angles are in degrees (else radians).

    Returns
    -------
    HeadPose
        Orientations, the head-frame relative rotation and the two-view ``(R, t)``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.2.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import common_tilt_head_pose
    >>> head = common_tilt_head_pose(0.0, 5.0, -5.0, degrees=True)
    >>> angle = np.degrees(np.arccos((np.trace(head.rotation) - 1.0) / 2.0))
    >>> round(float(angle), 6)  # the cameras converge by 10 degrees
    10.0
    """

    def orient(v: float) -> np.ndarray:
        r = Rotation.from_euler("YZ", [tilt, v], degrees=degrees)
        return r.as_quat(canonical=True, scalar_first=True)

    return _pose(orient(vergence_left), orient(vergence_right), baseline)


def _pose(q_left: np.ndarray, q_right: np.ndarray, baseline: np.ndarray) -> HeadPose:
    base = np.asarray(baseline, dtype=float)
    if base.shape != (3,) or not np.all(np.isfinite(base)):
        raise InputError("baseline must be a finite 3-vector")
    rl = Rotation.from_quat(q_left, scalar_first=True).as_matrix()
    rr = Rotation.from_quat(q_right, scalar_first=True).as_matrix()
    head = qmul(q_right, qconj(q_left))
    return HeadPose(q_left, q_right, head, rr.T @ rl, rr.T @ (-base))


def _complement(n: np.ndarray) -> np.ndarray:
    """Orthonormal basis (3, 2) of the plane perpendicular to unit ``n``."""
    u, _, _ = np.linalg.svd(unit(n)[:, None])
    return u[:, 1:]


__all__ = [
    "AdmissibleRotations",
    "HeadPose",
    "listing_head_rotations",
    "common_tilt_head_rotations",
    "listing_head_pose",
    "common_tilt_head_pose",
]
