"""Each kind of scan pair the default must handle, on a cartoon head (``helpers.phantom``: three ellipsoids,
Rician noise):
a background ring, an object that fills its field of view, a T2-like contrast, a bias field and
1.5 x 1.5 x 4.5 mm voxels; moved by 40, 120 and 175 deg. The bounds are the measured errors with a
margin (docs/objects3d.md); a pose further off must not leave with exit 0."""

from __future__ import annotations

from pathlib import Path

import nibabel
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import invpose
from invpose.rotations import angle_between

from helpers import phantom

C = np.array([39.0, 39.0, 39.0])  # the phantom's centre, mm
AXIS = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])


def _grid(shape: tuple[int, ...], affine: np.ndarray) -> np.ndarray:
    ijk = np.stack(np.indices(shape, dtype=float), -1)
    return ijk @ affine[:3, :3].T + affine[:3, 3]


def _centred(shape: tuple[int, ...], voxel, centre: np.ndarray) -> np.ndarray:
    aff = np.diag([*np.broadcast_to(np.asarray(voxel, float), (3,)), 1.0])
    aff[:3, 3] = centre - aff[:3, :3] @ (np.array(shape) - 1) / 2
    return aff


def _rician(x: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    return np.hypot(x + rng.normal(0, sigma, x.shape), rng.normal(0, sigma, x.shape)).astype(np.float32)


def make_pair(folder: Path, kind: str, deg: float, seed: int = 3) -> tuple[Path, Path, np.ndarray, np.ndarray]:
    """A (2 mm) and B, the head moved by ``deg`` about an oblique axis, as NIfTI scans."""
    rng = np.random.default_rng(seed)
    R = Rotation.from_rotvec(np.radians(deg) * AXIS).as_matrix()
    t = C - R @ C + np.array([6.0, -4.0, 3.0])
    shape_a, aff_a = (40, 40, 40), np.diag([2.0, 2.0, 2.0, 1.0])
    vox = (1.5, 1.5, 4.5) if kind == "aniso" else (2.5, 2.5, 2.5)
    shape_b = tuple(int(e / v) for e, v in zip((100.0, 80.0, 80.0), vox))
    if kind == "fill":  # each grid the head's bounding box: tissue on every face, no background ring
        shape_a, aff_a = (27, 21, 17), _centred((27, 21, 17), 2.0, C)
        shape_b = (21, 17, 13)
    aff_b = _centred(shape_b, vox, R @ C + t)
    a = phantom(_grid(shape_a, aff_a))
    xb = _grid(shape_b, aff_b)
    b = phantom((xb - t) @ R)  # b(x) = a(R^T (x - t))
    if kind == "t2":  # bright becomes dark inside the head, not linearly
        b = np.where(b > 0.05, 1.3 - np.sqrt(np.clip(b, 0, None)), 0.0)
    if kind == "bias":  # 0.6 .. 1.4 across the head in x
        b = b * (1 + 0.4 * np.clip((xb[..., 0] - (R @ C + t)[0]) / 30.0, -1, 1))
    pa, pb = folder / f"{kind}_{deg:g}_a.nii.gz", folder / f"{kind}_{deg:g}_b.nii.gz"
    nibabel.save(nibabel.Nifti1Image(_rician(a, 0.03, rng), aff_a), pa)
    nibabel.save(nibabel.Nifti1Image(_rician(b, 0.03, rng), aff_b), pb)
    return pa, pb, R, t


#: kind -> (max rotation error deg, max error at the centre mm) with exit 0
BOUNDS = {"ring": (1.5, 1.0), "aniso": (1.5, 1.0), "bias": (3.0, 3.0), "t2": (5.0, 2.0), "fill": (1.5, 1.0)}


@pytest.mark.parametrize("deg", [40.0, 120.0, 175.0])
@pytest.mark.parametrize("kind", list(BOUNDS))
def test_each_kind_of_pair_aligns_by_default(tmp_path, kind, deg):
    pa, pb, R, t = make_pair(tmp_path, kind, deg)
    res = invpose.align(str(pa), str(pb))
    err = angle_between(res.rotation, R)
    mm = float(np.linalg.norm(res.rotation @ C + res.translation - (R @ C + t)))
    max_deg, max_mm = BOUNDS[kind]
    if kind == "fill" and res.degenerate:
        # two tight crops: the field-of-view iteration may not settle; then it says so (exit 3), and the
        # pose it reports is still near the truth
        assert "field-of-view" in res.reason or "field of view" in res.reason, res.reason
    else:
        assert not res.degenerate, res.reason
    assert err < max_deg and mm < max_mm, (err, mm, res.method)


@pytest.mark.parametrize("seed", range(4))
def test_a_t2_like_pair_is_never_a_confident_twin(tmp_path, seed):
    """Before: at 120 deg the intensity frames of a T2-like copy and of the T1 share no axis, and the
    verification confirmed a pose 174 deg off (exit 0). Now the supports' axes give candidates, and the
    images choose among them (measured over 6 noise draws: 0.7-9.7 deg; --refine intensity finishes)."""
    pa, pb, R, t = make_pair(tmp_path, "t2", 120.0, seed=seed)
    res = invpose.align(str(pa), str(pb))
    assert res.degenerate or angle_between(res.rotation, R) < 12.0, (angle_between(res.rotation, R), res.method)
    assert res.verification["density"] in ("intensity", "support")
