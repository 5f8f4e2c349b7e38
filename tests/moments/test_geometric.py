"""Geometric moments: closed forms, independent reference computations, exact transformation laws."""

from __future__ import annotations

import itertools
from math import gamma

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from invpose.density import Mesh, Volume
from invpose.errors import InputError
from invpose.moments._volume import block_index_moments, volume_index_moments
from invpose.moments.geometric import (
    central_moments,
    centroid,
    geometric_moments,
    image_moments,
    linear_transform_moments,
    translate_moments,
)


def assert_moments_close(a: np.ndarray, b: np.ndarray, rtol: float) -> None:
    """Equal degree by degree, relative to the largest moment of that degree in ``b`` or, where that
    is smaller (odd central moments), to ``mass * size^n`` with ``size^2 = max |b_2| / mass``."""
    assert a.shape == b.shape and a.dtype == np.float64
    p, q, r = np.indices(a.shape)
    deg = p + q + r
    assert np.all(a[deg > a.shape[0] - 1] == 0)
    mass = abs(b[0, 0, 0])
    size = np.sqrt(np.abs(b[deg == 2]).max() / mass) if a.shape[0] > 2 and mass > 0 else 0.0
    for n in range(a.shape[0]):
        sel = deg == n
        scale = max(np.abs(b[sel]).max(), mass * size**n)
        err = np.abs(a[sel] - b[sel]).max()
        assert err <= rtol * scale + 1e-300, f"degree {n}: error {err:.3g}, scale {scale:.3g}"


def brute_points(P: np.ndarray, w: np.ndarray, order: int) -> np.ndarray:
    M = np.zeros((order + 1,) * 3)
    for p in range(order + 1):
        for q in range(order + 1 - p):
            for r in range(order + 1 - p - q):
                M[p, q, r] = np.sum(w * P[:, 0] ** p * P[:, 1] ** q * P[:, 2] ** r)
    return M


def box_moments(lo, hi, order: int) -> np.ndarray:
    """Closed form for the solid box [lo, hi] (unit density)."""
    k = np.arange(order + 1)
    f = [(hi[a] ** (k + 1) - lo[a] ** (k + 1)) / (k + 1) for a in range(3)]
    M = np.einsum("p,q,r->pqr", *f)
    p, q, r = np.indices(M.shape)
    M[p + q + r > order] = 0
    return M


def ball_moment(alpha) -> float:
    """int over the unit ball of x^a (zero unless all exponents are even)."""
    if any(a % 2 for a in alpha):
        return 0.0
    n = sum(alpha)
    sphere = 2 * np.prod([gamma((a + 1) / 2) for a in alpha]) / gamma((n + 3) / 2)
    return sphere / (n + 3)


def random_orthogonal(rng: np.random.Generator, reflect: bool) -> np.ndarray:
    R = Rotation.random(random_state=rng).as_matrix()
    return R @ np.diag([1, 1, -1]) if reflect else R


def transformed_mesh(mesh: trimesh.Trimesh, A: np.ndarray, t: np.ndarray) -> trimesh.Trimesh:
    faces = mesh.faces if np.linalg.det(A) > 0 else mesh.faces[:, ::-1]
    return trimesh.Trimesh(mesh.vertices @ A.T + t, faces, process=False)


# --------------------------------------------------------------------------- point sets, transforms


def test_points_match_brute_force(rng):
    P = rng.normal(size=(200, 3)) * [1, 2, 0.5] + [3, -1, 2]
    w = rng.random(200)
    assert_moments_close(geometric_moments(P, 7, weights=w), brute_points(P, w, 7), 1e-13)
    assert_moments_close(geometric_moments(P, 4), brute_points(P, np.ones(200), 4), 1e-13)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    order=st.integers(0, 8),
    reflect=st.booleans(),
    general=st.booleans(),
)
def test_transform_laws_on_points(seed, order, reflect, general):
    rng = np.random.default_rng(seed)
    P = rng.normal(size=(40, 3))
    w = rng.random(40) + 0.1
    A = rng.normal(size=(3, 3)) if general else random_orthogonal(rng, reflect)
    t = rng.normal(size=3) * 3
    M = geometric_moments(P, order, weights=w)
    assert_moments_close(linear_transform_moments(M, A), brute_points(P @ A.T, w, order), 1e-11)
    assert_moments_close(translate_moments(M, t), brute_points(P + t, w, order), 1e-11)


def test_linear_transform_singular_and_mass():
    rng = np.random.default_rng(1)
    P = rng.normal(size=(30, 3))
    M = geometric_moments(P, 5)
    A = np.array([[1.0, 2, 0], [0, 0, 0], [0, 1, 1]])  # singular: y collapses to 0
    out = linear_transform_moments(M, A)
    assert out[0, 0, 0] == M[0, 0, 0]
    assert_moments_close(out, brute_points(P @ A.T, np.ones(30), 5), 1e-12)


def test_centroid_and_central_moments(rng):
    P = rng.normal(size=(100, 3)) + [10, -20, 5]
    w = rng.random(100)
    c = np.average(P, axis=0, weights=w)
    assert np.allclose(centroid(geometric_moments(P, 1, weights=w)), c, rtol=0, atol=1e-12)
    C = central_moments(P, 6, weights=w)
    assert_moments_close(C, brute_points(P - c, w, 6), 1e-11)
    assert np.all(np.abs(C[[1, 0, 0], [0, 1, 0], [0, 0, 1]]) < 1e-12 * w.sum())
    assert central_moments(P, 0, weights=w).shape == (1, 1, 1)


def test_bad_inputs():
    P = np.eye(3)
    for order in (-1, 2.5, "3", True, 65):
        with pytest.raises(InputError):
            geometric_moments(P, order)
    with pytest.raises(InputError):
        translate_moments(np.zeros((3, 3)), [0, 0, 0])
    with pytest.raises(InputError):
        linear_transform_moments(np.zeros((2, 2, 2)), np.eye(2))
    with pytest.raises(InputError):
        centroid(np.zeros((1, 1, 1)))
    signed = np.array([[0.0, 0, 0], [1, 0, 0]])
    with pytest.raises(InputError, match="mass is zero"):
        central_moments(signed, 2, weights=[1.0, -1.0], signed=True)
    with pytest.raises(InputError):
        geometric_moments(np.zeros((4, 4, 4)))


# --------------------------------------------------------------------------- meshes


@pytest.mark.parametrize("order", [0, 3, 8, 12])
def test_box_mesh_solid_closed_form(order):
    lo, hi = np.array([0.5, -1.0, 2.0]), np.array([1.5, 2.0, 4.5])
    box = trimesh.creation.box(bounds=[lo, hi])
    assert_moments_close(geometric_moments(box, order), box_moments(lo, hi, order), 1e-12)


def test_box_mesh_surface_closed_form():
    lo, hi, order = np.array([0.0, 1.0, -2.0]), np.array([2.0, 1.5, 1.0]), 6
    box = trimesh.creation.box(bounds=[lo, hi])
    k = np.arange(order + 1)
    ref = np.zeros((order + 1,) * 3)
    for a in range(3):  # two faces normal to axis a
        f = [(hi[b] ** (k + 1) - lo[b] ** (k + 1)) / (k + 1) for b in range(3)]
        f[a] = lo[a] ** k + hi[a] ** k
        ref += np.einsum("p,q,r->pqr", *f)
    p, q, r = np.indices(ref.shape)
    ref[p + q + r > order] = 0
    assert_moments_close(geometric_moments(box, order, mode="surface"), ref, 1e-12)


def test_ellipsoid_mesh_against_analytic():
    axes = np.array([1.0, 2.0, 0.5])
    sph = trimesh.creation.icosphere(subdivisions=5)
    ell = trimesh.Trimesh(sph.vertices * axes, sph.faces, process=False)
    M = geometric_moments(ell, 6)
    for alpha in [(0, 0, 0), (2, 0, 0), (0, 2, 0), (2, 2, 0), (0, 2, 4), (2, 2, 2), (1, 1, 0), (3, 0, 1)]:
        ref = ball_moment(alpha) * np.prod(axes ** (np.array(alpha) + 1))
        assert abs(M[alpha] - ref) <= 2e-3 * abs(M[0, 0, 0] * np.max(axes) ** sum(alpha)), alpha
    # exactly: the ellipsoid mesh is the sphere mesh under diag(axes), density 1 -> factor |det|
    S = geometric_moments(sph, 6)
    assert_moments_close(M, np.prod(axes) * linear_transform_moments(S, np.diag(axes)), 1e-12)


@pytest.mark.parametrize("reflect", [False, True])
def test_mesh_rigid_copies(reflect):
    rng = np.random.default_rng(7 + reflect)
    mesh = trimesh.creation.icosphere(subdivisions=2)
    mesh = trimesh.Trimesh(mesh.vertices * [1.0, 1.3, 0.7] + rng.normal(size=mesh.vertices.shape) * 0.03,
                           mesh.faces, process=False)
    A, t = random_orthogonal(rng, reflect), rng.normal(size=3) * 4
    moved = transformed_mesh(mesh, A, t)
    for mode in ("solid", "surface"):
        M = geometric_moments(mesh, 8, mode=mode)
        expected = translate_moments(linear_transform_moments(M, A), t)
        assert_moments_close(geometric_moments(moved, 8, mode=mode), expected, 1e-12)


def test_mesh_solid_against_trimesh_and_inside_out():
    mesh = trimesh.creation.icosphere(subdivisions=3)
    mesh = trimesh.Trimesh(mesh.vertices * [2.0, 1.0, 0.5] + [1, 2, 3], mesh.faces, process=False)
    mp = mesh.mass_properties
    M = geometric_moments(mesh, 2)
    C = central_moments(mesh, 2)
    cov = np.array([[C[2, 0, 0], C[1, 1, 0], C[1, 0, 1]], [C[1, 1, 0], C[0, 2, 0], C[0, 1, 1]],
                    [C[1, 0, 1], C[0, 1, 1], C[0, 0, 2]]])
    assert abs(M[0, 0, 0] - mp["volume"]) < 1e-12 * mp["volume"]
    assert np.allclose(centroid(M), mp["center_mass"], rtol=0, atol=1e-12)
    assert np.allclose(np.trace(cov) * np.eye(3) - cov, mp["inertia"], rtol=0, atol=1e-12)
    flipped = trimesh.Trimesh(mesh.vertices, mesh.faces[:, ::-1], process=False)
    assert_moments_close(geometric_moments(flipped, 4), geometric_moments(mesh, 4), 1e-13)


def _surface_reference(mesh: trimesh.Trimesh) -> tuple[float, np.ndarray, np.ndarray]:
    """Area, first moments and second-moment matrix of the surface, triangle by triangle."""
    tri = mesh.triangles
    area = mesh.area_faces
    first = (area[:, None] * tri.mean(axis=1)).sum(axis=0)
    s = tri.sum(axis=1)
    second = np.einsum("f,fki,fkj->ij", area / 12, tri, tri) + np.einsum("f,fi,fj->ij", area / 12, s, s)
    return area.sum(), first, second


def _second(M: np.ndarray) -> np.ndarray:
    return np.array([[M[2, 0, 0], M[1, 1, 0], M[1, 0, 1]], [M[1, 1, 0], M[0, 2, 0], M[0, 1, 1]],
                     [M[1, 0, 1], M[0, 1, 1], M[0, 0, 2]]])


def test_shared_meshes(mesh_dir):
    files = sorted(p for p in mesh_dir.iterdir() if p.suffix.lower() in (".stl", ".ply", ".obj"))
    assert len(files) >= 5
    n_solid = 0
    for path in files:
        mesh = trimesh.load(path, force="mesh")
        area, first, second = _surface_reference(mesh)
        S = geometric_moments(mesh, 4, mode="surface")
        size = np.abs(mesh.vertices).max()
        assert abs(S[0, 0, 0] - area) <= 1e-10 * area, path.name
        assert np.allclose(S[[1, 0, 0], [0, 1, 0], [0, 0, 1]], first, rtol=0, atol=1e-10 * area * size)
        assert np.allclose(_second(S), second, rtol=0, atol=1e-10 * area * size**2), path.name
        if mesh.is_watertight:
            n_solid += 1
            mp = mesh.mass_properties
            M = geometric_moments(mesh, 4, mode="solid")
            assert abs(M[0, 0, 0] - mp["volume"]) <= 1e-10 * mp["volume"], path.name
            assert np.allclose(centroid(M), mp["center_mass"], rtol=0, atol=1e-10 * size)
        else:
            with pytest.raises(InputError, match="watertight"):
                geometric_moments(mesh, 2, mode="solid")
            forced = geometric_moments(mesh, 2, mode="solid", force=True)
            assert np.all(np.isfinite(forced))
    assert n_solid >= 2


def test_mesh_density_object_and_points_mode():
    box = trimesh.creation.box(extents=(1, 2, 3))
    m = Mesh(box.vertices, box.faces, mode="surface", watertight=True)
    assert geometric_moments(m, 0)[0, 0, 0] == pytest.approx(22.0, rel=1e-14)
    assert geometric_moments(m, 0, mode="solid")[0, 0, 0] == pytest.approx(6.0, rel=1e-14)
    pts = geometric_moments(box, 2, mode="points")
    assert_moments_close(pts, brute_points(box.vertices, np.ones(8), 2), 1e-14)


# --------------------------------------------------------------------------- volumes


def brute_volume(vol: np.ndarray, affine: np.ndarray, order: int) -> np.ndarray:
    idx = np.indices(vol.shape).reshape(3, -1).astype(float)
    X = (affine[:3, :3] @ idx + affine[:3, 3:]).T
    return brute_points(X, vol.ravel().astype(float) * abs(np.linalg.det(affine[:3, :3])), order)


def brute_volume_exact(vol: np.ndarray, affine: np.ndarray, order: int) -> np.ndarray:
    """Each voxel as a cube, by a tensor Gauss-Legendre rule (exact for these polynomials)."""
    g, gw = np.polynomial.legendre.leggauss(order // 2 + 1)
    g, gw = g / 2, gw / 2
    off = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    ow = np.einsum("i,j,k->ijk", gw, gw, gw).ravel()
    idx = np.indices(vol.shape).reshape(3, -1).T.astype(float)
    pts = (idx[:, None, :] + off[None]).reshape(-1, 3)
    w = (vol.ravel()[:, None] * ow[None]).ravel()
    X = pts @ affine[:3, :3].T + affine[:3, 3]
    return brute_points(X, w * abs(np.linalg.det(affine[:3, :3])), order)


NEG_AFFINE = np.array([[0.0, 0.0, 2.0, 5.0], [0.3, 1.5, 0.0, -2.0], [1.1, 0.2, 0.1, 30.0], [0, 0, 0, 1]])


@pytest.mark.parametrize("order", [4, 12])
def test_volume_centre_sampling(rng, order):
    vol = rng.random((5, 7, 6))
    assert np.linalg.det(NEG_AFFINE[:3, :3]) < 0
    assert_moments_close(geometric_moments(vol, order), brute_volume(vol, np.eye(4), order), 1e-11)
    assert_moments_close(
        geometric_moments(vol, order, affine=NEG_AFFINE), brute_volume(vol, NEG_AFFINE, order), 1e-11
    )
    sp = np.diag([0.5, 2.0, 1.25, 1.0])
    assert_moments_close(geometric_moments(vol, order, spacing=(0.5, 2.0, 1.25)),
                         brute_volume(vol, sp, order), 1e-11)


@pytest.mark.parametrize("order", [3, 10])
def test_volume_exact_option(rng, order):
    vol = rng.random((4, 3, 5))
    assert_moments_close(geometric_moments(vol, order, affine=NEG_AFFINE, exact=True),
                         brute_volume_exact(vol, NEG_AFFINE, order), 1e-11)


def test_unit_cube_exact():
    shift = np.eye(4)
    shift[:3, 3] = 0.5  # the voxel [-1/2, 1/2]^3 becomes [0, 1]^3
    M = geometric_moments(np.ones((1, 1, 1)), 12, affine=shift, exact=True)
    assert_moments_close(M, box_moments(np.zeros(3), np.ones(3), 12), 1e-12)
    C = geometric_moments(np.ones((1, 1, 1)), 12, exact=True)  # centred cube
    assert_moments_close(C, box_moments(-0.5 * np.ones(3), 0.5 * np.ones(3), 12), 1e-12)


def test_exact_block_equals_box_mesh():
    sp = np.array([0.5, 1.0, 2.0])
    M = geometric_moments(np.full((4, 5, 6), 3.0), 10, spacing=sp, exact=True)
    lo, hi = -0.5 * sp, (np.array([4, 5, 6]) - 0.5) * sp
    assert_moments_close(M, 3.0 * box_moments(lo, hi, 10), 1e-12)


def test_float32_int_bool_and_layouts(rng):
    vol64 = rng.random((33, 20, 41)) * (np.indices((33, 20, 41))[0] + 1.0)
    vol32 = vol64.astype(np.float32)
    ref = geometric_moments(vol32.astype(np.float64), 6, affine=NEG_AFFINE)
    M32 = geometric_moments(vol32, 6, affine=NEG_AFFINE)
    assert M32.dtype == np.float64
    assert_moments_close(M32, ref, 2e-6)
    assert_moments_close(geometric_moments(np.asfortranarray(vol64), 6), geometric_moments(vol64, 6), 1e-13)
    assert_moments_close(geometric_moments(vol64[::2, :, ::3], 6),
                         geometric_moments(np.ascontiguousarray(vol64[::2, :, ::3]), 6), 1e-13)
    ints = (vol64 * 1000).astype(np.int64)
    assert_moments_close(geometric_moments(ints.astype(np.uint16), 5),
                         geometric_moments(ints.astype(float), 5), 1e-7)
    assert_moments_close(geometric_moments(ints, 5), geometric_moments(ints.astype(float), 5), 1e-13)
    mask = vol64 > 5
    assert_moments_close(geometric_moments(mask, 5), geometric_moments(mask.astype(float), 5), 1e-7)


def test_volume_object_and_signed(rng):
    vol = rng.random((6, 5, 4)) - 0.3
    with pytest.raises(InputError):
        geometric_moments(vol, 2)
    M = geometric_moments(Volume(vol, affine=NEG_AFFINE, signed=True), 5)
    assert_moments_close(M, brute_volume(vol, NEG_AFFINE, 5), 1e-11)


def test_blocks_are_summable(rng):
    """The hook for chunked (dask) volumes: blocks with their offsets add up to the whole."""
    vol = rng.random((9, 8, 7)).astype(np.float32)
    whole = volume_index_moments(vol, 6, exact=True)
    total = np.zeros_like(whole)
    for (i0, i1), (j0, j1), (k0, k1) in itertools.product([(0, 4), (4, 9)], [(0, 5), (5, 8)], [(0, 3), (3, 7)]):
        total += block_index_moments(vol[i0:i1, j0:j1, k0:k1], (i0, j0, k0), vol.shape, 6, exact=True)
    assert_moments_close(np.where(np.indices(whole.shape).sum(0) <= 6, total, 0),
                         np.where(np.indices(whole.shape).sum(0) <= 6, whole, 0), 1e-6)


def test_volume_rotated_copy_central_moments():
    """A volume permuted/flipped by array ops has moments of the mapped object (exact relabelling)."""
    rng = np.random.default_rng(3)
    vol = rng.random((6, 9, 7))
    A = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, -1]])  # what np.rot90 + flip do to index space
    turned = np.flip(np.rot90(vol, k=1, axes=(0, 1)), axis=2)
    C = central_moments(vol, 6)
    C_turned = central_moments(turned, 6)
    assert_moments_close(C_turned, linear_transform_moments(C, A), 1e-12)


def test_image_moments(rng):
    img = rng.random((7, 11))
    M = image_moments(img, 4)
    y, x = np.indices(img.shape)
    assert M.shape == (5, 5)
    for p in range(5):
        for q in range(5):
            ref = np.sum(img * x**p * y**q) if p + q <= 4 else 0.0
            assert abs(M[p, q] - ref) <= 1e-12 * max(abs(ref), 1), (p, q)
    with pytest.raises(InputError):
        image_moments(np.ones((2, 2, 2)))


def test_axis_aligned_linear_map_equals_the_general_polynomial_map():
    """linear_transform_moments takes axis-aligned maps (voxel spacing, flips) by scaling; the general
    polynomial map (forced by an off-diagonal entry of 1e-300) gives the same moments."""
    import invpose
    from invpose.moments.geometric import linear_transform_moments

    pts = np.random.default_rng(5).normal(size=(40, 3))
    M = invpose.geometric_moments(pts, 5)
    for diag in ([1.0, 1.0, 1.0], [0.5, -2.0, 1.5], [0.0, 1.0, 2.0]):
        A = np.diag(diag)
        general = A.copy()
        general[0, 1] = 1e-300
        assert np.allclose(linear_transform_moments(M, A), linear_transform_moments(M, general), rtol=0, atol=1e-12)
        assert np.allclose(linear_transform_moments(M, A), invpose.geometric_moments(pts @ A.T, 5), atol=1e-10)
