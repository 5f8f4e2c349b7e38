"""Worked example: volumes in files (NIfTI with an affine, .npy, TIFF stacks) and their alignment
(docs/io.md, docs/conventions.md). Writes its files into the current directory.
"""

import nibabel
import numpy as np
import tifffile

import invpose
from invpose import datasets, io
from invpose.rotations import angle_between, random_rotoreflection

vol = datasets.sample_volume(shape=(48, 48, 48))             # a smooth asymmetric density, identity affine
affine = np.diag([0.8, 0.8, 1.2, 1.0])                        # 0.8 x 0.8 x 1.2 mm voxels ...
affine[:3, 3] = [-20.0, 10.0, 5.0]                            # ... and an origin, in mm
nibabel.save(nibabel.Nifti1Image(np.asarray(vol.data, np.float32), affine), "head.nii")
np.save("head.npy", np.asarray(vol.data, np.float32))
tifffile.imwrite("head.tif", np.asarray(vol.data, np.float32))  # pages = axis 0

nii, npy, tif = io.load("head.nii"), io.load("head.npy", spacing=(0.8, 0.8, 1.2)), io.load("head.tif")
assert np.allclose(nii.affine, affine)                         # NIfTI: world = affine @ (i, j, k, 1)
# NIfTI/TIFF are scanner files: a background model is on by default (Otsu level of the volume's own
# histogram, voxels weighted by max(v - level, 0)); computed .npy arrays use raw values unless asked.
c_nii = invpose.pose(nii).translation                          # centroid, mm
c_npy = invpose.pose(npy, background="auto").translation       # the same grid without the origin
assert np.allclose(c_nii, c_npy + affine[:3, 3], atol=1e-6)
# TIFF: world (x, y, z) = (column, row, page): the index axes reversed
c_tif, c_idx = invpose.pose(tif).translation, invpose.pose(vol, background="auto").translation
assert np.allclose(c_tif, c_idx[::-1], atol=1e-6)

# A resampled (trilinear) rotoreflected copy, aligned without correspondences.
R = random_rotoreflection(np.random.default_rng(1))
centre = datasets.volume_center(vol.shape)
moved = datasets.rotoreflected_volume(vol, R, centre - R @ centre)
res = invpose.align(vol, moved, allow_reflection=True)
print(f"volume align: {angle_between(R, res.rotation):.3f} deg off (resampled copy), method {res.method}")
assert angle_between(R, res.rotation) < 0.5
