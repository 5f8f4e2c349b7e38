"""Worked example: moments, pose, complete invariants and alignment of 3-D objects (docs/objects3d.md).

Run: ``python docs/examples/objects3d_align.py`` (the tests run it too).
"""

import numpy as np

import invpose
from invpose import datasets
from invpose.moments.geometric import translate_moments
from invpose.rotations import angle_between, random_rotoreflection

# A built-in asymmetric solid and a rotoreflected, moved copy: x_b = R x_a + t.
a = datasets.sample_mesh()
R = random_rotoreflection(np.random.default_rng(0), reflection=True)
t = np.array([2.0, -1.0, 0.5])
b = a.copy()
T = np.eye(4)
T[:3, :3], T[:3, 3] = R, t
b.apply_transform(T)

# Geometric moments M[p, q, r] in world coordinates; moving the object shifts them exactly.
M = invpose.geometric_moments(a, order=3)
shifted = invpose.geometric_moments(a.copy().apply_translation(t), order=3)
assert np.allclose(translate_moments(M, t), shifted, rtol=1e-10, atol=1e-12)

# The pose carries the normal form onto the object: x = pose.rotation @ x_normal + pose.translation.
pa, pb = invpose.pose(a, allow_reflection=True), invpose.pose(b, allow_reflection=True)
assert not pa.degenerate and np.allclose(pb.translation, R @ pa.translation + t)

# Alignment without correspondences: rigid by default (a warning says the mirror fits better);
# allow_reflection=True recovers the rotoreflection (R, t).
assert any("mirrored" in w for w in invpose.align(a, b).warnings)
res = invpose.align(a, b, allow_reflection=True)
print(f"align: {res.method}, rotation error {angle_between(R, res.rotation):.2e} deg, reflection {res.reflection}")
assert angle_between(R, res.rotation) < 1e-6 and res.reflection and np.allclose(res.translation, t, atol=1e-9)

# Complete O(3) invariants: equal for the mirrored copy, different for another object.
ia = invpose.invariants(a, order=5, reflection_invariant=True)
ib = invpose.invariants(b, order=5, reflection_invariant=True)
ic = invpose.invariants(datasets.sample_mesh("isotropic"), order=5, reflection_invariant=True)
assert np.allclose(ia, ib, rtol=1e-9, atol=1e-12) and not np.allclose(ia, ic, rtol=1e-3)
print(f"invariants: {len(ia)} numbers, |a - b| = {np.linalg.norm(ia - ib):.1e}, "
      f"|a - c| = {np.linalg.norm(ia - ic):.2f}")
