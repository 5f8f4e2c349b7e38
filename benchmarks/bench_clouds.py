"""Point clouds as scanners give them: invpose against the registration peers, pairs with known truth.

Pairs: the bunny, the rabbit (trimesh's test models, ``../shared/data/meshes``), the fsaverage5 left
pial surface (nilearn ships it) and a near-symmetric ellipsoid (semi-axes 1, 0.75, 0.55 with one
bump of 2%), each sampled twice independently (20k surface points per side), b moved by a random
rotation of 35-175 deg and a shift (``x_b = R x_a + t``). Cases: resampled; noise 0.5% and 1% of the
bounding-box diagonal on both sides; b decimated to 10%; 5% and 20% uniform outliers in b's bounding
box; b cropped to 90/75/50% of its points by a half-space cut (a scanner that sees one side); "scan
noise" 0.5% and 1% on b alone (a noisy scan against clean samples of the model: not among issue 20's
cases, added after; the other pairs are drawn as before).

Methods: invpose's default (``align(a, b)``: ``refine="icp"`` for point sets), ``refine="moments"`` (the
default before), ICP alone from the identity (small_gicp's GICP, and Open3D's point-to-plane ICP), and
Open3D FPFH + RANSAC + point-to-plane ICP and FPFH + FGR (fast global registration) + point-to-plane ICP
where open3d imports (the ``bench`` extra brings both peers). ``--methods`` runs a subset. Success:
rotation error <= 2 deg and the error at a's centroid <= 1% of the bounding-box diagonal; "exit 3"
counts the degenerate answers (right for the ellipsoid, a failure to decide elsewhere).

Run: ``python benchmarks/bench_clouds.py [--quick] [--seeds 2] [--points 20000]`` (``--quick``: the bunny,
one seed, no Open3D: under 2 minutes); ``--backends``: only the ICP libraries (small_gicp, the scipy
fallback, Open3D's point-to-plane ICP) on five bunny cases, inside ``align`` and alone. Open3D needs
``libusb-1.0`` on Linux (open3d-cpu does not import without it).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _summary import met, summary  # noqa: E402

import invpose  # noqa: E402
from invpose.rotations import angle_between  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "meshes"
CASES = ("resampled", "noise 0.5%", "noise 1%", "decimated 10%", "outliers 5%", "outliers 20%",
         "crop 90%", "crop 75%", "crop 50%", "scan noise 0.5%", "scan noise 1%")
ELLIPSOID_CASES = ("resampled", "noise 0.5%", "crop 90%")


def meshes(quick: bool) -> dict[str, trimesh.Trimesh]:
    out = {"bunny": trimesh.load(DATA / "bunny.ply", force="mesh")}
    if quick:
        return out
    out["rabbit"] = trimesh.load(DATA / "rabbit.obj", force="mesh")
    try:
        import nibabel
        from nilearn import datasets

        g = nibabel.load(datasets.fetch_surf_fsaverage("fsaverage5")["pial_left"])
        out["pial"] = trimesh.Trimesh(g.darrays[0].data.astype(float), g.darrays[1].data, process=False)
    except ImportError:
        print("nilearn not importable: no fsaverage5 pial pairs")
    e = trimesh.creation.icosphere(subdivisions=5)
    u = e.vertices / np.linalg.norm(e.vertices, axis=1, keepdims=True)
    bump = 1 + 0.02 * np.exp((u @ np.array([0.6, 0.64, 0.48]) - 1) / 0.1)
    e.vertices = u * bump[:, None] * [1.0, 0.75, 0.55]
    out["ellipsoid"] = e
    return out


def make_pair(mesh: trimesh.Trimesh, case: str, n: int, rng: np.random.Generator):
    """(a, b, R, t): two independent samplings, b moved, then the case applied to b (noise: both)."""
    a = np.asarray(trimesh.sample.sample_surface(mesh, n, seed=int(rng.integers(1 << 30)))[0])
    b = np.asarray(trimesh.sample.sample_surface(mesh, n, seed=int(rng.integers(1 << 30)))[0])
    diag = float(np.linalg.norm(np.ptp(a, axis=0)))
    if case.startswith("noise"):
        s = float(case.split()[1].rstrip("%")) / 100 * diag
        a, b = a + rng.normal(scale=s, size=a.shape), b + rng.normal(scale=s, size=b.shape)
    elif case.startswith("scan noise"):  # a noisy scan (b) against clean samples of the model (a)
        b = b + rng.normal(scale=float(case.split()[2].rstrip("%")) / 100 * diag, size=b.shape)
    elif case.startswith("decimated"):
        b = b[rng.choice(len(b), len(b) // 10, replace=False)]
    elif case.startswith("crop"):
        keep = float(case.split()[1].rstrip("%")) / 100
        u = rng.normal(size=3)
        h = b @ (u / np.linalg.norm(u))
        b = b[h <= np.quantile(h, keep)]
    elif case.startswith("outliers"):
        frac = float(case.split()[1].rstrip("%")) / 100
        lo, hi = b.min(axis=0), b.max(axis=0)
        b = np.r_[b, lo + rng.random((int(frac * len(b)), 3)) * (hi - lo)]
    angle = np.radians(rng.uniform(35, 175))
    axis = rng.normal(size=3)
    R = Rotation.from_rotvec(angle * axis / np.linalg.norm(axis)).as_matrix()
    t = rng.normal(size=3) * diag
    return a, b @ R.T + t, R, t, diag


def run_invpose(a, b, refine):
    res = invpose.align(a, b) if refine is None else invpose.align(a, b, refine=refine)
    return res.rotation, res.translation, res.degenerate, res


def run_small_gicp(a, b, diag):
    import small_gicp

    res = small_gicp.align(b, a, registration_type="GICP", downsampling_resolution=diag / 100,
                           max_correspondence_distance=diag / 10, num_threads=2, max_iterations=60)
    T = res.T_target_source
    return T[:3, :3], T[:3, 3], False, None


def _open3d_features(a, b, diag):
    """Open3D's inputs of a feature-based global registration: both clouds voxel-downsampled (voxel =
    diagonal / 40) with normals and FPFH features."""
    import open3d as o3d

    voxel = diag / 40
    reg = o3d.pipelines.registration

    def prep(x):
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(x)).voxel_down_sample(voxel)
        pc.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * voxel, max_nn=30))
        f = reg.compute_fpfh_feature(pc, o3d.geometry.KDTreeSearchParamHybrid(radius=5 * voxel, max_nn=100))
        return pc, f

    return (*prep(a), *prep(b), voxel)


def _open3d_icp(a, b, voxel, T0):
    """Open3D's point-to-plane ICP on the full clouds from ``T0`` (pairs within 0.4 voxel)."""
    import open3d as o3d

    reg = o3d.pipelines.registration
    full_a = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(a))
    full_b = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(b))
    full_b.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=voxel, max_nn=30))
    icp = reg.registration_icp(full_a, full_b, 0.4 * voxel, T0, reg.TransformationEstimationPointToPlane())
    T = np.asarray(icp.transformation)
    return T[:3, :3], T[:3, 3], False, None


def run_open3d(a, b, diag):
    """FPFH + RANSAC (100k iterations, confidence 0.999, pairs within 1.5 voxel) + point-to-plane ICP."""
    import open3d as o3d

    reg = o3d.pipelines.registration
    pa, fa, pb, fb, voxel = _open3d_features(a, b, diag)
    ransac = reg.registration_ransac_based_on_feature_matching(
        pa, pb, fa, fb, True, 1.5 * voxel, reg.TransformationEstimationPointToPoint(False), 3,
        [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9), reg.CorrespondenceCheckerBasedOnDistance(1.5 * voxel)],
        reg.RANSACConvergenceCriteria(100000, 0.999))
    return _open3d_icp(a, b, voxel, ransac.transformation)


def run_open3d_icp_alone(a, b, diag):
    """Open3D's point-to-plane ICP from the identity, as small_gicp's "ICP alone": pairs within a tenth of
    the diagonal, b's normals from 30 neighbours within diagonal / 20, at most 60 iterations."""
    import open3d as o3d

    reg = o3d.pipelines.registration
    pa = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(a))
    pb = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(b))
    pb.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=diag / 20, max_nn=30))
    icp = reg.registration_icp(pa, pb, diag / 10, np.eye(4), reg.TransformationEstimationPointToPlane(),
                               reg.ICPConvergenceCriteria(max_iteration=60))
    T = np.asarray(icp.transformation)
    return T[:3, :3], T[:3, 3], False, None


def run_open3d_fgr(a, b, diag):
    """FPFH + fast global registration (Zhou et al. 2016; pairs within 1.5 voxel, as RANSAC's, the
    other options Open3D 0.20's defaults) + the same point-to-plane ICP."""
    import open3d as o3d

    reg = o3d.pipelines.registration
    pa, fa, pb, fb, voxel = _open3d_features(a, b, diag)
    fgr = reg.registration_fgr_based_on_feature_matching(
        pa, pb, fa, fb, reg.FastGlobalRegistrationOption(maximum_correspondence_distance=1.5 * voxel))
    return _open3d_icp(a, b, voxel, fgr.transformation)


def methods(quick: bool):
    out = {"invpose default": lambda a, b, d: run_invpose(a, b, None),
           "invpose moments": lambda a, b, d: run_invpose(a, b, "moments")}
    try:
        import small_gicp  # noqa: F401
        out["ICP alone (small_gicp)"] = run_small_gicp
    except ImportError:
        print("small_gicp not importable: no 'ICP alone' column")
    if not quick:
        try:
            import open3d  # noqa: F401
            out["Open3D FPFH+RANSAC+ICP"] = run_open3d
            out["Open3D FGR+ICP"] = run_open3d_fgr
            out["ICP alone (Open3D)"] = run_open3d_icp_alone
        except ImportError as exc:
            print(f"open3d not importable ({exc}): no Open3D column")
    return out


def backends(n: int) -> None:
    """The ICP library inside ``align(refine="icp")`` and alone: small_gicp against the scipy fallback
    (the import made to fail, as without the extra) and against Open3D's point-to-plane ICP, in turns."""
    from invpose.objects3d import icp
    from invpose.rotations import matrix_from_rotvec

    mesh = meshes(True)["bunny"]
    times: dict[str, list[float]] = defaultdict(list)
    for case in ("resampled", "noise 0.5%", "outliers 20%", "crop 75%", "crop 50%"):
        a, b, R, t, diag = make_pair(mesh, case, n, np.random.default_rng(11))
        R0 = matrix_from_rotvec([0.01, -0.01, 0.015]) @ R  # one ICP from about 1 deg off
        for _rep in range(2):
            for engine in ("small_gicp", "scipy"):
                real = sys.modules.pop("small_gicp", None)
                if engine == "scipy":
                    sys.modules["small_gicp"] = None  # type: ignore[assignment]
                try:
                    t0 = time.perf_counter()
                    res = invpose.align(a, b, refine="icp")
                    t1 = time.perf_counter()
                    step = icp.register(icp.Cloud(a, engine), icp.Cloud(b, engine), R0, t, max_distance=0.02 * diag)
                    t2 = time.perf_counter()
                finally:
                    sys.modules.pop("small_gicp", None)
                    if real is not None:
                        sys.modules["small_gicp"] = real
                times[f"align {engine}"].append(t1 - t0)
                times[f"one ICP {engine}"].append(t2 - t1)
                print(f"{case:13s} {engine:10s} align {t1 - t0:5.2f} s err {angle_between(res.rotation, R):.3f} deg "
                      f"({res.refine['backend']}) | one ICP {t2 - t1:5.2f} s "
                      f"err {angle_between(step.rotation, R):.3f} deg")
            try:
                import open3d as o3d
            except ImportError:
                continue
            reg = o3d.pipelines.registration
            T0 = np.eye(4)
            T0[:3, :3], T0[:3, 3] = R0, t
            t0 = time.perf_counter()
            pa = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(a))
            pb = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(b))
            pb.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(20))
            out = reg.registration_icp(pa, pb, 0.02 * diag, T0, reg.TransformationEstimationPointToPlane(),
                                       reg.ICPConvergenceCriteria(max_iteration=30))
            times["one ICP open3d"].append(time.perf_counter() - t0)
            print(f"{case:13s} open3d     one point-to-plane ICP {times['one ICP open3d'][-1]:5.2f} s err "
                  f"{angle_between(np.asarray(out.transformation)[:3, :3], R):.3f} deg")
    print("\nmedians: " + ", ".join(f"{k} {statistics.median(v):.2f} s" for k, v in times.items()))
    ratio = statistics.median(times["align scipy"]) / statistics.median(times["align small_gicp"])
    summary("bench_clouds: align(refine='icp') scipy fallback / small_gicp", f"{ratio:.2f}x", "small_gicp", "-",
            "fallback within 2x", met(ratio <= 2.0))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--seeds", type=int, default=None)
    ap.add_argument("--points", type=int, default=20000)
    ap.add_argument("--backends", action="store_true", help="only the ICP libraries side by side")
    ap.add_argument("--first-seed", type=int, default=0, help="seeds from this one (2 on: held out from the defaults)")
    ap.add_argument("--cases", default=None, help="comma-separated cases to run (default: all), e.g. 'crop 50%%'")
    ap.add_argument("--methods", default=None,
                    help="comma-separated beginnings of the method labels to run (default: all), e.g. 'invpose d'")
    args = ap.parse_args(argv)
    if args.backends:
        backends(args.points)
        return
    seeds = args.seeds or (1 if args.quick else 2)
    runs = methods(args.quick)
    if args.methods:
        wanted = [w.strip().lower() for w in args.methods.split(",")]
        runs = {k: v for k, v in runs.items() if any(k.lower().startswith(w) for w in wanted)}
    rows: dict[tuple[str, str], list] = defaultdict(list)
    for name, mesh in meshes(args.quick).items():
        for case in (ELLIPSOID_CASES if name == "ellipsoid" else CASES):
            if args.cases and case not in [c.strip() for c in args.cases.split(",")]:
                continue
            group = "near-symmetric ellipsoid" if name == "ellipsoid" else (
                "crop 75% / 50%" if case in ("crop 75%", "crop 50%") else case)
            for seed in range(args.first_seed, args.first_seed + seeds):
                rng = np.random.default_rng([seed, CASES.index(case), len(name)])
                a, b, R, t, diag = make_pair(mesh, case, args.points, rng)
                c = a.mean(axis=0)
                for label, fn in runs.items():  # in turns: the machine's load hits every method alike
                    t0 = time.perf_counter()
                    try:
                        Re, te, degenerate, res = fn(a, b, diag)
                        err = angle_between(Re, R) if not degenerate else float("nan")
                        terr = float(np.linalg.norm(Re @ c + te - (R @ c + t))) / diag if not degenerate else np.nan
                    except Exception as exc:  # a peer that fails counts as a failure, with its message
                        print(f"  {label} failed on {name} {case}: {type(exc).__name__}: {exc}")
                        degenerate, err, terr, res = False, float("nan"), float("nan"), None
                    wall = time.perf_counter() - t0
                    ok = bool(err <= 2.0 and terr <= 0.01)
                    extra = ""
                    if res is not None and isinstance(res.refine, dict) and "overlap" in res.refine:
                        extra = (f" overlap a {res.refine['overlap']['a']:.2f} b {res.refine['overlap']['b']:.2f}"
                                 f" amb {res.refine['ambiguity']:.2f}")
                    print(f"{name:9s} {case:14s} s{seed} {label:24s} err {err:8.3f} deg {100 * terr:7.3f}% "
                          f"{'exit3' if degenerate else ('ok' if ok else 'FAIL'):5s} {wall:6.2f} s{extra}", flush=True)
                    rows[(group, label)].append((ok, degenerate, err, wall))
    print_table(rows, list(runs))


def print_table(rows, labels) -> None:
    groups = list(dict.fromkeys(g for g, _ in rows))
    print("\n| case | " + " | ".join(labels) + " |")
    print("|---|" + "---|" * len(labels))
    total = {lab: [] for lab in labels}
    for g in groups:
        cells = []
        for lab in labels:
            r = rows[(g, lab)]
            total[lab] += r
            cells.append(_cell(r))
        print(f"| {g} | " + " | ".join(cells) + " |")
    print("| all | " + " | ".join(_cell(total[lab]) for lab in labels) + " |")
    print("| median wall time | " + " | ".join(f"{statistics.median(w for *_, w in total[lab]):.2f} s"
                                            for lab in labels) + " |")
    if "invpose default" in total:
        ours = total["invpose default"]
        right = sum(ok for ok, *_ in ours) + sum(d for _, d, *_ in rows.get(("near-symmetric ellipsoid",
                                                                               "invpose default"), []))
        peer = total.get("Open3D FPFH+RANSAC+ICP")
        summary("bench_clouds: invpose default, right or exit 3 on the ellipsoid", f"{right}/{len(ours)}",
                f"Open3D FPFH+RANSAC+ICP {sum(ok for ok, *_ in peer)}/{len(peer)}" if peer else "-", "-",
                "above Open3D's successes", met(peer is None or right > sum(ok for ok, *_ in peer)))
        if peer:  # the time target: under half of Open3D's median wall time, in the same run
            ours_t, peer_t = statistics.median(w for *_, w in ours), statistics.median(w for *_, w in peer)
            summary("bench_clouds: median wall time, invpose default", f"{ours_t:.3f} s",
                    f"Open3D FPFH+RANSAC+ICP {peer_t:.3f} s", f"{ours_t / peer_t:.2f}", "< 0.5",
                    met(ours_t < 0.5 * peer_t))


def _cell(r) -> str:
    ok = sum(o for o, *_ in r)
    deg = sum(d for _, d, *_ in r)
    errs = [e for _, _, e, _ in r if np.isfinite(e)]
    med = f", median {statistics.median(errs):.3g} deg" if errs else ""
    return f"{ok}/{len(r)}" + (f" ({deg} exit 3)" if deg else "") + med


if __name__ == "__main__":
    main()
