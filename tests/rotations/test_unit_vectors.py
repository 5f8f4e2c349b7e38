"""One rule for unit vectors: ``invpose.rotations.unit_vectors`` and every helper that uses it."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from invpose.errors import InputError
from invpose.eye import saccade
from invpose.eye.fit import listing_plane
from invpose.ga import projective as pg
from invpose.rotations import rotor_between, unit_vectors

BAD = {"zero": [0.0, 0.0, 0.0], "nan": [1.0, np.nan, 0.0], "inf": [np.inf, 0.0, 1.0], "-inf": [0.0, -np.inf, 0.0]}
MESSAGE = {"zero": "has zero length", "nan": "is not finite", "inf": "is not finite", "-inf": "is not finite"}


@given(arrays(float, st.tuples(st.integers(1, 4), st.integers(2, 5)), elements=st.floats(-1e6, 1e6)))
def test_unit_length_and_direction_kept(v):
    v = v[np.linalg.norm(v, axis=-1) > 1e-3]
    if len(v) == 0:
        return
    u = unit_vectors(v)
    np.testing.assert_allclose(np.linalg.norm(u, axis=-1), 1.0, rtol=1e-12)
    np.testing.assert_allclose(u * np.linalg.norm(v, axis=-1, keepdims=True), v, rtol=1e-12, atol=1e-9)


def test_complex_vectors_keep_their_dtype():
    u = unit_vectors(np.array([1.0, 1j, 0.0]))
    assert u.dtype == complex
    np.testing.assert_allclose(u, np.array([1.0, 1j, 0.0]) / np.sqrt(2), rtol=1e-15)


@pytest.mark.parametrize("kind", BAD)
def test_zero_nan_inf_are_input_errors_naming_the_argument(kind):
    batch = np.array([[1.0, 2.0, 3.0], BAD[kind]])
    with pytest.raises(InputError, match=f"^axis {MESSAGE[kind]}$"):
        unit_vectors(batch, "axis")


@pytest.mark.parametrize("kind", ["nan", "inf"])
def test_allow_zero_keeps_zero_but_not_nan(kind):
    out = unit_vectors(np.array([[0.0, 0.0, 0.0], [0.0, 3.0, 4.0]]), allow_zero=True)
    np.testing.assert_array_equal(out, [[0, 0, 0], [0, 0.6, 0.8]])
    with pytest.raises(InputError, match="is not finite"):
        unit_vectors(np.array(BAD[kind]), allow_zero=True)


def test_shape_and_dtype_errors():
    with pytest.raises(InputError, match=r"must have shape \(\.\.\., 3\)"):
        unit_vectors(np.ones((2, 4)), "directions", dim=3)
    with pytest.raises(InputError, match="must have shape"):
        unit_vectors(np.float64(1.0))
    with pytest.raises(InputError, match="must be numeric"):
        unit_vectors(np.array(["a", "b", "c"]))
    assert unit_vectors(np.ones((2, 4)), dim=4).shape == (2, 4)


@pytest.mark.parametrize("kind", BAD)
def test_every_helper_applies_the_same_rule(kind):
    """rotations.rotor_between, the eye package's unit (a saccade's gaze), the Listing fit and (kingdon) g3."""
    bad = np.array(BAD[kind])
    with pytest.raises(InputError, match=MESSAGE[kind]):
        rotor_between(bad, [0.0, 0.0, 1.0])
    with pytest.raises(InputError, match=MESSAGE[kind]):
        saccade(bad)
    q = np.tile([1.0, 0.0, 0.0, 0.0], (10, 1))
    q[3, :3] = bad
    with pytest.raises(InputError, match=MESSAGE[kind]):
        listing_plane(q)


@pytest.mark.parametrize("kind", BAD)
def test_ga_helpers_apply_the_same_rule(kind):
    g3 = pytest.importorskip("invpose.ga.g3")
    with pytest.raises(InputError, match=MESSAGE[kind]):
        g3.rotor_between(np.array(BAD[kind]), [0.0, 0.0, 1.0])


def test_projective_zero_stays_the_undetermined_point():
    """Homogeneous coordinates allow zero (a degenerate meet stays zero, it is not an error)."""
    six = np.array([[1, 0, 1], [1, 0, 1], [0, 1, 1], [-1, 0, 1], [0, -1, 1], [0.6, 0.8, 1]], float)
    al = pg.pascal_points(six)  # p0 = p1: the side p0 p1 is undetermined, so is alpha_0
    np.testing.assert_array_equal(al[0], 0.0)
    np.testing.assert_allclose(np.linalg.norm(al[1:], axis=-1), 1.0, rtol=1e-12)
