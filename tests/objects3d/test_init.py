"""``align(..., init=...)``: the start pose from a transform (issue 23)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import invpose
from invpose.datasets import GaussianBlobs, sample_points
from invpose.errors import InputError
from invpose.io._transforms import write_transform
from invpose.rotations import angle_between


def _rot(rotvec) -> np.ndarray:
    return Rotation.from_rotvec(rotvec).as_matrix()


@pytest.fixture(scope="module")
def points():
    pts, _ = sample_points(n=500)
    r, t = _rot([0.3, -0.5, 0.4]), np.array([1.0, 2.0, -3.0])
    return pts, pts @ r.T + t, r, t


def test_init_forms_and_the_check_against_the_moment_pose(points):
    a, b, r, t = points
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r @ _rot([0.0, 0.0, np.radians(3.0)]), t
    near = invpose.align(a, b, init=m)
    assert angle_between(near.rotation, r) < 1e-6  # the moments decide; init does not move the pose
    assert abs(near.refine["init"]["rotation_deg"] - 3.0) < 1e-6
    assert not any("init pose" in w for w in near.warnings)
    far = invpose.align(a, b, init=(r @ _rot([0.0, np.radians(45.0), 0.0]), t))
    assert abs(far.refine["init"]["rotation_deg"] - 45.0) < 1e-6 and any("init pose" in w for w in far.warnings)
    again = invpose.align(a, b, init=near)  # an Alignment
    assert again.refine["init"]["rotation_deg"] < 1e-6
    scaled = invpose.align(a, b, init=np.diag([1.1, 1.0, 1.0, 1.0]) @ near.matrix4)
    assert any("not rigid" in w for w in scaled.warnings)
    assert invpose.align(a, b).grids is None  # point sets: no image grids


def test_bad_init(points, tmp_path):
    a, b, r, t = points
    with pytest.raises(InputError, match="rotoreflection"):
        invpose.align(a, b, init=(r @ np.diag([1.0, 1.0, -1.0]), t))
    fsl = tmp_path / "b_to_a.mat"
    fsl.write_text("1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n")
    with pytest.raises(InputError, match="both volumes"):
        invpose.align(a, b, init=fsl)  # FSL needs the grids of two volumes
    with pytest.raises(InputError, match="4x4"):
        invpose.align(a, b, init=np.eye(3))


def test_init_is_a_start_of_the_intensity_finish(tmp_path):
    """Two volumes, refine="intensity", init a file 4 deg off the truth: the finish reaches the truth,
    from both starts (init and moment pose), and the result carries both grids."""
    pytest.importorskip("SimpleITK")
    rng = np.random.default_rng(0)
    rots = Rotation.random(8, random_state=1).as_matrix()
    sig = rng.uniform(4.0, 10.0, (8, 3))
    blobs = GaussianBlobs(rng.uniform(-22, 22, (8, 3)), np.einsum("kij,kj,klj->kil", rots, sig**2, rots),
                          rng.uniform(0.3, 1.0, 8))
    axis = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    r_true, t_true = _rot(np.radians(30) * axis), [3.0, -2.0, 1.0]
    aff = np.diag([2.0, 2.0, 2.0, 1.0])
    aff[:3, 3] = -47.0
    a = blobs.sample((48, 48, 48), aff, np.float32)
    b = blobs.moved(r_true, np.array(t_true)).sample((48, 48, 48), aff, np.float32)
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r_true @ _rot([np.radians(4.0), 0.0, 0.0]), t_true
    init = write_transform(tmp_path / "init.tfm", m, reference=a, moving=b)
    res = invpose.align(a, b, refine="intensity", init=init)
    assert angle_between(res.rotation, r_true) < 0.3 and "intensity" in res.method
    assert abs(res.refine["init"]["rotation_deg"] - 4.0) < 0.5
    assert res.grids is not None and np.allclose(res.grids[1].affine, b.affine) and res.grids[0].shape == (48, 48, 48)
