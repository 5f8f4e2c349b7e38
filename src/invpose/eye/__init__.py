"""Listing's law for eyes and camera heads (003_2abb75e2e728e145.txt ch. 3); see ``docs/listing.md``.

Quaternions are scalar first ``(w, x, y, z)`` and active (eye frame -> head frame); the gaze at the
reference orientation is ``c_s = (1, 0, 0)``.

* :mod:`~invpose.eye.listing` -- saccades (3.9)-(3.15), the linear map (3.20), displacement planes,
  Listing orientations and torsion, Fick and Helmholtz gimbal angles;
* :mod:`~invpose.eye.binocular` -- the Listing head and the classic (common-tilt) stereo head;
* :mod:`~invpose.eye.curved` -- the curved Listing plane as plane segments (3.31)-(3.50);
* :mod:`~invpose.eye.fit` -- :func:`listing_plane`: primary position, plane and thickness from data;
* :mod:`~invpose.eye.simulate` -- :func:`simulate_listing`;
* :mod:`~invpose.eye.plot` -- the figures (needs matplotlib, the ``[plot]`` extra).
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
from .simulate import SimulatedFixations, simulate_listing

__all__ = [
    "AdmissibleRotations",
    "HeadPose",
    "ListingPlane",
    "PlaneSegment",
    "SimulatedFixations",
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
    "saccade",
    "saccade_between",
    "segment_chain",
    "segment_distance",
    "simulate_listing",
    "torsion_from_normal",
]
