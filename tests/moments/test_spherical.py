"""Spherical moments (Canterakis (1995), eq. 3-9) and the O(3) action (Canterakis (1995), eq. 23): the claims of
the source."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.special import sph_harm_y

from invpose.moments.spherical import (
    action_matrix,
    decompose_rotoreflection,
    harmonic_polynomials,
    moment_indices,
    normalization,
    spherical_moment_set,
    spherical_moments,
    spherical_moments_from_geometric,
    transform_moment_set,
)
from invpose.rotations import random_rotoreflection
from helpers import naive_point_moments


def _eval_poly(c: np.ndarray, x: np.ndarray) -> complex:
    p, q, r = np.indices(c.shape)
    return complex(np.sum(c * x[0] ** p * x[1] ** q * x[2] ** r))


@pytest.mark.parametrize("l", range(0, 7))
def test_normalized_harmonics_are_orthonormal_spherical_harmonics(l, rng):
    """c_l^m hat e_l^m = r^l Y_l^m up to one unit-modulus factor per (l, m) and sqrt(4 pi) (eq. 3, 8, 9)."""
    h = harmonic_polynomials(l)
    pts = rng.normal(size=(5, 3))
    for k in range(2 * l + 1):
        m = l - k
        ratios = []
        for x in pts:
            r = np.linalg.norm(x)
            Y = sph_harm_y(l, m, np.arccos(x[2] / r), np.arctan2(x[1], x[0])) * r**l
            ratios.append(normalization(l, m) * _eval_poly(h[k], x) / Y)
        ratios = np.array(ratios)
        assert np.allclose(ratios, ratios[0], rtol=1e-12)
        assert abs(abs(ratios[0]) - np.sqrt(4 * np.pi)) < 1e-12  # orthonormal w.r.t. (1/4pi) dOmega


@pytest.mark.parametrize("l", range(1, 6))
def test_harmonics_are_harmonic_and_symmetric(l):
    """Laplace hat e_l^m = 0 and hat e_l^-m = (-1)^m conj(hat e_l^m) (eq. 4)."""
    h = harmonic_polynomials(l)
    for k in range(2 * l + 1):
        c = h[k]
        lap = np.zeros_like(c)
        for ax in range(3):
            d = np.moveaxis(c, ax, 0)
            dd = np.zeros_like(d)
            idx = np.arange(2, d.shape[0])
            dd[: d.shape[0] - 2] = (idx * (idx - 1))[:, None, None] * d[2:]
            lap += np.moveaxis(dd, 0, ax)
        assert np.abs(lap).max() < 1e-14
        m = l - k
        assert np.allclose(h[2 * l - k], (-1) ** m * np.conj(c), atol=1e-15)


def test_dipole_formula_of_section_5_1(rng):
    """2C, mu and lambda from geometric moments as printed on p. 13 of 000 (checks eq. 6 for n=3, l=1)."""
    X = rng.normal(size=(40, 3))
    M = naive_point_moments(X, rng.random(40), 3)
    F = spherical_moments_from_geometric(M, 3, 1)
    Sx = M[3, 0, 0] + M[1, 2, 0] + M[1, 0, 2]
    Sy = M[2, 1, 0] + M[0, 3, 0] + M[0, 1, 2]
    Sz = M[2, 0, 1] + M[0, 2, 1] + M[0, 0, 3]
    C = np.sqrt(abs(F[0]) ** 2 + (F[1].real / 2) ** 2)
    assert np.isclose(2 * C, np.sqrt(Sx**2 + Sy**2 + Sz**2), rtol=1e-13)
    assert np.isclose(F[1].real / (2 * C), Sz / (2 * C), rtol=1e-13)
    # as printed: mu = -[(M210 + M030 + M012) + j (M300 + M120 + M102)] / 2C
    assert np.isclose(F[0] / C, -(Sy + 1j * Sx) / (2 * C), rtol=1e-13)


def test_reality_symmetry_eq7(rng):
    M = naive_point_moments(rng.normal(size=(30, 3)), None, 6)
    for (_n, l), F in spherical_moment_set(M, 6).items():
        for k in range(2 * l + 1):
            m = l - k
            assert np.isclose(F[2 * l - k], (-1) ** m * np.conj(F[k]), rtol=1e-12, atol=1e-12 * np.abs(F).max())


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), reflect=st.booleans())
def test_rotated_object_has_transformed_spherical_moments(seed, reflect):
    """hat F of f(R^-1 x) equals the action (23) applied to hat F of f, to 1e-12 relative, n <= 8."""
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(25, 3)) + rng.normal(size=3)
    w = rng.random(25)
    R = random_rotoreflection(rng, reflect)
    F = spherical_moment_set(naive_point_moments(X, w, 8), 8)
    G = spherical_moment_set(naive_point_moments(X @ R.T, w, 8), 8)
    T = transform_moment_set(F, R)
    for key in moment_indices(8):
        assert np.abs(T[key] - G[key]).max() <= 1e-12 * np.abs(G[key]).max()


def test_action_is_a_homomorphism_and_identity(rng):
    for l in (1, 3, 5):
        assert np.allclose(action_matrix(l, 1.0, 0.0, 1), np.eye(2 * l + 1), atol=1e-15)
        R1, R2 = random_rotoreflection(rng), random_rotoreflection(rng)
        D = lambda R, l=l: action_matrix(l, *decompose_rotoreflection(R))  # noqa: E731
        assert np.allclose(D(R1 @ R2), D(R1) @ D(R2), atol=1e-12)


def test_reflection_at_xy_plane_eq19(rng):
    """hat e_l^m(E x) = eps^(l-m) hat e_l^m(x) for E = diag(1, 1, -1)."""
    X = rng.normal(size=(20, 3))
    for l in (1, 2, 3, 4):
        F = spherical_moments_from_geometric(naive_point_moments(X, None, l), l, l)
        G = spherical_moments_from_geometric(naive_point_moments(X * [1, 1, -1], None, l), l, l)
        signs = np.array([(-1.0) ** (l - (l - k)) for k in range(2 * l + 1)])  # eps^(l-m), m = l-k
        assert np.allclose(G, signs * F, rtol=1e-12)


def test_spherical_moments_accepts_moments_or_objects(rng):
    X = rng.normal(size=(20, 3))
    M = naive_point_moments(X, None, 4)
    a = spherical_moments(M, 4, 2)
    assert a.shape == (5,)
    assert np.allclose(a, spherical_moments_from_geometric(M, 4, 2))
    with pytest.raises(ValueError):
        spherical_moments_from_geometric(M, 4, 1)  # n - l odd
