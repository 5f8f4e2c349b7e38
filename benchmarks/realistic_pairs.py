"""Realistic volume pairs with a known rigid motion, built from real anatomy installable offline.

Source: the MNI152 2009 T1 template that nilearn's wheel ships (1 mm, brain, symmetric space), used
as a continuous image by cubic-spline interpolation. Each pair:

* ``a``: the template on a 2 mm grid over its own field of view, Rician background noise;
* ``b``: the template moved by ``x_b = R x_a + t`` (a known angle about a random axis, a translation
  of a few cm), sampled on another grid (2.5 mm or 1.5 x 1.5 x 3 mm voxels, trilinear or cubic
  spline, a field of view that follows the head's bounding box with a margin and is cut at one end),
  intensity scaled (and stored as int16 for some), Rician noise.

Nothing is stored in the repository; the files are written into a folder the caller gives.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import nibabel
import numpy as np
from scipy import ndimage
from scipy.spatial.transform import Rotation


@dataclass(frozen=True)
class Pair:
    """Two NIfTI files and the truth ``x_b = R x_a + t`` (world mm)."""

    name: str
    path_a: Path
    path_b: Path
    rotation: np.ndarray
    translation: np.ndarray
    centre: np.ndarray  # brain centroid in a's world frame: translation errors are measured there
    angle_deg: float


def template() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The MNI152 T1 template (1 mm) as float32 data, its affine, and its cubic-spline coefficients."""
    from nilearn import datasets

    img = datasets.load_mni152_template(resolution=1)
    data = np.asarray(img.get_fdata(), dtype=np.float32)
    return data, np.asarray(img.affine, dtype=float), ndimage.spline_filter(data, order=3, output=np.float32)


def _sample(src: tuple[np.ndarray, np.ndarray, np.ndarray], world: np.ndarray, order: int) -> np.ndarray:
    """Values of the template at world points (3, ...), spline ``order`` (1 or 3), 0 outside."""
    data, src_aff, coef = src
    idx = np.linalg.solve(src_aff[:3, :3], (world.reshape(3, -1) - src_aff[:3, 3:4]))
    values = coef if order == 3 else data
    out = ndimage.map_coordinates(values, idx, order=order, mode="constant", cval=0.0, prefilter=False)
    return out.reshape(world.shape[1:]).astype(np.float32)


def _grid(affine: np.ndarray, shape: tuple[int, int, int]) -> np.ndarray:
    ijk = np.indices(shape, dtype=float).reshape(3, -1)
    return (affine[:3, :3] @ ijk + affine[:3, 3:4]).reshape(3, *shape)


def _rician(x: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    return np.hypot(x + rng.normal(0, sigma, x.shape), rng.normal(0, sigma, x.shape)).astype(np.float32)


def make_pair(folder: Path, name: str, angle_deg: float, rng: np.random.Generator, *, voxel_b=(2.5, 2.5, 2.5),
              order_b: int = 1, cut_mm: float = 10.0, scale: float = 1.0, noise: float = 0.02, int16: bool = False,
              margin_mm: float = 15.0,
              src: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> Pair:
    """One realistic pair (see the module docstring); files ``<name>_a.nii.gz``, ``<name>_b.nii.gz``."""
    src = src if src is not None else template()
    data, aff = src[0], src[1]
    folder.mkdir(parents=True, exist_ok=True)
    inside = np.argwhere(data > 0.05 * data.max())
    lo, hi = inside.min(0), inside.max(0)
    w_lo = aff[:3, :3] @ lo + aff[:3, 3]
    w_hi = aff[:3, :3] @ hi + aff[:3, 3]
    centre_w = (aff[:3, :3] @ inside.mean(0) + aff[:3, 3])
    # a: 2 mm over the template's own field of view
    aff_a = np.diag([2.0, 2.0, 2.0, 1.0])
    aff_a[:3, 3] = aff[:3, 3]
    shape_a = tuple(int(np.floor((n - 1) / 2)) + 1 for n in data.shape)
    va = _sample(src, _grid(aff_a, shape_a), 3)
    va = _rician(np.maximum(va, 0), noise * float(data.max()), rng)
    # the motion: angle about a random axis through the brain centre, plus a shift
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    R = Rotation.from_rotvec(np.radians(angle_deg) * axis).as_matrix()
    shift = rng.uniform(-30, 30, 3)
    t = centre_w + shift - R @ centre_w
    # b's grid: the moved head's bounding box (corners moved) with a 15 mm margin, cut at its lower z end
    corners = np.array([[x, y, z] for x in (w_lo[0], w_hi[0]) for y in (w_lo[1], w_hi[1]) for z in (w_lo[2], w_hi[2])])
    moved = corners @ R.T + t
    b_lo, b_hi = moved.min(0) - margin_mm, moved.max(0) + margin_mm
    b_lo[2] += cut_mm + margin_mm  # the field of view cuts into the object at one end
    vox = np.asarray(voxel_b, dtype=float)
    shape_b = tuple(int(np.ceil((b_hi[k] - b_lo[k]) / vox[k])) + 1 for k in range(3))
    aff_b = np.diag([*vox, 1.0])
    aff_b[:3, 3] = b_lo
    xb = _grid(aff_b, shape_b)
    xa = np.einsum("ji,j...->i...", R, xb - t[:, None, None, None])  # R^T (x_b - t)
    vb = _sample(src, xa, order_b)
    sigma = noise * float(data.max())
    if order_b == 1:
        vb = _rician(np.maximum(vb, 0), sigma, rng) * scale
    else:  # resliced with a spline after reconstruction: Gaussian-like noise, undershoot, negative values
        vb = (vb + rng.normal(0, sigma, vb.shape).astype(np.float32)) * scale
    if int16:
        vb = np.round(vb * (1000.0 / max(scale, 1e-9))).astype(np.int16)
    pa, pb = folder / f"{name}_a.nii.gz", folder / f"{name}_b.nii.gz"
    nibabel.save(nibabel.Nifti1Image(va, aff_a), pa)
    nibabel.save(nibabel.Nifti1Image(vb, aff_b), pb)
    return Pair(name, pa, pb, R, t, centre_w, float(angle_deg))


def _cached(folder: Path, key: str) -> list[Pair] | None:
    """The pairs written by an earlier run with the same parameters (their truth is in ``pairs.json``)."""
    import json

    f = folder / "pairs.json"
    if not f.exists():
        return None
    meta = json.loads(f.read_text())
    if meta.get("key") != key:
        return None
    if not all(Path(p["path_a"]).exists() and Path(p["path_b"]).exists() for p in meta["pairs"]):
        return None
    return [Pair(p["name"], Path(p["path_a"]), Path(p["path_b"]), np.array(p["rotation"]), np.array(p["translation"]),
                 np.array(p["centre"]), p["angle_deg"]) for p in meta["pairs"]]


def standard_pairs(folder: Path, seed: int = 0, angles=(0, 15, 30, 45, 60, 90, 120, 150, 165, 179)) -> list[Pair]:
    """The benchmark's set: one pair per angle, grids/interpolation/scales/cuts varied across them
    (cached in ``folder``: a second run with the same seed and angles reads the files)."""
    import json

    key = f"v2 seed={seed} angles={list(angles)}"
    cached = _cached(folder, key)
    if cached is not None:
        return cached
    pairs = _make_standard(folder, seed, angles)
    records = [
        {"name": p.name, "path_a": str(p.path_a), "path_b": str(p.path_b), "rotation": p.rotation.tolist(),
         "translation": p.translation.tolist(), "centre": p.centre.tolist(), "angle_deg": p.angle_deg}
        for p in pairs
    ]
    (folder / "pairs.json").write_text(json.dumps({"key": key, "pairs": records}))
    return pairs


def _make_standard(folder: Path, seed: int, angles) -> list[Pair]:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(seed)
    src = template()
    variants = [
        dict(voxel_b=(2.5, 2.5, 2.5), order_b=1),
        dict(voxel_b=(1.5, 1.5, 3.0), order_b=3, scale=0.7),
        dict(voxel_b=(2.0, 2.0, 2.0), order_b=3, scale=1.3, int16=True),
        dict(voxel_b=(3.0, 3.0, 3.0), order_b=1, cut_mm=20.0),
        dict(voxel_b=(2.5, 2.5, 2.5), order_b=1, noise=0.05, margin_mm=60.0, scale=3.0),
    ]
    return [make_pair(folder, f"pair{k:02d}_{int(a):03d}deg", a, rng, src=src, **variants[k % len(variants)])
            for k, a in enumerate(angles)]


def errors(pair: Pair, R: np.ndarray, t: np.ndarray) -> tuple[float, float]:
    """Rotation error (deg) and translation error at the brain centre (mm)."""
    from invpose.rotations import angle_between

    d = angle_between(pair.rotation, R) if np.linalg.det(R) > 0 else float("nan")
    c = pair.centre
    return float(d), float(np.linalg.norm((R @ c + t) - (pair.rotation @ c + pair.translation)))
