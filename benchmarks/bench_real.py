"""``invpose align`` on realistic medical data, side by side with SimpleITK, in one run.

Sections (each printed as a table):

1. Realistic volume pairs (``realistic_pairs.py``: the MNI152 T1 template moved by known rigid
   motions 0-179 deg, resliced onto other grids, trilinear/cubic, field of view cut at one end or
   widened, intensity scaled, int16, Rician or Gaussian noise): invpose with its shipped defaults
   (the files as a user passes them), invpose ``refine="intensity"``, SimpleITK Mattes-MI rigid
   registration from ``CenteredTransformInitializer(MOMENTS)`` and from
   ``CenteredVersorTransformInitializer`` (success = within 1 deg). Also the reported uncertainty
   against the true error (the calibration of ``UNCERTAINTY_GAIN`` and ``INTENSITY_K_*``).
2. Intensity scale: one pair's B scaled x0.5, x2 and x1000 (int16): the answer's change from x1.
3. Surfaces: fsaverage5 left vs right pial (GIfTI) with ``allow_reflection`` (angle to the
   mid-sagittal mirror) and by default (a proper rotation); a rotated GIfTI copy; a mesh against its
   re-exported watertight copy.
4. Time: ``align`` of two 256^3 float32 scanner volumes (background model on) against the two
   order-4 moment passes it needs (``geometric_moments`` on the raw arrays), medians of 9 calls timed in
   turns.

Run: ``python benchmarks/bench_real.py [--quick] [--folder /tmp/invpose_real]`` (needs nilearn and
SimpleITK; the pairs are generated once into the folder and reused).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import nibabel
import numpy as np
from _summary import met, summary

sys.path.insert(0, str(Path(__file__).resolve().parent))

import invpose  # noqa: E402
from invpose.density import Volume  # noqa: E402
from invpose.objects3d.align import INTENSITY_K_MM, INTENSITY_K_ROT, TRANSLATION_GAIN, UNCERTAINTY_GAIN  # noqa: E402
from invpose.rotations import angle_between  # noqa: E402
from realistic_pairs import Pair, errors, standard_pairs  # noqa: E402


def _raw(path: Path) -> Volume:
    img = nibabel.load(path)
    return Volume(np.asarray(img.dataobj, dtype=np.float32), affine=img.affine, signed=True)


def _timed(fn):  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    try:
        out = fn()
    except Exception as exc:  # a column that fails says so and is counted as a failure
        return None, time.perf_counter() - t0, f"{type(exc).__name__}: {str(exc)[:80]}"
    return out, time.perf_counter() - t0, ""


def volume_pairs(pairs: list[Pair], with_sitk: bool) -> None:
    from bench_intensity import sitk_rigid

    cols = ["invpose (defaults)", "invpose --refine intensity"]
    if with_sitk:
        cols += ["SimpleITK MI (moments init)", "SimpleITK MI (versor init)"]
    print("\n## 1. Realistic MNI152 pairs: error deg / mm at the brain centre (time s)\n")
    print("| pair | " + " | ".join(cols) + " |")
    print("|---|" + "---|" * len(cols))
    table: dict[str, list[tuple[float, float]]] = {c: [] for c in cols}
    calib: dict[str, list[tuple[float, float, float, float]]] = {"moments": [], "intensity": []}
    for p in pairs:
        cells = []
        path_a, path_b = str(p.path_a), str(p.path_b)
        runs = [
            ("invpose (defaults)", lambda a=path_a, b=path_b: invpose.align(a, b)),
            ("invpose --refine intensity", lambda a=path_a, b=path_b: invpose.align(a, b, refine="intensity")),
        ]
        if with_sitk:
            pr = SimpleNamespace(a=_raw(p.path_a), b=_raw(p.path_b))
            runs += [
                ("SimpleITK MI (moments init)", lambda pr=pr: sitk_rigid(pr, "moments")),
                ("SimpleITK MI (versor init)", lambda pr=pr: sitk_rigid(pr, "versor")),
            ]
        for name, fn in runs:
            out, dt, err = _timed(fn)
            if out is None:
                cells.append(f"failed ({err})")
                table[name].append((np.inf, np.inf))
                continue
            R, t = (out.rotation, out.translation) if hasattr(out, "rotation") else out
            d, mm = errors(p, R, t)
            table[name].append((d, mm))
            cells.append(f"{d:.3f} / {mm:.2f} ({dt:.1f})")
            if hasattr(out, "uncertainty") and out.uncertainty:
                key = "intensity" if out.refine.get("method") == "intensity" else "moments"
                calib[key].append((d, out.uncertainty["rotation_deg"], mm, out.uncertainty["translation"]))
        print(f"| {p.name} | " + " | ".join(cells) + " |", flush=True)
    print("\n| method | max deg | median deg | max mm | within 1 deg |")
    print("|---|---|---|---|---|")
    for c in cols:
        e = np.array(table[c])
        within = int(np.sum(e[:, 0] <= 1))
        print(f"| {c} | {e[:, 0].max():.3f} | {np.median(e[:, 0]):.3f} | {e[:, 1].max():.2f} | {within}/{len(e)} |")
        goal, ok = {"invpose (defaults)": ("every pair <= 3 deg / 3 mm, median <= 1.5 deg",
                                           e[:, 0].max() <= 3 and e[:, 1].max() <= 3 and np.median(e[:, 0]) <= 1.5),
                    "invpose --refine intensity": ("every pair <= 0.2 deg / 0.3 mm",
                                                   e[:, 0].max() <= 0.2 and e[:, 1].max() <= 0.3)}.get(c, ("-", None))
        summary(f"{len(e)} realistic MNI152 pairs: {c}", f"max {e[:, 0].max():.3f} deg, median "
                f"{np.median(e[:, 0]):.3f} deg, max {e[:, 1].max():.2f} mm", "-", f"within 1 deg {within}/{len(e)}",
                goal, "-" if ok is None else met(bool(ok)))
    print(f"\nUncertainty calibration (true / reported; goal 0.5..2). Gains: moments {UNCERTAINTY_GAIN} "
          f"(translation {TRANSLATION_GAIN}), "
          f"intensity K_ROT {INTENSITY_K_ROT}, K_MM {INTENSITY_K_MM}")
    for key, rows in calib.items():
        if rows:
            r = np.array(rows)
            rot, tr = r[:, 0] / r[:, 1], r[:, 2] / r[:, 3]
            rot_ok = int(np.sum((rot >= 0.5) & (rot <= 2)))
            tr_ok = int(np.sum((tr >= 0.5) & (tr <= 2)))
            print(f"- {key}: rotation ratios {np.round(rot, 2).tolist()} (in range {rot_ok}/{len(r)}); "
                  f"translation ratios {np.round(tr, 2).tolist()} (in range {tr_ok}/{len(r)})")


def intensity_scale(pair: Pair, folder: Path) -> None:
    print("\n## 2. Intensity scale of B (same pair): change of the answer from x1\n")
    img = nibabel.load(pair.path_b)
    data = np.asarray(img.dataobj, dtype=np.float32)
    base = invpose.align(str(pair.path_a), str(pair.path_b))
    print("| B intensity | rotation change deg | translation change mm | error deg |")
    print("|---|---|---|---|")
    as_int16 = np.round(np.clip(data * 1000, -32768, 32767)).astype(np.int16)
    for label, arr in [("x0.5", data * 0.5), ("x2", data * 2.0), ("x1000 int16", as_int16)]:
        f = folder / f"scaled_{label.split()[0]}.nii.gz"
        nibabel.save(nibabel.Nifti1Image(arr, img.affine), f)
        r = invpose.align(str(pair.path_a), str(f))
        d_rot = angle_between(base.rotation, r.rotation)
        d_mm = np.linalg.norm(base.translation - r.translation)
        print(f"| {label} | {d_rot:.2e} | {d_mm:.2e} | {errors(pair, r.rotation, r.translation)[0]:.3f} |")


def surfaces(folder: Path) -> None:
    import trimesh
    from nilearn import datasets

    from invpose.rotations import random_rotoreflection

    print("\n## 3. Surfaces\n")
    fs = datasets.fetch_surf_fsaverage("fsaverage5")
    L, Rt = fs["pial_left"], fs["pial_right"]
    mirror = np.diag([-1.0, 1.0, 1.0])
    r1 = invpose.align(L, Rt, allow_reflection=True)
    r0 = invpose.align(L, Rt)
    from_mirror = angle_between(mirror, r1.rotation) if r1.reflection else float("nan")
    print(f"- fsaverage5 pial left vs right, allow_reflection: reflection {r1.reflection}, "
          f"{from_mirror:.2f} deg from the mid-sagittal mirror")
    print(f"- same, default: det R = {np.linalg.det(r0.rotation):+.0f}, warnings: {list(r0.warnings)}")
    rng = np.random.default_rng(5)
    R = random_rotoreflection(rng, False)
    t = rng.uniform(-20, 20, 3)
    g = nibabel.load(L)
    v = g.agg_data("pointset")
    moved = nibabel.gifti.GiftiImage(darrays=[
        nibabel.gifti.GiftiDataArray((v @ R.T + t).astype(np.float32), intent="NIFTI_INTENT_POINTSET"),
        nibabel.gifti.GiftiDataArray(g.agg_data("triangle").astype(np.int32), intent="NIFTI_INTENT_TRIANGLE")])
    f = folder / "pial_left_moved.gii"
    nibabel.save(moved, f)
    r = invpose.align(L, str(f))
    print(f"- rotated GIfTI copy: {angle_between(R, r.rotation):.2e} deg")
    data = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "meshes" / "rabbit.obj"
    if data.exists():
        m = trimesh.load(data, force="mesh")
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, t
        m2 = m.copy()
        m2.apply_transform(T)
        out = folder / "rabbit_reexported.ply"
        m2.export(out)
        r = invpose.align(str(data), str(out))
        modes = [i["mode"] for i in r.inputs]
        print(f"- rabbit.obj (open: {not m.is_watertight}) vs re-exported copy (watertight: "
              f"{trimesh.load(out).is_watertight}): {angle_between(R, r.rotation):.2e} deg, modes {modes}")


def timing(n: int = 256, repeats: int = 9) -> None:
    print(
        f"\n## 4. Time: align of two {n}^3 float32 scanner volumes vs the moment passes it needs"
        f" (median of {repeats}, in turns)\n"
    )
    rng = np.random.default_rng(0)
    from invpose import datasets

    base = datasets.sample_volume(shape=(n, n, n)).data.astype(np.float32)
    noise = np.abs(rng.normal(0, 0.01, base.shape)).astype(np.float32)  # a non-negative noise floor
    a = Volume(base + noise, scan=True)
    b = Volume(np.ascontiguousarray(np.flip(base, 0)) + noise, scan=True)

    invpose.align(a, b)  # first call: the compiled kernels load from the disk cache
    times: dict[str, list[float]] = {"moments": [], "align": []}
    fns = {"moments": lambda: (invpose.geometric_moments(a.data, 4), invpose.geometric_moments(b.data, 4)),
           "align": lambda: invpose.align(a, b)}
    for _ in range(repeats):  # in turns: a change of machine load hits both alike
        for key, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[key].append(time.perf_counter() - t0)
    t_mom, t_align = (float(np.median(times[k])) for k in ("moments", "align"))
    print(f"| two order-4 moment passes | align (background auto) | ratio (goal <= 1.5) |\n|---|---|---|\n"
          f"| {1e3 * t_mom:.0f} ms | {1e3 * t_align:.0f} ms | {t_align / t_mom:.2f} |")
    summary(f"align(a, b), two {n}^3 float32 scanner volumes, background model on", f"{1e3 * t_align:.0f} ms",
            f"two order-4 moment passes (raw arrays) {1e3 * t_mom:.0f} ms", f"{t_align / t_mom:.2f}x", "<= 1.5x",
            met(t_align / t_mom <= 1.5))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--folder", default=str(Path(tempfile.gettempdir()) / "invpose_real"))
    ap.add_argument("--quick", action="store_true", help="four pairs, no SimpleITK columns")
    ap.add_argument("--skip", nargs="*", default=[], choices=["pairs", "scale", "surfaces", "timing"])
    args = ap.parse_args()
    folder = Path(args.folder)
    import os

    print(f"# bench_real: {time.strftime('%Y-%m-%d')}, {os.cpu_count()} CPUs")
    pairs = standard_pairs(folder)
    if args.quick:
        pairs = pairs[::3]
    if "pairs" not in args.skip:
        volume_pairs(pairs, with_sitk=not args.quick)
    if "scale" not in args.skip:
        intensity_scale(pairs[1], folder)
    if "surfaces" not in args.skip:
        surfaces(folder)
    if "timing" not in args.skip:
        timing()


if __name__ == "__main__":
    main()
