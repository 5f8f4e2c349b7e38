"""Listing's law for eyes and camera heads (Rosenhahn (1999), Ch. 3); see ``docs/listing.md``.

Quaternions are scalar first ``(w, x, y, z)`` and active (eye frame -> head frame); the gaze at the
reference orientation is ``c_s = (1, 0, 0)``.

* :mod:`~invpose.eye.listing` -- saccades (3.9)-(3.15), the linear map (3.20), displacement planes,
  Listing orientations and torsion, Fick and Helmholtz gimbal angles;
* :mod:`~invpose.eye.binocular` -- the Listing head and the classic (common-tilt) stereo head;
* :mod:`~invpose.eye.curved` -- the curved Listing plane as plane segments (3.31)-(3.50);
* :mod:`~invpose.eye.fit` -- :func:`listing_plane`: primary position, plane and thickness from data;
* :mod:`~invpose.eye.formats` -- :func:`read_orientation_table`: quaternions, rotation vectors, Fick and
  Helmholtz angles as trackers export them;
* :mod:`~invpose.eye.fixations` -- :func:`average_fixations`: samples to fixations (I-VT);
* :mod:`~invpose.eye.simulate` -- :func:`simulate_listing`, :func:`simulate_recording`;
* :mod:`~invpose.eye.plot` -- the figures (needs matplotlib, the ``[plot]`` extra).

Source (see ``docs/references.md``): B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und
Berechnung der internen Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel,
1999, Ch. 3 (Listing's law, binocular heads, the curved Listing plane) and Sec. 2.1-2.5 (quaternions,
rotors, motors).
"""

from __future__ import annotations

from .binocular import (
    AdmissibleRotations,
    HeadPose,
    common_tilt_head_pose,
    common_tilt_head_rotations,
    listing_head_pose,
    listing_head_rotations,
)
from .curved import PlaneSegment, bend_plane, curved_plane_segments, segment_chain, segment_distance
from .fit import ListingPlane, listing_plane
from .fixations import Fixations, average_fixations
from .formats import OrientationTable, read_orientation_table, to_quaternions
from .listing import (
    displacement_plane_normal,
    false_torsion,
    gaze_direction,
    gimbal_to_quaternion,
    listing_map,
    listing_orientation,
    listing_torsion,
    primary_orientation,
    primary_position_from_normal,
    quaternion_to_gimbal,
    saccade,
    saccade_between,
    torsion_from_normal,
)
from .simulate import SimulatedFixations, SimulatedRecording, simulate_listing, simulate_recording

__all__ = [
    "AdmissibleRotations",
    "Fixations",
    "HeadPose",
    "ListingPlane",
    "OrientationTable",
    "PlaneSegment",
    "SimulatedFixations",
    "SimulatedRecording",
    "average_fixations",
    "bend_plane",
    "common_tilt_head_pose",
    "common_tilt_head_rotations",
    "curved_plane_segments",
    "displacement_plane_normal",
    "false_torsion",
    "gaze_direction",
    "gimbal_to_quaternion",
    "listing_head_pose",
    "listing_head_rotations",
    "listing_map",
    "listing_orientation",
    "listing_plane",
    "listing_torsion",
    "primary_orientation",
    "primary_position_from_normal",
    "quaternion_to_gimbal",
    "read_orientation_table",
    "saccade",
    "saccade_between",
    "segment_chain",
    "segment_distance",
    "simulate_listing",
    "simulate_recording",
    "to_quaternions",
    "torsion_from_normal",
]
