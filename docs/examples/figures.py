"""Worked example: the figures (docs/scale.md#figures); needs matplotlib. Writes PNGs into the
current directory (``--plot`` on ``invpose align``, ``invariants`` and ``batch`` draws the same).
"""

import numpy as np

import invpose
from invpose import datasets
from invpose.objects3d.invariants import compute_invariants
from invpose.plot import plot_alignment, plot_invariants
from invpose.rotations import random_rotoreflection

a = datasets.sample_mesh()
b = a.copy()
T = np.eye(4)
T[:3, :3], T[:3, 3] = random_rotoreflection(np.random.default_rng(3)), [3.0, -1.0, 2.0]
b.apply_transform(T)
# before / after with normal frames
print(plot_alignment(a, b, "align_mesh.png", allow_reflection=True))

va = datasets.sample_volume(shape=(40, 40, 40))
R = random_rotoreflection(np.random.default_rng(4))
c = datasets.volume_center(va.shape)
vb = datasets.rotoreflected_volume(va, R, c - R @ c + [2.0, -3.0, 1.0])
print(plot_alignment(va, vb, "align_volume.png", alignment=invpose.align(va, vb, allow_reflection=True)))  # mid-slices

inv = compute_invariants(a, 6, reflection_invariant=True, scale_invariant=True)
print(plot_invariants(inv, "invariants.png", title="sample mesh: O(3) invariants, scale-invariant"))
