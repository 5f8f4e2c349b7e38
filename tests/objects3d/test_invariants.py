"""Complete invariants (Canterakis (1995), Sec. 6): equal for rotated (and, O(3), reflected) copies, distinct
otherwise."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import invpose
from invpose import datasets
from invpose.errors import DegenerateError
from invpose.objects3d.invariants import compute_invariants
from invpose.rotations import random_rotoreflection
from helpers import moved_mesh



def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


@pytest.mark.parametrize("order", [3, 5, 8])
def test_invariants_of_rotated_and_reflected_copies(rng, order):
    mesh = datasets.sample_mesh("asymmetric")
    base_o3 = invpose.invariants(mesh, order, reflection_invariant=True)
    base_so3 = invpose.invariants(mesh, order)
    for reflect in (False, True):
        m = moved_mesh(mesh, random_rotoreflection(rng, reflect), rng.normal(size=3) * 3)
        assert _rel(invpose.invariants(m, order, reflection_invariant=True), base_o3) < 1e-9
        so3 = invpose.invariants(m, order)
        if reflect:  # SO(3) invariants tell a mirror image apart (imaginary parts flip)
            assert _rel(so3, base_so3) > 1e-3
        else:
            assert _rel(so3, base_so3) < 1e-9


def test_invariants_separate_different_objects(rng):
    a = datasets.sample_mesh("asymmetric")
    b = datasets.sample_mesh("isotropic")
    assert invpose.invariant_distance(a, b) > 1e-2
    assert invpose.invariant_distance(a, moved_mesh(a, random_rotoreflection(rng, True), np.ones(3))) < 1e-9


def test_scale_invariant_invariants(rng):
    X = rng.normal(size=(50, 3)) * [3, 2, 1]
    w = rng.random(50)
    a = invpose.invariants(X, 4, weights=w, scale_invariant=True)
    b = invpose.invariants(2.5 * X @ random_rotoreflection(rng, False).T, 4, weights=w, scale_invariant=True)
    assert _rel(b, a) < 1e-9
    assert np.isclose(a[0], 1.0)


def test_layout_and_labels(rng):
    inv = compute_invariants(rng.normal(size=(30, 3)), 4)
    # mass + per (n, l): (l + 1) real parts + l imaginary parts = 2l + 1 numbers
    expected = 1 + sum(2 * l + 1 for n in range(2, 5) for l in range(n, -1, -2))
    assert inv.values.shape == (expected,) == (len(inv.labels),)


def test_degenerate_object_raises_with_reason():
    box = trimesh.creation.box(extents=(3.0, 2.0, 1.0))
    with pytest.raises(DegenerateError, match="symmetric"):
        invpose.invariants(box, 4)
    inv = compute_invariants(box, 4)
    assert inv.degenerate and np.all(np.isfinite(inv.norms))
