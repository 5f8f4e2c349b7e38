"""The densities at the API's edge: masked arrays are honoured, keywords of the wrong type are named,
flat objects are undetermined rather than a division by zero."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import invpose
from invpose.errors import InputError


def _box() -> np.ndarray:
    v = np.zeros((20, 20, 20))
    v[5:15, 5:12, 4:10] = 1.0
    v[5:8, 5:7, 4:6] = 3.0  # asymmetric
    return v


def test_a_masked_volume_weighs_its_masked_voxels_zero():
    v = _box()
    v[2, 2, 2] = 50.0  # an artefact, masked out
    masked = np.ma.masked_array(v, mask=np.zeros(v.shape, bool))
    masked.mask[2, 2, 2] = True
    clean = v.copy()
    clean[2, 2, 2] = 0.0
    np.testing.assert_allclose(invpose.geometric_moments(masked, 3), invpose.geometric_moments(clean, 3), rtol=1e-12)
    np.testing.assert_allclose(invpose.pose(masked).translation, invpose.pose(clean).translation, atol=1e-9)


def test_masked_points_are_left_out():
    pts = np.random.default_rng(0).normal(size=(50, 3))
    masked = np.ma.masked_array(pts.copy())
    masked[3] = np.ma.masked
    np.testing.assert_allclose(invpose.geometric_moments(masked, 2), invpose.geometric_moments(np.delete(pts, 3, 0), 2),
                               rtol=1e-12)
    with pytest.raises(InputError, match="every point"):
        invpose.geometric_moments(np.ma.masked_all((4, 3)), 1)


@pytest.mark.parametrize("call", ["pose", "align", "invariants", "compute_invariants", "invariant_distance"])
@pytest.mark.parametrize("order", ["4", None, 2.5, True])
def test_an_order_of_the_wrong_type_is_an_input_error_naming_it(call, order):
    v = _box()
    fn = getattr(invpose, call)
    args = (v, v) if call in ("align", "invariant_distance") else (v,)
    with pytest.raises(InputError, match="order"):
        fn(*args, order=order)


def test_refine_orders_are_checked():
    v = _box()
    with pytest.raises(InputError, match="refine_orders"):
        invpose.align(v, v, refine_orders=(2, 9))


def test_a_flat_object_is_undetermined_not_a_division_by_zero():
    tri = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    res = invpose.align(tri, tri + 1.0)
    assert res.degenerate and res.reason
    mesh = trimesh.Trimesh(vertices=tri, faces=[[0, 1, 2]])
    assert invpose.align(mesh, mesh).degenerate


@pytest.mark.parametrize("scale", [1.0, 1e-300])
def test_a_mesh_without_area_is_an_empty_object(scale):
    """All faces collinear, or coordinates so small that no triangle spans an area: exit 2 at the CLI."""
    if scale == 1.0:
        verts, faces = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], [[0, 1, 2], [1, 2, 3]]
    else:
        verts, faces = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]) * scale, [[0, 1, 2], [0, 1, 3], [0, 2, 3],
                                                                                         [1, 2, 3]]
    mesh = trimesh.Trimesh(vertices=verts, faces=faces, process=False)
    with pytest.raises(InputError, match="the mesh is empty"):
        invpose.geometric_moments(mesh, 2)


def test_moments_too_large_or_too_small_are_named_not_a_crash():
    v = _box()
    with pytest.raises(InputError, match="numbers too large"):
        invpose.pose(v * 1e300)
    with pytest.raises(InputError, match="numbers too large"):
        invpose.geometric_moments(np.full((4, 4, 4), 1e307), 3)
    with pytest.raises(InputError, match="numbers too small"):
        invpose.pose(v * 1e-310)


def test_an_all_negative_volume_says_it_has_no_positive_mass():
    with pytest.raises(InputError, match="no positive mass") as e:
        invpose.geometric_moments(-np.ones((6, 6, 6)), 1)
    assert "inf" not in str(e.value)


def test_an_output_onto_an_input_names_its_own_flag(tmp_path):
    import subprocess
    import sys

    vol = tmp_path / "v.npy"
    np.save(vol, np.pad(_box(), 2))
    for flag in ("--save-transform", "--resample", "--plot"):
        p = subprocess.run([sys.executable, "-m", "invpose", "align", str(vol), str(vol), flag, str(vol)],
                           capture_output=True, text=True, timeout=120)
        assert p.returncode == 2 and f"{flag} {vol} would write over an input file" in p.stderr, p.stderr
