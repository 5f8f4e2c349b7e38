"""Worked example: rotation conventions, geometric algebra and self-calibration
(docs/rotations.md, docs/ga.md, docs/selfcalib.md).
"""

import numpy as np
from scipy.spatial.transform import Rotation

from invpose import rotations
from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
from invpose.camera.selfcalib import calibrate
from invpose.ga import g3

# Quaternions are scalar first (w, x, y, z) and active: v' = R v.
q = rotations.quaternion_from_axis_angle(np.array([0.0, 0.0, 1.0]), np.pi / 2)
assert np.allclose(q, [np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
assert np.allclose(rotations.matrix_from_quaternion(q), Rotation.from_quat(q, scalar_first=True).as_matrix())
assert np.allclose(rotations.quaternion_apply(q, np.array([1.0, 0, 0])), [0, 1, 0])

# Gibbs vectors g = tan(theta / 2) n; compose_gibbs(g_q, g_p) is "q after p", R(q) R(p) (docs/conventions.md).
p, r = Rotation.random(2, random_state=5)
gp, gq = rotations.gibbs_from_matrix(p.as_matrix()), rotations.gibbs_from_matrix(r.as_matrix())
assert np.allclose(rotations.matrix_from_gibbs(rotations.compose_gibbs(gq, gp)), (r * p).as_matrix())

# A G3 rotor rotates like its quaternion.
v = np.array([0.3, -1.2, 0.7])
assert np.allclose(g3.rotate(g3.rotor_from_quaternion(q), v), rotations.matrix_from_quaternion(q) @ v)

# Self-calibration with known motion (Pascal's theorem) from synthetic correspondences.
K = np.array([[800.0, 0, 320], [0, 780, 240], [0, 0, 1]])
rng = np.random.default_rng(0)
view = dict(noise=0.2, image_size=(640, 480), rng=rng)
pairs = [synthetic_pair(K, *motion_about("xy", [10, -15], [1.0, 0.2, 0.1]), 60, **view),
         synthetic_pair(K, *motion_about("yz", [12, 8], [-0.3, 1.0, 0.2]), 60, **view)]
cal = calibrate(pairs, method="pascal", image_size=(640, 480))
print("K =", np.round(cal.K, 1).tolist(), "degenerate:", cal.degenerate)
assert not cal.degenerate and np.allclose(cal.K, K, rtol=0.02, atol=3.0)
