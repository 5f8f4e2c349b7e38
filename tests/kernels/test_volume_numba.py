"""The numba kernel of the volume moment pass against the pure-numpy (BLAS) path: the same moments and
the same value checks for every dtype it takes, edge values included (-0.0, NaN, inf, all zero)."""

from __future__ import annotations

import numpy as np
import pytest

import invpose
from invpose import _accel
from invpose.errors import InputError
from invpose.moments import _volume
from invpose.moments._volume import volume_index_moments

pytestmark = pytest.mark.skipif(_volume._compiled_kernel() is None, reason="numba not installed")


def _numpy_path(data, order, **kw):
    kernel = _volume._compiled_kernel
    try:
        _volume._compiled_kernel = lambda *args: None
        return volume_index_moments(data, order, value_range=True, **kw)
    finally:
        _volume._compiled_kernel = kernel


def _close(a, b, rtol):
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * np.abs(b).max())


@pytest.mark.parametrize("dtype, rtol", [(np.float64, 1e-12), (np.float32, 1e-6), (np.uint8, 1e-6),
                                         (np.uint16, 1e-6), (np.int16, 1e-6), (bool, 1e-6)])
@pytest.mark.parametrize("exact", [False, True])
def test_kernel_equals_the_blas_path(dtype, rtol, exact):
    rng = np.random.default_rng(0)
    raw = rng.random((13, 11, 9)) * (1 if dtype in (np.float64, np.float32, bool) else 200)
    data = (raw > 0.5) if dtype is bool else raw.astype(dtype)
    for order in (3, 10):  # 4 orders: no padding; 11 orders: padded to 12
        m, r = volume_index_moments(data, order, exact, value_range=True)
        ref, rr = _numpy_path(data, order, exact=exact)
        _close(m, ref, rtol)
        assert r.vmin == 0.0 and r.vmax >= rr.vmax >= rr.vmin >= r.vmin  # bounds of a non-negative volume


def test_negative_and_signed_zero_values_get_their_exact_range():
    data = np.random.default_rng(1).random((8, 7, 6))
    data[2, 3, 4] = -0.0  # a sign bit but not a negative value: no note
    m, r = volume_index_moments(data, 2, value_range=True)
    assert (r.vmin, r.vmax) == (float(data.min()), float(data.max()))
    assert not invpose.density.check_value_range(data, r.vmin, r.vmax, False)
    data[1, 1, 1] = -1e-3
    m, r = volume_index_moments(data, 2, value_range=True)
    assert (r.vmin, r.vmax) == (-1e-3, float(data.max()))
    s = np.zeros((8, 7, 6), np.int16)
    s[0, 0, 0] = -5
    assert volume_index_moments(s, 1, value_range=True)[1].vmin == -5


@pytest.mark.parametrize("bad", ["nan", "inf", "zero"])
def test_kernel_reports_what_the_numpy_path_reports(bad):
    data = np.random.default_rng(2).random((9, 8, 7)).astype(np.float32)
    if bad == "zero":
        data[:] = 0
    else:
        data[3, 2, 1] = np.nan if bad == "nan" else np.inf
    with pytest.raises(InputError) as fast:
        invpose.geometric_moments(data, 3)
    kernel = _volume._compiled_kernel
    try:
        _volume._compiled_kernel = lambda *args: None
        with pytest.raises(InputError) as slow:
            invpose.geometric_moments(data, 3)
    finally:
        _volume._compiled_kernel = kernel
    assert str(fast.value) == str(slow.value)


def test_threaded_planes_equal_one_thread(monkeypatch):
    data = np.random.default_rng(3).random((129, 128, 128)).astype(np.float32)
    many = volume_index_moments(data, 4)
    monkeypatch.setattr(_volume, "_threads", lambda: 1)
    np.testing.assert_array_equal(many, volume_index_moments(data, 4))


def test_one_shot_processes_do_not_start_numba_for_small_work(monkeypatch):
    """set_one_shot: while numba is not imported, a kernel is handed out only for a call that saves more
    than numba's start-up; once numba is imported, always; the API (not one-shot) always."""
    import sys

    monkeypatch.setitem(_accel._ONE_SHOT, "on", True)
    monkeypatch.delitem(sys.modules, "numba")  # as in a fresh CLI process (restored after the test)
    assert _volume._compiled_kernel(256**3) is None  # saves ~50 ms: not worth ~1.5 s of start-up
    assert _volume._compiled_kernel(2048**3) is not None  # saves ~26 s
    monkeypatch.undo()
    assert "numba" in sys.modules and _volume._compiled_kernel(10) is not None
    monkeypatch.setitem(_accel._ONE_SHOT, "on", False)
    monkeypatch.delitem(sys.modules, "numba")
    assert _volume._compiled_kernel(10) is not None
