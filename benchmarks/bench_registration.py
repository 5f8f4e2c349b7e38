"""Rigid registration of volumes with a known truth, invpose beside ANTs and SimpleITK, pair by pair.

40 pairs ``x_b = R x_a + t`` (world mm) from two anatomies, each kind at four motions: 3 deg / 5 mm,
40 deg / 30 mm, 120 deg / 10 mm and 179 deg / 10 mm, each about its own random (oblique) axis through
the object's centre:

* MNI152 2009 T1 (nilearn's wheel, 1 mm, offline), used as a continuous image (cubic spline):

  - ``grid``: A on a 2 mm grid, B on a 2.5 mm grid cut 10 mm into the head at its lower end;
  - ``1mm``: A on the template's own 1 mm grid, B on 2 mm;
  - ``brain``: skull-stripped (nilearn's brain mask), each scan's grid the brain's bounding box (no
    background ring: the object fills the field of view);
  - ``padded``: A on a padded grid (60 mm of air around the head), B cropped tight to the head;
  - ``slab``: B keeps 55% of the moved head's extent in z (the top not scanned);
  - ``t2``: B a T2-like copy (white matter dark, CSF bright: ``1.1 - v`` inside the head);
  - ``tissue``: B a tissue-class image from nilearn's probability maps (0.6 GM + 1.0 WM; CSF, skull
    and scalp dark): another contrast;
  - ``bias``: B under a bias field 0.6-1.4 across x, with Rician noise 3% of the peak;
  - ``aniso``: B with 1 x 1 x 4 mm voxels;

* a CT-like solid of the Stanford bunny (``../shared/data/meshes/bunny.ply`` voxelized at 1/100 of
  its size, density rising with depth), A and B on grids with other voxel sizes and origins.

Every scan gets Rician background noise (2% of the peak unless said). A is fixed, B moving.

Methods: invpose's default (moments, checked against the images; exit 3 when undetermined),
``refine="intensity"``, SimpleITK Mattes MI from its moments initializer (the recipe of
``bench_intensity.py``), and ANTs (``antspyx``) ``Rigid`` and ``QuickRigid``. ANTs requires
scipy < 1.16 and cannot share an environment with invpose (scipy >= 1.17): it runs in a subprocess of
the Python named by ``--ants-python`` (or ``$INVPOSE_ANTS_PYTHON``), for example a venv made with
``python -m venv venv-ants && venv-ants/bin/pip install antspyx nibabel``. Its time is measured inside
that process, from reading the two files to the transform, as invpose's is from the paths.

Printed: per pair the rotation error (deg), the error at the object's centre (mm) and invpose's exit
code; per method the successes (<= 2 deg and <= 2 mm), the wrong answers returned with exit 0, the
median and max errors and the median wall time; then the issue's targets, met or not.

Run: ``python benchmarks/bench_registration.py [--folder DIR] [--quick] [--no-sitk] [--ants-python PY]
[--reuse-peers]`` (``--quick``: the 3 and 120 deg motions only, 20 pairs; ``--reuse-peers``: the peers'
results and times from the last run in the same folder, invpose rerun; say so where you quote them).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import nibabel
import numpy as np
from scipy import ndimage
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parent))
import invpose  # noqa: E402
from invpose.rotations import angle_between  # noqa: E402
from realistic_pairs import _grid, _rician  # noqa: E402

MOTIONS = ((3.0, 5.0), (40.0, 30.0), (120.0, 10.0), (179.0, 10.0))
KINDS = ("grid", "1mm", "brain", "padded", "slab", "t2", "tissue", "bias", "aniso", "bunny")
CROSS_CONTRAST = ("t2", "tissue", "bias")
ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Case:
    """One pair: its files, the truth ``x_b = R x_a + t`` and the point where mm errors are measured."""

    kind: str
    angle: float
    path_a: Path
    path_b: Path
    rotation: np.ndarray
    translation: np.ndarray
    centre: np.ndarray


class Source:
    """A continuous image (cubic spline of a 3-D array with its affine), sampled at world points."""

    def __init__(self, data: np.ndarray, affine: np.ndarray) -> None:
        self.data, self.affine = data.astype(np.float32), np.asarray(affine, float)
        self.coef = ndimage.spline_filter(self.data, order=3, output=np.float32)

    def at(self, world: np.ndarray) -> np.ndarray:
        idx = np.linalg.solve(self.affine[:3, :3], world.reshape(3, -1) - self.affine[:3, 3:4])
        out = ndimage.map_coordinates(self.coef, idx, order=3, mode="constant", cval=0.0, prefilter=False)
        return np.maximum(out, 0).reshape(world.shape[1:]).astype(np.float32)

    def box(self, frac: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
        """The world bounding box of the voxels above ``frac`` of the peak (corners, (8, 3)) and the centroid."""
        idx = np.argwhere(self.data > frac * self.data.max())
        lo, hi = idx.min(0), idx.max(0)
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])], float)
        w = corners @ self.affine[:3, :3].T + self.affine[:3, 3]
        return w, self.affine[:3, :3] @ idx.mean(0) + self.affine[:3, 3]


def _box_grid(points: np.ndarray, voxel, margin: float) -> tuple[np.ndarray, tuple[int, ...]]:
    """An axis-aligned grid (affine, shape) covering ``points`` (N, 3) with ``margin`` mm around."""
    vox = np.broadcast_to(np.asarray(voxel, float), (3,))
    lo, hi = points.min(0) - margin, points.max(0) + margin
    aff = np.diag([*vox, 1.0])
    aff[:3, 3] = lo
    return aff, tuple(int(np.ceil((hi[k] - lo[k]) / vox[k])) + 1 for k in range(3))


def _sources() -> dict[str, Source]:
    from nilearn import datasets

    t1 = datasets.load_mni152_template(resolution=1)
    v, aff = np.asarray(t1.get_fdata(), np.float32), t1.affine
    v /= v.max()
    mask = np.asarray(datasets.load_mni152_brain_mask(resolution=1).get_fdata() > 0.5)
    gm = np.asarray(datasets.load_mni152_gm_template(resolution=1).get_fdata(), np.float32)
    wm = np.asarray(datasets.load_mni152_wm_template(resolution=1).get_fdata(), np.float32)
    head = ndimage.binary_dilation(v > 0.08, iterations=1)
    return {
        "t1": Source(v, aff),
        "stripped": Source(v * mask, aff),
        "t2": Source(np.where(head, np.clip(1.1 - v, 0, None) * (v > 0.08), 0), aff),
        "tissue": Source(0.6 * gm + 1.0 * wm, aff),
        "bunny": _bunny(),
    }


def _bunny() -> Source:
    """The bunny as a solid phantom: density 0.3 at the surface rising to 1 with depth (CT-like)."""
    import trimesh

    mesh = trimesh.load(ROOT.parent / "shared" / "data" / "meshes" / "bunny.ply", force="mesh")
    mesh.apply_scale(180.0 / mesh.extents.max())  # a head-sized object, mm
    pitch = 1.0
    vox = mesh.voxelized(pitch).fill()
    solid = np.pad(vox.matrix.astype(np.float32), 4)
    depth = ndimage.distance_transform_edt(solid)
    data = np.where(solid > 0, 0.3 + 0.7 * np.clip(depth / 12.0, 0, 1), 0).astype(np.float32)
    data = ndimage.gaussian_filter(data, 0.7)
    aff = np.array(vox.transform, float)
    aff[:3, 3] -= 4 * pitch * np.ones(3)
    return Source(data, aff)


def _write(path: Path, data: np.ndarray, aff: np.ndarray, noise: float, rng: np.random.Generator) -> None:
    nibabel.save(nibabel.Nifti1Image(_rician(data, noise, rng), aff), path)


def make_cases(folder: Path, seed: int = 0) -> list[Case]:
    """Write the 40 pairs (``<kind>_<angle>_{a,b}.nii.gz``) into ``folder`` and return them (cached)."""
    meta = folder / "cases.json"
    if meta.exists():
        rows = json.loads(meta.read_text())
        if all(Path(r["path_a"]).exists() and Path(r["path_b"]).exists() for r in rows):
            return [Case(r["kind"], r["angle"], Path(r["path_a"]), Path(r["path_b"]), np.array(r["rotation"]),
                         np.array(r["translation"]), np.array(r["centre"])) for r in rows]
    rng = np.random.default_rng(seed)
    src = _sources()
    cases = []
    for kind in KINDS:
        for angle, shift_mm in MOTIONS:
            print(f"writing {kind} {angle:g} deg", file=sys.stderr, flush=True)
            cases.append(_make_case(folder, kind, angle, shift_mm, src, rng))
    meta.write_text(json.dumps([{"kind": c.kind, "angle": c.angle, "path_a": str(c.path_a), "path_b": str(c.path_b),
                                 "rotation": c.rotation.tolist(), "translation": c.translation.tolist(),
                                 "centre": c.centre.tolist()} for c in cases]))
    return cases


def _make_case(folder: Path, kind: str, angle: float, shift_mm: float, src: dict[str, Source],
               rng: np.random.Generator) -> Case:
    sa = src["bunny"] if kind == "bunny" else src["stripped"] if kind == "brain" else src["t1"]
    sb = {"t2": src["t2"], "tissue": src["tissue"]}.get(kind, sa)
    corners, centre = sa.box()
    axis = rng.normal(size=3)
    R = Rotation.from_rotvec(np.radians(angle) * axis / np.linalg.norm(axis)).as_matrix()
    shift = rng.normal(size=3)
    t = centre + shift_mm * shift / np.linalg.norm(shift) - R @ centre
    moved = corners @ R.T + t
    vox_a = {"1mm": 1.0, "bunny": 1.6}.get(kind, 2.0)
    margin_a = {"padded": 60.0, "brain": 0.0}.get(kind, 15.0)
    aff_a, shape_a = _box_grid(corners, vox_a, margin_a)
    vox_b = {"grid": 2.5, "aniso": (1.0, 1.0, 4.0), "bunny": (1.3, 1.9, 2.2)}.get(kind, 2.0)
    margin_b = {"padded": 0.0, "brain": 0.0}.get(kind, 15.0)
    aff_b, shape_b = _box_grid(moved, vox_b, margin_b)
    if kind == "grid":  # B's field of view cuts 10 mm into the head at its lower z end
        cut = int(np.ceil((margin_b + 10.0) / 2.5))
        aff_b[:3, 3] += aff_b[:3, 2] * cut
        shape_b = (*shape_b[:2], shape_b[2] - cut)
    if kind == "slab":
        shape_b = (*shape_b[:2], int(round(0.55 * shape_b[2])))
    va = sa.at(_grid(aff_a, shape_a))
    xb = _grid(aff_b, shape_b)
    vb = sb.at(np.einsum("ji,j...->i...", R, xb - t[:, None, None, None]))  # b(x) = source(R^T (x - t))
    noise_b = 0.02
    if kind == "bias":
        span = np.ptp(moved[:, 0]) / 2
        vb = vb * (1.0 + 0.4 * np.clip((xb[0] - moved[:, 0].mean()) / span, -1, 1)).astype(np.float32)
        noise_b = 0.03
    pa, pb = folder / f"{kind}_{int(angle)}_a.nii.gz", folder / f"{kind}_{int(angle)}_b.nii.gz"
    _write(pa, va, aff_a, 0.02, rng)
    _write(pb, vb, aff_b, noise_b, rng)
    return Case(kind, angle, pa, pb, R, t, centre)


# ------------------------------------------------------------------------------------------ methods


def _errors(case: Case, R: np.ndarray, t: np.ndarray) -> tuple[float, float]:
    c = case.centre
    return angle_between(R, case.rotation), float(np.linalg.norm(R @ c + t - (case.rotation @ c + case.translation)))


def run_invpose(case: Case, refine: str) -> tuple[np.ndarray, np.ndarray, int, float]:
    t0 = time.perf_counter()
    res = invpose.align(str(case.path_a), str(case.path_b), refine=refine)
    return res.rotation, res.translation, 3 if res.degenerate else 0, time.perf_counter() - t0


def run_sitk(case: Case) -> tuple[np.ndarray, np.ndarray, int, float]:
    from bench_intensity import sitk_rigid

    from invpose.density import Volume

    t0 = time.perf_counter()
    vols = []
    for p in (case.path_a, case.path_b):
        img = nibabel.load(p)
        vols.append(Volume(np.asarray(img.dataobj, dtype=np.float32), affine=img.affine, signed=True))
    R, t = sitk_rigid(SimpleNamespace(a=vols[0], b=vols[1]), "moments")
    return R, t, 0, time.perf_counter() - t0


#: Run by the ANTs Python: A fixed, B moving (ANTs' forward transform maps fixed points to moving points
#: in LPS, which is x_b = R x_a + t after the LPS <-> RAS flip).
_ANTS = r"""
import json, sys, time
import numpy as np
import ants
pa, pb, kind = sys.argv[1:4]
t0 = time.perf_counter()
fixed, moving = ants.image_read(pa), ants.image_read(pb)
reg = ants.registration(fixed, moving, type_of_transform=kind)
tx = ants.read_transform(reg["fwdtransforms"][0])
sec = time.perf_counter() - t0
p, c = np.asarray(tx.parameters, float), np.asarray(tx.fixed_parameters, float)
A = p[:9].reshape(3, 3)
flip = np.diag([-1.0, -1.0, 1.0])
R = flip @ A @ flip
t = flip @ (p[9:12] + c - A @ c)
print(json.dumps({"R": R.tolist(), "t": t.tolist(), "sec": sec}))
"""


def run_ants(path_a: Path, path_b: Path, python: str, kind: str) -> tuple[np.ndarray, np.ndarray, int, float]:
    """ANTs ``registration(type_of_transform=kind)`` run by ``python``: ``(R, t, 0, seconds)``, ``x_b = R x_a + t``."""
    out = subprocess.run([python, "-c", _ANTS, str(path_a), str(path_b), kind], capture_output=True,
                         text=True, check=True, timeout=1800)
    r = json.loads(out.stdout.strip().splitlines()[-1])
    return np.array(r["R"]), np.array(r["t"]), 0, float(r["sec"])


def ants_python(arg: str | None) -> str | None:
    """A Python that imports antspyx: ``arg``, ``$INVPOSE_ANTS_PYTHON`` or this one; None if none does."""
    py = arg or os.environ.get("INVPOSE_ANTS_PYTHON")
    if py is None:
        try:
            import ants  # noqa: F401
            return sys.executable
        except ImportError:
            return None
    ok = subprocess.run([py, "-c", "import ants"], capture_output=True).returncode == 0
    return py if ok else None


# ------------------------------------------------------------------------------------------- report


def _targets(tally: dict[str, list[tuple[Case, float, float, int, float]]]) -> None:
    default = tally.get("invpose")
    fine = tally.get("invpose --refine intensity")
    print("\nTargets (issue 19):")
    if fine:
        rows = [r for r in fine if r[0].kind != "slab"]  # every other pair shares >= 50% of the anatomy
        bad = [f"{c.kind} {c.angle:g}" for c, d, mm, code, _ in rows if not (d <= 0.5 and mm <= 1.0 and code == 0)]
        print(f"- --refine intensity: every pair with >= 50% overlap <= 0.5 deg and 1 mm: "
              f"{len(rows) - len(bad)}/{len(rows)}" + (f" (not: {', '.join(bad)})" if bad else " MET"))
        peers = {m: sum(d <= 2 and mm <= 2 for _, d, mm, _, _ in r) for m, r in tally.items() if "invpose" not in m}
        ours = sum(d <= 2 and mm <= 2 for _, d, mm, _, _ in fine)
        print(f"- success count above every peer's: {ours} against {peers}: "
              f"{'MET' if all(ours > v for v in peers.values()) else 'not met'}")
        for m in ("ANTs Rigid",):
            if m in tally:
                ants_t, ours_t = np.median([r[4] for r in tally[m]]), np.median([r[4] for r in fine])
                print(f"- median time <= ANTs Rigid's: {ours_t:.1f} s against {ants_t:.1f} s: "
                      f"{'MET' if ours_t <= ants_t else 'not met'}")
    if default:
        flips = [f"{c.kind} {c.angle:g}" for c, d, _, code, _ in default if d > 90 and code == 0]
        same = [r for r in default if r[0].kind not in CROSS_CONTRAST and r[0].kind != "slab"]
        cross = [r for r in default if r[0].kind in CROSS_CONTRAST]
        bad_same = [f"{c.kind} {c.angle:g} ({d:.1f} deg {mm:.1f} mm, exit {code})" for c, d, mm, code, _ in same
                    if not (d <= 3 and mm <= 3 and code == 0)]
        bad_cross = [f"{c.kind} {c.angle:g} ({d:.1f} deg, exit {code})" for c, d, _, code, _ in cross
                     if not (d <= 5 and code == 0)]
        loud = [f"{c.kind} {c.angle:g} ({d:.1f} deg)" for c, d, _, code, _ in default if d > 10 and code == 0]
        print(f"- default: no flips returned with exit 0: {'MET' if not flips else 'not met: ' + ', '.join(flips)}")
        print(f"- default: <= 3 deg and 3 mm with exit 0 on every same-contrast pair: {len(same) - len(bad_same)}/"
              f"{len(same)}" + (f" (not: {'; '.join(bad_same)})" if bad_same else " MET"))
        print(f"- default: <= 5 deg with exit 0 on cross-contrast pairs: {len(cross) - len(bad_cross)}/{len(cross)}"
              + (f" (not: {'; '.join(bad_cross)})" if bad_cross else " MET"))
        print(f"- default: every answer > 10 deg off exits 3: {'MET' if not loud else 'not met: ' + ', '.join(loud)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--folder", type=Path, default=None, help="where the pairs are written (kept: a rerun reads them)")
    ap.add_argument("--quick", action="store_true", help="the 3 and 120 deg motions only")
    ap.add_argument("--no-sitk", action="store_true", help="leave SimpleITK out")
    ap.add_argument("--ants-python", default=None, help="a Python with antspyx (default: $INVPOSE_ANTS_PYTHON)")
    ap.add_argument("--kinds", default=None, help="comma-separated subset of " + ",".join(KINDS))
    ap.add_argument("--reuse-peers", action="store_true",
                    help="take the peers' results from an earlier run's cache (FOLDER/results.json); invpose is rerun")
    args = ap.parse_args()
    folder = args.folder or Path(tempfile.mkdtemp(prefix="invpose_reg_"))
    folder.mkdir(parents=True, exist_ok=True)
    cases = make_cases(folder)
    if args.quick:
        cases = [c for c in cases if c.angle in (3.0, 120.0)]
    if args.kinds:
        cases = [c for c in cases if c.kind in args.kinds.split(",")]
    methods = {"invpose": lambda c: run_invpose(c, "moments"),
               "invpose --refine intensity": lambda c: run_invpose(c, "intensity")}
    if not args.no_sitk:
        methods["SimpleITK MI (moments init)"] = run_sitk
    py = ants_python(args.ants_python)
    if py is None:
        print("ANTs (antspyx) not found: its columns are left out (--ants-python PY, see the docstring)")
    else:
        methods["ANTs Rigid"] = lambda c: run_ants(c.path_a, c.path_b, py, "Rigid")
        methods["ANTs QuickRigid"] = lambda c: run_ants(c.path_a, c.path_b, py, "QuickRigid")
    print(f"{len(cases)} pairs in {folder}; success: <= 2 deg and <= 2 mm at the object's centre\n")
    print("| pair | " + " | ".join(methods) + " |")
    print("|---|" + "---|" * len(methods))
    tally: dict[str, list[tuple[Case, float, float, int, float]]] = {m: [] for m in methods}
    cache_file = folder / "results.json"
    cache = json.loads(cache_file.read_text()) if cache_file.exists() else {}
    for case in cases:
        cells = []
        for name, fn in methods.items():
            key = f"{name}|{case.path_a.name}"
            try:
                if args.reuse_peers and "invpose" not in name and key in cache:
                    R, t, code, sec = (np.array(cache[key]["R"]), np.array(cache[key]["t"]), cache[key]["code"],
                                       cache[key]["sec"])
                else:
                    R, t, code, sec = fn(case)
                    cache[key] = {"R": np.asarray(R).tolist(), "t": np.asarray(t).tolist(), "code": code, "sec": sec}
                    cache_file.write_text(json.dumps(cache))
                deg, mm = _errors(case, R, t)
            except Exception as exc:  # a method that fails on a pair is a failure, said in its cell
                deg, mm, code, sec = np.inf, np.inf, 1, np.nan
                cells.append(f"failed: {type(exc).__name__}")
                tally[name].append((case, deg, mm, code, sec))
                continue
            tally[name].append((case, deg, mm, code, sec))
            cells.append(f"{deg:.2f} / {mm:.1f}" + (", exit 3" if code == 3 else "") + f" ({sec:.1f} s)")
        print(f"| {case.kind} {case.angle:g} deg | " + " | ".join(cells) + " |", flush=True)
    print("\n| method | within 2 deg / 2 mm | wrong with exit 0 | exit 3 | median deg | max deg | median mm | "
          "median time |")
    print("|---|---|---|---|---|---|---|---|")
    for name, rows in tally.items():
        d = np.array([r[1] for r in rows])
        mm = np.array([r[2] for r in rows])
        ok = (d <= 2) & (mm <= 2)
        codes = np.array([r[3] for r in rows])
        sec = np.nanmedian([r[4] for r in rows])
        print(f"| {name} | {int(ok.sum())}/{len(rows)} | {int(np.sum(~ok & (codes == 0)))} | {int(np.sum(codes == 3))} "
              f"| {np.median(d):.2f} | {d.max():.1f} | {np.median(mm):.2f} | {sec:.1f} s |")
    _targets(tally)


if __name__ == "__main__":
    main()
