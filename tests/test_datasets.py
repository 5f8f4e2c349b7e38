"""The built-in sample objects: deterministic, watertight, asymmetric, and exactly isotropic variants.

Moments here are computed independently of invpose (exact tetrahedron integrals for meshes, plain sums
for points and voxels), and the asymmetry is proven from the third-order central moment tensor ``T``:
from ``T`` alone build the covariant vectors ``v = T_ijj``, ``w = T(v, v)``, ``z = T(v, w)``,
``y = T(w, w)``. Any orthogonal ``Q`` that leaves the object (hence ``T``) unchanged fixes them all, so if
three of them are linearly independent, ``Q = I``: no rotational or mirror symmetry at all.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import trimesh

from invpose import datasets
from invpose.density import Volume
from invpose.errors import InputError
from invpose.rotations import random_rotoreflection

# beta! of the corner multiplicities, for int l_m l_n l_p over a simplex = 6 V beta! / 6!
_W3 = np.array(
    [[[{1: 6.0, 2: 2.0, 3: 1.0}[len({m, n, p})] for p in range(3)] for n in range(3)] for m in range(3)]
)


def mesh_moments(vertices: np.ndarray, faces: np.ndarray) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """Exact volume, centroid (3,), covariance (3, 3) and third central moments / volume (3, 3, 3).

    Signed tetrahedra (origin, a, b, c): int x x^T = V/20 (sum v v^T + s s^T) with s = a + b + c, and
    int x_i x_j x_k = V/120 sum_{m,n,p} beta!(m,n,p) a_m,i a_n,j a_p,k over the three corners.
    """
    tri = vertices[faces]
    vol = np.linalg.det(tri) / 6.0
    mass = vol.sum()
    centre = (vol[:, None] * tri.sum(axis=1) / 4.0).sum(axis=0) / mass
    tri = tri - centre
    vol = np.linalg.det(tri) / 6.0
    s = tri.sum(axis=1)
    second = (np.einsum("f,fmi,fmj->ij", vol, tri, tri) + np.einsum("f,fi,fj->ij", vol, s, s)) / 20.0
    third = np.einsum("f,mnp,fmi,fnj,fpk->ijk", vol, _W3, tri, tri, tri, optimize=True) / 120.0
    return float(mass), centre, second / mass, third / mass


def weighted_moments(x: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    mean = w @ x / w.sum()
    d = x - mean
    cov = (d * w[:, None]).T @ d / w.sum()
    third = np.einsum("n,ni,nj,nk->ijk", w, d, d, d, optimize=True) / w.sum()
    return mean, cov, third


def volume_moments(vol: Volume) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in vol.shape], indexing="ij"), axis=-1).reshape(-1, 3)
    x = idx @ vol.affine[:3, :3].T + vol.affine[:3, 3]
    return weighted_moments(x, np.asarray(vol.data, dtype=float).reshape(-1))


def chirality(third: np.ndarray) -> float:
    """Largest |det| of three unit covariant vectors of T (> 0: no orthogonal symmetry of T)."""
    v = np.einsum("ijj->i", third)
    w = np.einsum("ijk,j,k->i", third, v, v)
    z = np.einsum("ijk,j,k->i", third, v, w)
    y = np.einsum("ijk,j,k->i", third, w, w)
    units = [a / np.linalg.norm(a) for a in (v, w, z, y)]
    return max(abs(np.linalg.det(np.stack(c))) for c in itertools.combinations(units, 3))


def transformed(third: np.ndarray, q: np.ndarray) -> np.ndarray:
    return np.einsum("ia,jb,kc,abc->ijk", q, q, q, third)


def principal_symmetry_residuals(cov: np.ndarray, third: np.ndarray) -> list[float]:
    """||Q T - T|| / ||T|| for the only candidate symmetries of distinct inertia eigenvalues.

    Those are the mirrors at the principal planes, the half-turns about the principal axes and the
    point inversion (all diagonal +-1 in the principal frame).
    """
    _, axes = np.linalg.eigh(cov)
    out = []
    for signs in itertools.product((1.0, -1.0), repeat=3):
        if signs == (1.0, 1.0, 1.0):
            continue
        q = axes @ np.diag(signs) @ axes.T
        out.append(float(np.linalg.norm(transformed(third, q) - third) / np.linalg.norm(third)))
    return out


def test_mesh_moment_helper_is_exact_on_a_box():
    a, b, c = 1.0, 2.0, 3.0
    box = trimesh.creation.box(extents=(a, b, c))
    box.apply_translation([0.7, -0.2, 1.5])
    mass, centre, cov, third = mesh_moments(box.vertices, box.faces)
    assert mass == pytest.approx(a * b * c, rel=1e-14)
    np.testing.assert_allclose(centre, [0.7, -0.2, 1.5], atol=1e-14)
    np.testing.assert_allclose(cov, np.diag([a * a, b * b, c * c]) / 12.0, atol=1e-14)
    np.testing.assert_allclose(third, 0.0, atol=1e-14)  # centrally symmetric
    # an off-centre corner tetrahedron: int_T x^3 and int_T xyz over the unit corner simplex
    tet = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    vol = np.linalg.det(tet.vertices[tet.faces]) / 6.0
    raw3 = np.einsum("f,mnp,fmi,fnj,fpk->ijk", vol, _W3, tet.vertices[tet.faces], tet.vertices[tet.faces],
                     tet.vertices[tet.faces]) / 120.0
    assert raw3[0, 0, 0] == pytest.approx(6.0 / 720.0, rel=1e-13)  # 3! / 6!
    assert raw3[0, 1, 2] == pytest.approx(1.0 / 720.0, rel=1e-13)
    assert raw3[0, 0, 1] == pytest.approx(2.0 / 720.0, rel=1e-13)


@pytest.mark.parametrize("kind", ["asymmetric", "isotropic"])
def test_sample_mesh_is_deterministic_watertight_and_centred(kind):
    a, b = datasets.sample_mesh(kind), datasets.sample_mesh(kind)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.faces, b.faces)
    assert a.is_watertight and a.is_winding_consistent
    mass, centre, _, _ = mesh_moments(a.vertices, a.faces)
    assert mass > 1.0  # outward oriented
    np.testing.assert_allclose(centre, 0.0, atol=1e-13)


def test_sample_mesh_is_asymmetric():
    m = datasets.sample_mesh("asymmetric")
    _, _, cov, third = mesh_moments(m.vertices, m.faces)
    ev = np.linalg.eigvalsh(cov)
    assert np.min(np.diff(ev)) / ev[-1] > 0.15  # measured 0.23
    assert chirality(third) > 0.3  # measured 0.77
    assert min(principal_symmetry_residuals(cov, third)) > 0.3
    assert np.linalg.norm(third) / ev[-1] ** 1.5 > 0.1


def test_isotropic_sample_mesh_is_exactly_isotropic_and_still_chiral():
    iso = datasets.sample_mesh("isotropic")
    asym = datasets.sample_mesh("asymmetric")
    mass, _, cov, third = mesh_moments(iso.vertices, iso.faces)
    ev = np.linalg.eigvalsh(cov)
    assert (ev[-1] - ev[0]) / ev[-1] < 1e-12
    np.testing.assert_allclose(cov, ev.mean() * np.eye(3), atol=1e-12 * ev.mean())
    assert mass == pytest.approx(mesh_moments(asym.vertices, asym.faces)[0], rel=1e-12)  # det A = 1
    assert chirality(third) > 0.2  # measured 0.39
    # not equal to its own mirror image nor to a rotated copy, at random orthogonal maps
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = random_rotoreflection(rng)
        assert np.linalg.norm(transformed(third, q) - third) / np.linalg.norm(third) > 0.05


@pytest.mark.parametrize("kind", ["asymmetric", "isotropic"])
def test_sample_points_deterministic_weighted_and_centred(kind):
    p1, w1 = datasets.sample_points(kind, n=500, seed=4)
    p2, w2 = datasets.sample_points(kind, n=500, seed=4)
    p3, _ = datasets.sample_points(kind, n=500, seed=5)
    np.testing.assert_array_equal(p1, p2)
    np.testing.assert_array_equal(w1, w2)
    assert not np.allclose(p1, p3)
    assert p1.shape == (500, 3) and w1.shape == (500,)
    assert np.all(w1 >= 0.5) and np.all(w1 < 1.5)
    mean, cov, third = weighted_moments(p1, w1)
    np.testing.assert_allclose(mean, 0.0, atol=1e-13)
    ev = np.linalg.eigvalsh(cov)
    if kind == "isotropic":
        assert (ev[-1] - ev[0]) / ev[-1] < 1e-12
    else:
        assert np.min(np.diff(ev)) / ev[-1] > 0.15


@pytest.mark.parametrize("kind", ["asymmetric", "isotropic"])
def test_sample_points_default_is_chiral(kind):
    p, w = datasets.sample_points(kind)
    assert p.shape == (2000, 3)
    _, cov, third = weighted_moments(p, w)
    assert chirality(third) > 0.2  # measured 0.62 / 0.44
    if kind == "asymmetric":
        assert min(principal_symmetry_residuals(cov, third)) > 0.3


@pytest.mark.parametrize("kind", ["asymmetric", "isotropic"])
def test_sample_volume_deterministic_inside_the_grid_and_centred(kind):
    v1 = datasets.sample_volume(kind)
    v2 = datasets.sample_volume(kind)
    np.testing.assert_array_equal(v1.data, v2.data)
    assert v1.shape == (64, 64, 64) and v1.data.dtype == np.float64
    np.testing.assert_array_equal(v1.affine, np.eye(4))
    peak = v1.data.max()
    for axis in range(3):  # margin: the density on every face of the grid is negligible
        assert np.take(v1.data, [0, -1], axis=axis).max() < 1e-12 * peak
    mean, cov, third = volume_moments(v1)
    np.testing.assert_allclose(mean, [31.5, 31.5, 31.5], atol=1e-9)
    blobs = datasets.sample_blobs(kind)
    np.testing.assert_allclose(cov, blobs.covariance, rtol=0, atol=1e-10 * np.abs(cov).max())
    ev = np.linalg.eigvalsh(cov)
    if kind == "isotropic":
        assert (ev[-1] - ev[0]) / ev[-1] < 1e-10  # sampling of blobs >= 1.5 voxels wide is exact
    else:
        assert np.min(np.diff(ev)) / ev[-1] > 0.15
        assert min(principal_symmetry_residuals(cov, third)) > 0.3
    assert chirality(third) > 0.3  # measured 0.62 / 0.55


def test_sample_volume_spacing_dtype_and_blob_mass():
    v = datasets.sample_volume("asymmetric", shape=(48, 40, 36), spacing=(0.5, 1.0, 2.0), dtype=np.float32)
    assert v.data.dtype == np.float32 and v.shape == (48, 40, 36)
    np.testing.assert_array_equal(v.affine, np.diag([0.5, 1.0, 2.0, 1.0]))
    blobs = datasets.sample_blobs("asymmetric", (48, 40, 36), (0.5, 1.0, 2.0))
    voxel = 0.5 * 1.0 * 2.0
    assert float(v.data.sum(dtype=np.float64)) * voxel == pytest.approx(blobs.masses.sum(), rel=1e-6)
    np.testing.assert_allclose(volume_moments(v)[0], datasets.volume_center((48, 40, 36), v.affine), atol=1e-4)


def test_rotoreflected_function_is_exact():
    rng = np.random.default_rng(11)
    shape = (64, 64, 64)  # blobs >= 1.5 voxels wide: voxel sums equal the integrals
    blobs = datasets.sample_blobs("asymmetric", shape)
    c = datasets.volume_center(shape)
    for reflection in (False, True):
        r = random_rotoreflection(rng, reflection=reflection)
        t = c - r @ c + np.array([0.7, -0.4, 0.25])
        moved = datasets.rotoreflected_volume(blobs, r, t, shape)
        # two independent routes: f evaluated at R^T (x - t), and the blobs' parameters transformed
        np.testing.assert_allclose(moved.data, blobs.moved(r, t).sample(shape).data, atol=1e-12)
        m1, c1, _ = volume_moments(moved)
        np.testing.assert_allclose(m1, r @ blobs.mean + t, atol=1e-9)
        np.testing.assert_allclose(c1, r @ blobs.covariance @ r.T, atol=1e-10 * np.abs(c1).max())


@pytest.mark.parametrize("order, tol", [(1, 0.08), (3, 0.01)])  # measured 0.051, 0.0018
def test_rotoreflected_volume_resamples_a_sampled_array(order, tol):
    rng = np.random.default_rng(5)
    shape = (64, 64, 64)
    blobs = datasets.sample_blobs("asymmetric", shape)
    src = blobs.sample(shape)
    c = datasets.volume_center(shape)
    r = random_rotoreflection(rng, reflection=True)
    t = c - r @ c + np.array([1.0, 0.5, -0.5])
    resampled = datasets.rotoreflected_volume(src, r, t, order=order)
    exact = datasets.rotoreflected_volume(blobs, r, t, shape)
    assert resampled.data.min() >= 0.0
    assert np.linalg.norm(resampled.data - exact.data) / np.linalg.norm(exact.data) < tol
    np.testing.assert_allclose(volume_moments(resampled)[0], volume_moments(exact)[0], atol=0.05)


def test_rotoreflected_volume_identity_and_plain_arrays():
    src = datasets.sample_volume("asymmetric", shape=(24, 24, 24))
    same = datasets.rotoreflected_volume(src.data, np.eye(3), np.zeros(3))
    np.testing.assert_allclose(same.data, src.data, atol=1e-14)
    shifted = datasets.rotoreflected_volume(src, np.eye(3), np.array([2.0, 0.0, 0.0]), order=1)
    np.testing.assert_allclose(shifted.data[2:], src.data[:-2], atol=1e-14)  # x -> f(x - t)


def test_bad_arguments_raise_input_error():
    with pytest.raises(InputError):
        datasets.sample_mesh("round")
    with pytest.raises(InputError):
        datasets.sample_points(n=3)
    with pytest.raises(InputError):
        datasets.sample_volume(shape=(64, 64))
    blobs = datasets.sample_blobs("asymmetric", (16, 16, 16))
    with pytest.raises(InputError):
        datasets.rotoreflected_volume(blobs, np.eye(3), np.zeros(3))  # a function needs a shape
    with pytest.raises(InputError):
        datasets.rotoreflected_volume(blobs, 2.0 * np.eye(3), np.zeros(3), (16, 16, 16))
    with pytest.raises(InputError):
        datasets.whitening_map(np.diag([1.0, 1.0, 0.0]))


def test_whitening_map_is_volume_preserving():
    rng = np.random.default_rng(2)
    m = rng.standard_normal((3, 3))
    s = m @ m.T + 0.1 * np.eye(3)
    a = datasets.whitening_map(s)
    assert np.linalg.det(a) == pytest.approx(1.0, rel=1e-12)
    np.testing.assert_allclose(a @ s @ a.T, np.linalg.det(s) ** (1 / 3) * np.eye(3), atol=1e-12 * np.abs(s).max())
