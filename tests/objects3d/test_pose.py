"""Pose (Canterakis (1995), Sec. 5-6 and principal axes): exact recovery on exact data, degeneracies reported."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
import trimesh
from hypothesis import given, settings, strategies as st

import invpose
from invpose.objects3d.canterakis import canterakis_from_moments
from invpose.objects3d import object_moments, object_moments_from_geometric
from invpose.objects3d.pose import pose_from_moments
from invpose.rotations import angle_between, random_rotoreflection
from helpers import naive_point_moments


def _cloud(rng: np.random.Generator, n: int = 40) -> tuple[np.ndarray, np.ndarray]:
    return rng.normal(size=(n, 3)) * [3.0, 2.0, 1.0] + rng.normal(size=3), rng.random(n) + 0.1


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), reflect=st.booleans(), method=st.sampled_from(["canterakis", "principal"]))
def test_pose_is_equivariant_on_point_sets(seed, reflect, method):
    """pose(Q x + t) = (Q R, Q c + t): the relative rotation is recovered to 1e-6 degrees."""
    rng = np.random.default_rng(seed)
    X, w = _cloud(rng)
    Q = random_rotoreflection(rng, reflect)
    t = rng.normal(size=3) * 5
    p = invpose.pose(X, weights=w, method=method, allow_reflection=True)
    q = invpose.pose(X @ Q.T + t, weights=w, method=method, allow_reflection=True)
    assert not p.degenerate and not q.degenerate
    assert angle_between(q.rotation, Q @ p.rotation) < 1e-6
    assert np.allclose(q.translation, Q @ p.translation + t, atol=1e-10)
    assert q.reflection == (np.linalg.det(Q @ p.rotation) < 0)


def test_canterakis_normal_form_conditions(rng):
    """The normal object has hat F_31 = C (1, 0, -1) (psi = phi = 0, Sec. 5.1)."""
    X, w = _cloud(rng)
    moms = object_moments_from_geometric(naive_point_moments(X, w, 3))
    res = canterakis_from_moments(moms.central)
    Xn = (X - moms.centroid) @ res.rotation  # R^-1 x for orthogonal R
    F31 = invpose.spherical_moments(naive_point_moments(Xn, w, 3), 3, 1)
    assert abs(F31[1]) < 1e-12 * abs(F31[0])
    assert abs(F31[0].imag) < 1e-12 * abs(F31[0]) and F31[0].real > 0
    assert np.isclose(F31[2], -F31[0], rtol=1e-12)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_lambda_near_one_is_prerotated_and_exact(rng, sign):
    """Dipole along +-z (lambda = +-1, mu = 0): the fixed pre-rotation keeps the answer exact."""
    X, w = _cloud(rng)
    X = X - np.average(X, axis=0, weights=w)
    d = (w * np.sum(X**2, axis=1)) @ X  # the third-order dipole, proportional to hat F_31
    z = np.array([0.0, 0.0, sign])
    v = np.cross(d / np.linalg.norm(d), z)
    ang = np.arccos(np.clip(d @ z / np.linalg.norm(d), -1, 1))
    A = Rotation.from_rotvec(v / np.linalg.norm(v) * ang).as_matrix()
    Xz = X @ A.T
    mz = object_moments_from_geometric(naive_point_moments(Xz, w, 4))
    res = canterakis_from_moments(mz.central)
    assert res.pre_rotated and abs(abs(res.lam) - 1) < 1e-12
    Q = random_rotoreflection(rng, False)
    mq = object_moments_from_geometric(naive_point_moments(Xz @ Q.T, w, 4))
    rq = canterakis_from_moments(mq.central)
    assert angle_between(rq.rotation, Q @ res.rotation) < 1e-8


def test_centrally_symmetric_object_is_degenerate():
    box = trimesh.creation.box(extents=(3.0, 2.0, 1.0))
    p = invpose.pose(box)
    assert p.degenerate and "symmetric" in p.reason
    assert p.conditioning < 1e-7


def test_mirror_symmetric_object_is_determined_rigidly(rng):
    """An object with a mirror plane: parity undetermined (Im I_33^2 = 0) with allow_reflection; the
    default (rigid) pose is well determined."""
    X, w = _cloud(rng, 30)
    X = np.vstack([X, X * [1, -1, 1]])  # mirror at the x-z plane
    w = np.concatenate([w, w])
    Q = random_rotoreflection(rng, False)
    p = invpose.pose(X @ Q.T, weights=w, method="canterakis", allow_reflection=True)
    assert p.degenerate and "mirror" in p.reason
    q = invpose.pose(X @ Q.T, weights=w, method="canterakis")
    assert not q.degenerate and np.linalg.det(q.rotation) > 0


def test_sphere_mesh_is_degenerate(mesh_dir):
    p = invpose.pose(trimesh.load(mesh_dir / "unit_sphere.STL"), mode="solid")
    assert p.degenerate


def test_isotropic_inertia_principal_axes_fail_canterakis_exact(rng):
    """A mesh whitened to isotropic inertia: principal axes are undefined, Canterakis is exact."""
    from invpose import datasets

    mesh = datasets.sample_mesh("isotropic")
    assert invpose.pose(mesh, method="principal").degenerate
    auto = invpose.pose(mesh, allow_reflection=True)
    assert auto.method == "canterakis" and not auto.degenerate
    Q = random_rotoreflection(rng, True)
    T = np.eye(4)
    T[:3, :3] = Q
    moved = mesh.copy()
    moved.apply_transform(T)
    assert angle_between(invpose.pose(moved, allow_reflection=True).rotation, Q @ auto.rotation) < 1e-6


def test_proper_only_never_reflects(rng):
    X, w = _cloud(rng)
    for _ in range(5):
        Q = random_rotoreflection(rng, True)
        assert np.linalg.det(invpose.pose(X @ Q.T, weights=w, proper_only=True).rotation) > 0
        assert np.linalg.det(invpose.pose(X @ Q.T, weights=w).rotation) > 0


def test_pose_reports_path_and_details(rng):
    X, w = _cloud(rng)
    p = pose_from_moments(object_moments(X, weights=w))
    assert p.method in ("principal", "canterakis")
    assert p.conditioning > 0 and p.details
