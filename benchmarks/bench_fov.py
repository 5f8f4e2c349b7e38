"""Scans that do not cover the same anatomy, with a known rigid truth, side by side with ANTs.

Pairs built from the MNI152 2009 T1 template that nilearn's wheel ships (2 mm), moved by
``x_b = R x_a + t`` (15, 40 and 120 degrees about an oblique axis, a few mm), Rician noise:

* ``brain``: skull-stripped (nilearn's brain mask), each scan cropped to its own brain's bounding box
  (no background ring around the object);
* ``box``: each scan an 85% box inside the head's bounding box, about the same anatomy (tissue at every
  border; the two boxes cut the head differently);
* ``slab``: the full head against the moved head's lower 55% in z (the top not scanned);
* ``t2``: the head against a T2-like copy (white matter dark, CSF bright: ``1.1 - v`` inside the head);
* ``bias``: the head against a copy under a bias field 0.6-1.4 (linear across x).

Methods: invpose's default (moments, checked against the images), ``refine="intensity"``, and
ANTs (``antspyx``: ``ants.registration(type_of_transform="Rigid")``) where it is installed (extra
``bench``). Printed: the rotation error (deg) and the error at the brain centre (mm), the exit code
invpose's CLI would give (0 confident, 3 undetermined), and the wall time. Success: <= 2 deg and <= 2 mm.

Run: ``python benchmarks/bench_fov.py [--folder DIR] [--no-ants] [--ants-python PY]`` (ANTs runs from a
second Python, as in ``bench_registration.py``: it needs scipy < 1.16).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import nibabel as nib
import numpy as np
from scipy import ndimage
from scipy.spatial.transform import Rotation

import invpose
from invpose.rotations import angle_between

ANGLES = (15, 40, 120)
CENTRE = np.array([0.0, -18.0, 18.0])  # near the brain's centre, MNI mm


def _moved(vol: np.ndarray, R: np.ndarray, t: np.ndarray, aff_a: np.ndarray, shape_b, aff_b: np.ndarray) -> np.ndarray:
    """b(x) = a(R^T (x - t)) on b's grid (trilinear, zero outside)."""
    motion = np.block([[R.T, (-R.T @ t)[:, None]], [np.zeros((1, 3)), np.ones((1, 1))]])
    M = np.linalg.inv(aff_a) @ motion @ aff_b
    return ndimage.affine_transform(vol, M[:3, :3], M[:3, 3], output_shape=shape_b, order=1, cval=0.0)


def _crop(vol: np.ndarray, aff: np.ndarray, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    out = aff.copy()
    out[:3, 3] = aff[:3, :3] @ np.asarray(lo, float) + aff[:3, 3]
    return np.ascontiguousarray(vol[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]), out


def make_pairs(folder: Path) -> list[tuple[str, int, Path, Path, np.ndarray, np.ndarray]]:
    """Write the pairs as NIfTI files into ``folder``; return (kind, angle, path_a, path_b, R, t)."""
    from nilearn import datasets

    t1 = datasets.load_mni152_template(resolution=2)
    A, v = t1.affine, t1.get_fdata().astype(np.float32)
    brain = datasets.load_mni152_brain_mask(resolution=2).get_fdata() > 0.5
    rng = np.random.default_rng(0)

    def rician(x: np.ndarray) -> np.ndarray:
        return np.sqrt((x + rng.normal(0, 0.01, x.shape)) ** 2 + rng.normal(0, 0.01, x.shape) ** 2).astype(np.float32)

    idx = np.argwhere(brain)
    lo, hi = idx.min(0), idx.max(0) + 1
    c, half = (lo + hi) / 2, (hi - lo) * 0.85 / 2
    blo, bhi = np.floor(c - half).astype(int), np.ceil(c + half).astype(int)
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    pairs = []
    for ang in ANGLES:
        R = Rotation.from_rotvec(np.radians(ang) * axis).as_matrix()
        t = np.array([6.0, -4.0, 4.0])
        stripped = v * brain
        moved_mask = _moved(brain.astype(np.float32), R, t, A, v.shape, A) > 0.5
        m_idx = np.argwhere(moved_mask)
        scans = {
            "brain": (_crop(stripped, A, lo, hi),
                      _crop(_moved(stripped, R, t, A, v.shape, A), A, m_idx.min(0), m_idx.max(0) + 1)),
            "slab": ((v, A), (_moved(v, R, t, A, v.shape, A)[:, :, : int(0.55 * v.shape[2])], A)),
        }
        a_box = _crop(v, A, blo, bhi)
        shape = tuple(bhi - blo)
        b_aff = A.copy()
        b_aff[:3, 3] = R @ (A[:3, :3] @ c + A[:3, 3]) + t - A[:3, :3] @ (np.array(shape) - 1) / 2
        scans["box"] = (a_box, (_moved(v, R, t, A, shape, b_aff), b_aff))
        head = ndimage.binary_dilation(v > 0.08, iterations=1)
        t2 = np.where(head, np.clip(1.1 - v, 0, None) * (v > 0.08), 0).astype(np.float32)
        x = np.linspace(-1, 1, v.shape[0])[:, None, None]
        scans["t2"] = ((v, A), (_moved(t2, R, t, A, v.shape, A), A))
        scans["bias"] = ((v, A), (_moved(v, R, t, A, v.shape, A) * (1 + 0.4 * x), A))
        for kind, ((va, aa), (vb, ab)) in scans.items():
            pa, pb = folder / f"{kind}_{ang}_a.nii.gz", folder / f"{kind}_{ang}_b.nii.gz"
            nib.save(nib.Nifti1Image(rician(va), aa), pa)
            nib.save(nib.Nifti1Image(rician(vb), ab), pb)
            pairs.append((kind, ang, pa, pb, R, t))
    return pairs


def _errors(R: np.ndarray, t: np.ndarray, R_true: np.ndarray, t_true: np.ndarray) -> tuple[float, float]:
    return angle_between(R, R_true), float(np.linalg.norm(R @ CENTRE + t - (R_true @ CENTRE + t_true)))


def run_invpose(pa: Path, pb: Path, refine: str) -> tuple[np.ndarray, np.ndarray, int, float]:
    t0 = time.perf_counter()
    res = invpose.align(str(pa), str(pb), refine=refine)
    return res.rotation, res.translation, 3 if res.degenerate else 0, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--folder", type=Path, default=None, help="where the pairs are written (default: a temp dir)")
    ap.add_argument("--no-ants", action="store_true", help="leave ANTs out")
    ap.add_argument("--ants-python", default=None,
                    help="a Python with antspyx (default: $INVPOSE_ANTS_PYTHON or this one; see bench_registration.py)")
    args = ap.parse_args()
    folder = args.folder or Path(tempfile.mkdtemp(prefix="invpose_fov_"))
    folder.mkdir(parents=True, exist_ok=True)
    pairs = make_pairs(folder)
    methods = {"invpose": lambda pa, pb: run_invpose(pa, pb, "moments"),
               "invpose --refine intensity": lambda pa, pb: run_invpose(pa, pb, "intensity")}
    if not args.no_ants:
        from bench_registration import ants_python, run_ants

        py = ants_python(args.ants_python)
        if py is None:
            print("ANTs (antspyx) not found: its column is left out (--ants-python PY, see bench_registration.py)")
        else:
            methods["ANTs Rigid"] = lambda pa, pb: run_ants(pa, pb, py, "Rigid")
    print("| pair | " + " | ".join(methods) + " |")
    print("|---|" + "---|" * len(methods))
    tally: dict[str, list[tuple[bool, int, float]]] = {m: [] for m in methods}
    for kind, ang, pa, pb, R_true, t_true in pairs:
        cells = []
        for name, fn in methods.items():
            R, t, code, sec = fn(pa, pb)
            deg, mm = _errors(R, t, R_true, t_true)
            ok = deg <= 2.0 and mm <= 2.0
            tally[name].append((ok, code, sec))
            cells.append(f"{deg:.2f} deg {mm:.1f} mm, exit {code}, {sec:.1f} s")
        print(f"| {kind} {ang} deg | " + " | ".join(cells) + " |")
    print()
    for name, rows in tally.items():
        wrong_confident = sum(1 for ok, code, _ in rows if not ok and code == 0)
        print(f"SUMMARY | {name} | {sum(ok for ok, _, _ in rows)}/{len(rows)} within 2 deg / 2 mm | "
              f"{wrong_confident} wrong with exit 0 | median {np.median([s for _, _, s in rows]):.1f} s")


if __name__ == "__main__":
    main()
