"""A computed ndarray given to align/invariants is read once: its value checks ride on the moment pass
(prepare_density defers them), with the same notes and errors as the eager checks."""

from __future__ import annotations

import numpy as np
import pytest

import invpose
from invpose import density
from invpose.errors import InputError
from invpose.objects3d import object_moments
from invpose.objects3d._moments_of import prepare_density


def _blob(seed=0):
    rng = np.random.default_rng(seed)
    v = np.zeros((20, 18, 16))
    v[4:15, 3:12, 5:11] = 1.0 + rng.random((11, 9, 6))
    return v


def test_no_separate_check_pass_and_the_note_survives(monkeypatch):
    v = _blob()
    v[0, 0, :3] = -0.01  # a small negative mass: kept with a note
    monkeypatch.setattr(density, "_check_volume_values", lambda *_: pytest.fail("a separate check pass ran"))
    d, info = prepare_density(v)
    assert d.values_pending and info["notes"] == []
    m = object_moments(v, 4)
    assert any("negative voxel values" in n for n in m.info["notes"]) and "_pending_density" not in m.info
    res = invpose.align(v, v)
    assert any("negative voxel values" in w for w in res.warnings)


@pytest.mark.parametrize("bad", ["nan", "zero", "large negative"])
def test_errors_as_before(bad):
    v = _blob(1)
    if bad == "nan":
        v[3, 3, 3] = np.nan
    elif bad == "zero":
        v[:] = 0
    else:
        v[5:12, 4:10, 6:10] = -3.0
    with pytest.raises(InputError) as deferred:
        invpose.align(v, _blob(2))
    with pytest.raises(InputError) as eager:
        density.Volume(v).check_measurable()
    assert str(deferred.value) == str(eager.value)


def test_background_or_mask_keeps_the_eager_path():
    v = _blob(3)
    assert not prepare_density(v, background=0.5)[0].values_pending
    assert not prepare_density(v, mask=v > 0)[0].values_pending


def test_a_scan_that_fills_its_field_of_view_keeps_its_object():
    """No background ring: an automatic level that keeps almost nothing (here a bright corner pulls
    Otsu's split above the whole object) is not used; the raw values are the density, and the input's
    background report says why."""
    from invpose.density import Volume
    from invpose.objects3d._moments_of import MIN_KEPT

    rng = np.random.default_rng(0)
    x = np.linspace(-1, 1, 40)
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    v = (1.0 + 0.5 * X + 0.3 * Y**2 + 0.2 * Z * X + 0.02 * rng.standard_normal(X.shape)).astype(np.float32)
    v[2:4, 2:4, 2:4] = 100.0
    d, info = prepare_density(Volume(v, scan=True))
    bg = info["background"]
    assert bg["kept_fraction"] < MIN_KEPT and bg["level"] is None and bg["method"] == "none"
    assert "fills the field of view" in bg["reason"] and d.background is None
    assert any("fills the field of view" in n for n in info["notes"])
