"""Chunked (dask) volume moments equal the in-memory ones; lazy readers; the checks of a lazy volume."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

da = pytest.importorskip("dask.array")

from invpose import central_moments, geometric_moments, io  # noqa: E402
from invpose.errors import InputError  # noqa: E402
from invpose.moments.chunked import as_dask_volume, chunked_index_moments  # noqa: E402
from invpose.objects3d.invariants import compute_invariants  # noqa: E402
from invpose.objects3d.pose import pose  # noqa: E402

# an affine with shear, translation and a negative determinant
AFFINE = np.array([[0.0, 0.9, 0.1, 3.0], [1.2, 0.0, 0.2, -1.0], [0.1, 0.0, -0.8, 2.0], [0, 0, 0, 1]])


def _rel_by_order(M: np.ndarray, ref: np.ndarray) -> float:
    """Largest |M - ref| of each total order n relative to the size of that order: the larger of the
    largest |ref| of order n and ``m0 r^n`` (``r`` the rms radius about the centroid; central moments
    of order 1 are zero)."""
    p, q, r = np.indices(ref.shape)
    n = p + q + r
    m0 = ref[0, 0, 0]
    c = np.array([ref[1, 0, 0], ref[0, 1, 0], ref[0, 0, 1]]) / m0
    rad = np.sqrt((ref[2, 0, 0] + ref[0, 2, 0] + ref[0, 0, 2]) / m0 - c @ c)
    worst = 0.0
    for k in range(ref.shape[0]):
        sel = n == k
        worst = max(worst, float(np.abs(M[sel] - ref[sel]).max() / max(np.abs(ref[sel]).max(), m0 * rad**k)))
    return worst


def _blob_volume(rng: np.random.Generator, shape: tuple[int, int, int]) -> np.ndarray:
    """A smooth asymmetric object plus noise (odd moments far from zero)."""
    idx = np.indices(shape).reshape(3, -1).T.astype(float)
    f = np.zeros(len(idx))
    for c, s in (([0.3, 0.4, 0.5], 0.15), ([0.7, 0.6, 0.4], 0.1), ([0.4, 0.7, 0.7], 0.08)):
        f += np.exp(-np.sum((idx / np.array(shape) - c) ** 2, axis=1) / (2 * s**2))
    return (f.reshape(shape) + 0.05 * rng.random(shape)).astype(np.float64)


@pytest.mark.parametrize("chunks", [(17, 23, 9), (40, 1, 30), (1, 50, 7), (40, 50, 30)])
@pytest.mark.parametrize("exact", [False, True])
def test_chunked_equals_in_memory_float64(rng, chunks, exact):
    v = _blob_volume(rng, (40, 50, 30))
    ref = geometric_moments(v, 8, affine=AFFINE, exact=exact)
    got = geometric_moments(da.from_array(v, chunks=chunks), 8, affine=AFFINE, exact=exact)
    assert _rel_by_order(got, ref) < 1e-12
    # and against an independent, direct evaluation at the world voxel centres (order 3, centre samples)
    if not exact:
        x = (AFFINE[:3, :3] @ np.indices(v.shape).reshape(3, -1) + AFFINE[:3, 3:]).T
        w = v.ravel() * abs(np.linalg.det(AFFINE[:3, :3]))
        direct = np.array([[[np.sum(w * x[:, 0] ** a * x[:, 1] ** b * x[:, 2] ** c) if a + b + c <= 3 else 0.0
                             for c in range(4)] for b in range(4)] for a in range(4)])
        assert _rel_by_order(geometric_moments(da.from_array(v, chunks=chunks), 3, affine=AFFINE), direct) < 1e-12


def test_chunked_float32_is_the_float64_sum(rng):
    v = _blob_volume(rng, (33, 20, 41)).astype(np.float32)
    ref64 = geometric_moments(v.astype(np.float64), 6, spacing=(0.5, 1.0, 2.0))
    got = geometric_moments(da.from_array(v, chunks=(8, 20, 13)), 6, spacing=(0.5, 1.0, 2.0))
    assert _rel_by_order(got, ref64) < 1e-12
    # the in-memory float32 path (float32 BLAS) agrees to float32 accuracy
    assert _rel_by_order(geometric_moments(v, 6, spacing=(0.5, 1.0, 2.0)), ref64) < 1e-5


def test_chunked_central_moments_pose_and_invariants(rng):
    v = _blob_volume(rng, (30, 36, 28))
    dv = da.from_array(v, chunks=(7, 36, 10))
    assert _rel_by_order(central_moments(dv, 6, affine=AFFINE), central_moments(v, 6, affine=AFFINE)) < 1e-10
    pa, pb = pose(v, affine=AFFINE), pose(dv, affine=AFFINE)
    assert not pa.degenerate and np.abs(pa.rotation - pb.rotation).max() < 1e-9
    ia = compute_invariants(v, 5, reflection_invariant=True, scale_invariant=True)
    ib = compute_invariants(dv, 5, reflection_invariant=True, scale_invariant=True)
    np.testing.assert_allclose(ib.values, ia.values, rtol=1e-9, atol=1e-12)


def test_chunked_checks_each_chunk():
    v = np.zeros((12, 10, 8))
    v[3, 4, 5] = 1.0
    ok = chunked_index_moments(da.from_array(v, chunks=4), 2)
    assert ok[0, 0, 0] == 1.0
    bad = v.copy()
    bad[11, 9, 7] = np.nan
    with pytest.raises(InputError, match="NaN"):
        geometric_moments(da.from_array(bad, chunks=4), 2)
    neg = v.copy()
    neg[0, 0, 0] = -0.5
    with pytest.raises(InputError, match="negative"):
        geometric_moments(da.from_array(neg, chunks=4), 2)
    assert geometric_moments(da.from_array(neg, chunks=4), 0, signed=True)[0, 0, 0] == pytest.approx(0.5)
    with pytest.raises(InputError, match="all voxels are zero"):
        geometric_moments(da.zeros((6, 6, 6), chunks=3), 2)
    with pytest.raises(InputError, match="3-D"):
        chunked_index_moments(da.ones((4, 4), chunks=2), 2)


def test_as_dask_volume_slabs(rng):
    v = _blob_volume(rng, (20, 16, 12)).astype(np.float32)
    d = as_dask_volume(v)
    assert d.chunks[1:] == ((16,), (12,))
    assert _rel_by_order(geometric_moments(d, 4), geometric_moments(v.astype(float), 4)) < 1e-12


def _write_all(tmp: Path, v: np.ndarray) -> dict[str, Path]:
    import nibabel
    import tifffile

    aff = np.diag([0.5, 0.7, 1.1, 1.0])
    aff[:3, 3] = [1, 2, 3]
    files = {"npy_c": tmp / "c.npy", "npy_f": tmp / "f.npy", "tif": tmp / "z.tif", "nii": tmp / "n.nii",
             "nii_scaled": tmp / "s.nii"}
    np.save(files["npy_c"], v)
    np.save(files["npy_f"], np.asfortranarray(v))
    tifffile.imwrite(files["tif"], v, compression="zlib")
    nibabel.save(nibabel.Nifti1Image(v, aff), files["nii"])
    img = nibabel.Nifti1Image(np.round(v * 1000).astype(np.int16), aff)
    img.header.set_slope_inter(0.001, 0.5)
    nibabel.save(img, files["nii_scaled"])
    return files


def test_lazy_readers_match_eager(rng, tmp_path):
    v = _blob_volume(rng, (21, 30, 25)).astype(np.float32)
    for kind, path in _write_all(tmp_path, v).items():
        eager = io.load(path, lazy=False)
        lazy = io.load(path, lazy=True)
        assert hasattr(lazy.data, "__dask_graph__"), kind
        assert lazy.data.dtype == eager.data.dtype, kind
        np.testing.assert_array_equal(np.asarray(lazy.data), np.asarray(eager.data))
        np.testing.assert_array_equal(lazy.affine, eager.affine)
        ref = geometric_moments(np.asarray(eager.data, dtype=np.float64), 4, affine=eager.affine)
        assert _rel_by_order(geometric_moments(lazy, 4), ref) < 1e-12, kind


def test_lazy_is_automatic_above_the_threshold(rng, tmp_path, monkeypatch):
    v = _blob_volume(rng, (10, 12, 14)).astype(np.float32)
    np.save(tmp_path / "v.npy", v)
    assert isinstance(io.load(tmp_path / "v.npy").data, np.ndarray)
    monkeypatch.setattr(io, "LAZY_BYTES", 1000)
    monkeypatch.setattr(io, "LAZY_CHUNK_BYTES", 2000)
    vol = io.load(tmp_path / "v.npy")
    assert hasattr(vol.data, "__dask_graph__") and vol.data.numblocks[0] > 1
    assert _rel_by_order(geometric_moments(vol, 3), geometric_moments(v.astype(float), 3)) < 1e-12
    # a lazy volume with NaN fails when its moments are taken (one line, as for an eager one)
    bad = v.copy()
    bad[9, 11, 13] = np.nan
    np.save(tmp_path / "bad.npy", bad)
    with pytest.raises(InputError, match="NaN"):
        geometric_moments(io.load(tmp_path / "bad.npy"), 3)
