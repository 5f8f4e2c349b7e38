"""The Wigner-D blocks of the O(3) action on spherical moments (Canterakis (1995), eq. (23)): the monomial tables
against the polynomial products, their generators against finite differences (issue 12, item 2), and the
stacked blocks batched, one at a time and without numba.

The refinement that uses them is checked in ``tests/objects3d/test_refine.py``."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose import _kernels
from invpose.moments._normalization import mobius_products as _mobius_products
from invpose.moments.spherical import action_matrix, decompose_rotoreflection
from invpose.moments.wigner import action_block, generators, unitary_block
from invpose.rotations import random_rotoreflection


def _turned(R: np.ndarray, w: np.ndarray) -> np.ndarray:
    return R @ Rotation.from_rotvec(w).as_matrix()


@pytest.mark.parametrize("l", [*range(0, 9), 10, 11])
def test_blocks_and_generators_against_moebius_form_and_finite_differences(rng, l):
    """action_block = Canterakis (1995), eq. (23) by polynomial products (both sides of wigner.TABLE_MAX_L);
    U(R expm(w)) = U(R)(I + w.J) to 1e-7 relative
    (central differences, h = 1e-5); U unitary; J anti-Hermitian."""
    J = generators(l)
    h = 1e-5
    for _ in range(3):
        R = random_rotoreflection(rng)
        a, b, e = decompose_rotoreflection(R)
        D = action_block(l, a, b, e)
        # the monomial tables against the polynomial products (convolutions) of eq. (23)
        reference = _mobius_products(l, np.conj(a) * e, -b, np.conj(b) * e, a)
        assert np.allclose(D, reference, rtol=0, atol=1e-12 * np.abs(D).max())
        assert np.allclose(action_matrix(l, a, b, e), reference, rtol=0, atol=1e-12 * np.abs(D).max())
        U = unitary_block(l, a, b, e)
        assert np.allclose(U @ U.conj().T, np.eye(2 * l + 1), atol=1e-12)
        for k in range(3):
            w = h * np.eye(3)[k]
            fd = (unitary_block(l, *decompose_rotoreflection(_turned(R, w)))
                  - unitary_block(l, *decompose_rotoreflection(_turned(R, -w)))) / (2 * h)
            assert np.abs(fd - U @ J[k]).max() <= 1e-7 * max(1.0, np.abs(fd).max())
            assert np.allclose(J[k], -J[k].conj().T, atol=1e-14)


def test_stacked_blocks_batched_and_without_numba_agree(rng, monkeypatch):
    """stacked_blocks of K rotoreflections at once = one at a time = the numpy path (no numba kernel)."""
    from invpose.moments.wigner import block_offsets, stacked_blocks

    ls = (1, 2, 3, 5)
    abe = [decompose_rotoreflection(random_rotoreflection(rng)) for _ in range(5)]
    a, b, e = (np.array(x) for x in zip(*abe))
    batched = stacked_blocks(ls, a, b, e, top=True, unitary=True)
    assert batched.shape == (5, *block_offsets(ls, top=True)[-1])
    for k, s in enumerate(abe):
        assert np.abs(batched[k] - stacked_blocks(ls, *s, top=True, unitary=True)).max() < 1e-15
        (r, c) = block_offsets(ls, top=True)[3]
        assert np.allclose(batched[k, r:, c:], unitary_block(5, *s)[:6], atol=1e-13)
    monkeypatch.setattr(_kernels, "kernel", lambda *args: None)
    assert np.abs(stacked_blocks(ls, a, b, e, top=True, unitary=True) - batched).max() < 1e-14
