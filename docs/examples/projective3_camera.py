"""P^3 in G(1,3,0) and the pinhole camera in it (Rosenhahn (1999), Sec. 2.6.2, 4.1-4.4): a worked example.

Builds a camera P = K [R | t], projects scene points as the meet of the ray (join of the optical
centre and the point) with the image plane, finds the epipole as the meet of the baseline with an
image plane, and recovers the image of the absolute conic (K K^T)^-1 from the seed's five complex
points (4.58). Every number is checked against the matrix answer; the script fails if one is off.
Run: ``python docs/examples/projective3_camera.py``.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from invpose.camera.selfcalib.absolute_conic import image_of_absolute_conic
from invpose.camera.pinhole import intrinsics
from invpose.camera import p3camera
from invpose.ga import projective3 as p3


def same_ray(a: np.ndarray, b: np.ndarray) -> float:
    """Distance of a and b after scaling both to unit length and one phase (0 = same up to scale)."""
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    return float(np.linalg.norm(a - np.vdot(b, a) * b))


# 1. Join and meet: a line through two points meets a plane through three (seed (2.170)).
X1, X2 = np.array([0.0, 0.0, 0.0, 1.0]), np.array([1.0, 1.0, 1.0, 1.0])
plane_z1 = p3.join([0, 0, 1, 1], [1, 0, 1, 1], [0, 1, 1, 1])  # the plane z = 1
hit = p3.meet(p3.join(X1, X2), plane_z1)
print("line x=y=z meets z = 1 at", p3.point_coordinates(hit) / p3.point_coordinates(hit)[3])
assert same_ray(p3.point_coordinates(hit), np.array([1.0, 1.0, 1.0, 1.0])) < 1e-12

# Degenerate cases come back flagged, never as NaN: parallel planes meet at infinity.
parallel = p3.meet_checked(plane_z1, p3.plane([0.0, 0.0, 1.0, -3.0]))  # z = 1 and z = 3
print("parallel planes: at infinity", bool(parallel.at_infinity), "direction", p3.line_plucker(parallel.blade)[0] + 0.0)
in_plane = p3.meet_checked(p3.join([0, 0, 1, 1], [2, 3, 1, 1]), plane_z1)
print("a line in the plane:", bool(in_plane.degenerate), "-", in_plane.reason)
assert parallel.at_infinity and not parallel.degenerate and in_plane.degenerate

# 2. The camera: projection by meets equals K [R | t] X.
K = intrinsics(800.0, 320.0, 240.0, skew=1.5, aspect=0.98)
R = Rotation.from_rotvec([0.1, -0.3, 0.2]).as_matrix()
t = np.array([0.2, -0.1, 4.0])
cam = p3camera.pinhole_camera(K, R, t)
X = np.array([[0.5, -0.2, 1.0, 1.0], [-1.0, 0.7, 0.3, 1.0], [0.0, 0.0, 1.0, 0.0]])  # last: at infinity
by_meets = p3camera.project(cam, X)
by_matrix = X @ cam.matrix.T
for a, b in zip(by_meets, by_matrix):
    assert same_ray(a, b) < 1e-12
print("pixels by meets :", (by_meets[:, :2] / by_meets[:, 2:]).round(3).tolist())
print("pixels by K[R|t]:", (by_matrix[:, :2] / by_matrix[:, 2:]).round(3).tolist())
print("optical centre", cam.centre.round(6), "= (-R^T t, 1):", np.allclose(cam.centre[:3], -R.T @ t))

# 3. The epipole: the baseline C ^ C' meets the first image plane at P C' (seed (4.13)).
cam2 = p3camera.pinhole_camera(K, Rotation.from_rotvec([0.0, 0.4, 0.0]).as_matrix(), [-1.0, 0.0, 4.5])
e = p3camera.epipole(cam, cam2)
assert same_ray(e, cam.matrix @ cam2.centre) < 1e-12
print("epipole in image 1:", (e[:2] / e[2]).round(3).tolist())

# 4. The absolute conic: its five complex points (4.58), projected by meets, span omega = (K K^T)^-1.
omega = p3camera.absolute_conic_image(cam)
reference = image_of_absolute_conic(K)
err = same_ray(omega.ravel(), reference.ravel())
print(f"conic through the five images vs (K K^T)^-1: distance {err:.1e}")
assert err < 1e-10
