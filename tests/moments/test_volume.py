"""Volume moments in one pass over memory (issue 12, item 1): the value checks and the background
model ride on the contraction, for ndarrays, memmaps, strided views and dask chunks alike."""

from __future__ import annotations

import numpy as np
import pytest

import invpose
from invpose import density
from invpose.density import Volume
from invpose.errors import InputError
from invpose.moments import _volume
from invpose.moments._volume import volume_index_moments


def _reference(data, order, level=None, mask=None):
    """Centred index moments by explicit float64 sums (no BLAS chunking)."""
    f = np.asarray(data, dtype=np.float64)
    if level is not None:
        f = np.maximum(f - level, 0.0)
    if mask is not None:
        f = np.where(mask, f, 0.0)
    u = [np.arange(n) - (n - 1) / 2.0 for n in f.shape]
    V = [ua[:, None] ** np.arange(order + 1) for ua in u]
    return np.einsum("ijk,ip,jq,kr->pqr", f, *V)


def _close(a, b, rtol):
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * np.abs(b).max())


def test_ndarray_input_is_not_read_by_a_separate_check(monkeypatch):
    def eager(*_):
        raise AssertionError("a separate min/max pass ran")

    monkeypatch.setattr(density, "_check_volume_values", eager)
    vol = np.random.default_rng(0).random((12, 10, 9)).astype(np.float32)
    M = invpose.geometric_moments(vol, 3)
    assert M[0, 0, 0] == pytest.approx(vol.astype(float).sum(), rel=1e-6)
    with pytest.raises(AssertionError):  # a Volume built directly still checks eagerly
        Volume(vol)


@pytest.mark.parametrize(
    "bad, match",
    [
        ("nan", "NaN or infinite"),
        ("+inf", "NaN or infinite"),
        ("-inf", "NaN or infinite"),
        ("zero", "empty \\(all voxels are zero\\)"),
        ("negative", "negative values .* --background .* --signed"),
    ],
)
def test_the_same_errors_as_the_eager_checks(bad, match):
    vol = np.random.default_rng(1).random((9, 8, 7))
    if bad == "zero":
        vol[:] = 0
    elif bad == "negative":
        vol -= 0.5
    else:
        vol[4, 3, 2] = {"nan": np.nan, "+inf": np.inf, "-inf": -np.inf}[bad]
    with pytest.raises(InputError, match=match) as one_pass:
        invpose.geometric_moments(vol, 2)
    with pytest.raises(InputError) as eager:
        Volume(vol).check_measurable()
    assert str(one_pass.value) == str(eager.value)


def test_small_negative_mass_is_kept_as_signed_weights():
    vol = np.random.default_rng(2).random((8, 8, 8))
    vol[0, 0, 0] = -1e-3
    M = invpose.geometric_moments(vol, 1)
    assert M[0, 0, 0] == pytest.approx(vol.sum(), rel=1e-12)


@pytest.mark.parametrize("layout", ["C", "F", "strided", "memmap"])
def test_value_range_and_moments_of_any_layout(layout, tmp_path):
    rng = np.random.default_rng(3)
    base = rng.standard_normal((14, 22, 11))
    if layout == "C":
        data = base
    elif layout == "F":
        data = np.asfortranarray(base)
    elif layout == "strided":
        data = base[:, ::2, :]
    else:
        np.save(tmp_path / "v.npy", base.astype(np.float32))
        data = np.load(tmp_path / "v.npy", mmap_mode="r")
    m, rng_ = volume_index_moments(data, 4, value_range=True)
    assert (rng_.vmin, rng_.vmax) == (float(np.min(data)), float(np.max(data)))
    _close(m, _reference(data, 4), 1e-5 if layout == "memmap" else 1e-12)


def test_level_and_mask_are_applied_blockwise(monkeypatch):
    rng = np.random.default_rng(4)
    data = rng.random((20, 17, 13)) * 10
    mask = rng.random(data.shape) > 0.3
    data[~mask & (rng.random(data.shape) > 0.8)] = np.nan  # NaN outside the mask must not count
    monkeypatch.setattr(_volume, "_BLOCK_ELEMENTS", 64)  # many small pieces
    for level, msk in ((3.5, None), (None, mask), (3.5, mask)):
        d = data if msk is not None else np.nan_to_num(data)
        m, r = volume_index_moments(d, 3, level=level, mask=msk, value_range=True)
        _close(m, _reference(d, 3, level, msk), 1e-12)
        inside = d[msk] if msk is not None else d
        assert (r.vmin, r.vmax) == (float(inside.min()), float(inside.max()))


def test_threaded_runs_of_rows_equal_one_thread(monkeypatch):
    data = np.random.default_rng(5).random((130, 128, 128)).astype(np.float32)
    assert data.size >= _volume._THREADED_ELEMENTS
    many, r1 = volume_index_moments(data, 3, value_range=True)
    monkeypatch.setattr(_volume, "_threads", lambda: 1)
    one, r2 = volume_index_moments(data, 3, value_range=True)
    np.testing.assert_array_equal(many, one)
    assert r1 == r2


def test_dask_chunks_check_and_weight_in_the_same_pass():
    da = pytest.importorskip("dask.array")
    from invpose.moments.chunked import chunked_index_moments

    rng = np.random.default_rng(6)
    data = rng.random((16, 12, 10)) * 4
    mask = np.zeros(data.shape, bool)
    mask[2:9, 1:11, 3:8] = True  # some chunks wholly outside
    lazy = da.from_array(data, chunks=(4, 6, 5))
    got = chunked_index_moments(lazy, 3, level=1.5, mask=mask, signed=True)
    _close(got, _reference(data, 3, 1.5, mask), 1e-12)
    bad = data.copy()
    bad[3, 3, 3] = np.inf
    with pytest.raises(InputError, match="NaN or infinite"):
        chunked_index_moments(da.from_array(bad, chunks=4), 2)
    with pytest.raises(InputError, match="all voxels are zero"):
        chunked_index_moments(da.zeros((6, 6, 6), chunks=3), 2)


@pytest.mark.parametrize("dtype", [np.float32, np.int16, np.float64])
def test_moment_pass_with_a_level_matches_the_numpy_path(dtype, monkeypatch):
    """max(f - level, 0) in the compiled row kernel = the numpy path's _weighted chunks (float32 rounding)."""
    rng = np.random.default_rng(7)
    x = (rng.random((40, 50, 60)) * 100).astype(dtype)
    fast = _volume.volume_index_moments(x, 4, level=30.0)
    monkeypatch.setattr(_volume, "_compiled_kernel", lambda *args: None)
    slow = _volume.volume_index_moments(x, 4, level=30.0)
    tol = 1e-12 if dtype == np.float64 else 1e-7
    assert np.abs(fast - slow).max() <= tol * np.abs(slow).max()
    y = x.astype(float)
    y[3, 4, 5] = np.nan
    assert np.isnan(_volume.volume_index_moments(y, 2, level=30.0)[0, 0, 0])  # NaN is not hidden by the level
