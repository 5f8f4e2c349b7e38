"""Run the benchmarks in one go and write what they print into ``docs/performance.md``.

Each benchmark is its own script (run as a subprocess, so one failing does not stop the others); its
stdout goes into a section of the page, with the machine's CPU count, the date, the command and its
wall time. ``--only`` picks benchmarks by name; ``--quick`` passes the quick settings listed below
(smaller or fewer cases; the page says so).

Run: ``python benchmarks/run_all.py [--quick] [--only moments align warp ...] [--out docs/performance.md]``.
The full set takes about an hour on a 2-core machine (bench_calib_peers alone ~30 min).
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

from _summary import PREFIX

HERE = Path(__file__).resolve().parent
#: name -> (script, arguments, quick arguments): what the benchmark compares
BENCHMARKS: dict[str, tuple[str, list[str], list[str], str]] = {
    "moments": ("bench_moments.py", [], ["--size", "192", "--repeat", "5", "--subdivisions", "6"],
                "volume/mesh/image moments vs np.sum, scikit-image, trimesh, OpenCV; order-20 invariants vs ZMPY3D"),
    "align": ("bench_align.py", ["--only-speed"], ["--only-speed"], "align vs two pose() calls and the moment passes"),
    "warp": ("bench_warp.py", [], ["--size", "1024"], "exact warps vs OpenCV and scipy"),
    "real": ("bench_real.py", [], ["--quick"], "align on realistic MNI152 pairs vs SimpleITK"),
    "intensity": ("bench_intensity.py", [], ["--angles", "15", "120"], "the intensity finish vs SimpleITK's recipes"),
    "retrieval": ("bench_retrieval.py", ["--order", "6"], ["--order", "6"], "shape retrieval vs ZMPY3D"),
    "camera": ("bench_camera.py", [], ["--quick"], "camera rotation (Kanatani) on synthetic views"),
    "camera_real": ("bench_camera_real.py", [], ["--quick"], "camera rotation under real lighting vs SIFT"),
    "listing": ("bench_listing.py", [], ["--repeats", "20"], "Listing's plane fit at 0.5 / 1 deg noise"),
    "selfcalib": ("bench_selfcalib.py", [], [], "self-calibration methods on synthetic trials"),
    "calib_peers": ("bench_calib_peers.py", [], ["--skip-stacked"], "self-calibration vs PoseLib"),
    "outofcore": ("bench_outofcore.py", [], [], "out-of-core moments (dask)"),
    "import": ("bench_import.py", [], ["--runs", "5"], "start-up: import invpose and invpose --help vs import numpy"),
    "clouds": ("bench_clouds.py", [], ["--quick"], "point clouds vs Open3D FPFH+RANSAC+ICP, FGR, ICP alone"),
    "noise_floor": ("icp_noise_floor.py", [], [], "the ICP finish on noisy clouds vs the Cramer-Rao bound"),
    "scan_combos": ("bench_scan_combos.py", [], ["--seeds", "1"], "a partial noisy scan with outliers vs the mesh"),
    "mesh_pairs": ("bench_mesh_pairs.py", [], ["--seeds", "1"], "meshes that are no copies: moments vs the default"),
}


def _load() -> str:
    try:
        return " / ".join(f"{x:.1f}" for x in os.getloadavg()) + " (1 / 5 / 15 min)"
    except OSError:  # pragma: no cover - not available
        return "unknown"


def run_one(name: str, quick: bool, timeout: float) -> tuple[str, float, int, str]:
    script, args, quick_args, _ = BENCHMARKS[name]
    cmd = [sys.executable, str(HERE / script), *(quick_args if quick else args)]
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=HERE.parent)
        out, rc = p.stdout + (f"\n(stderr tail)\n{p.stderr[-1500:]}" if p.returncode else ""), p.returncode
    except subprocess.TimeoutExpired as exc:
        out, rc = (exc.stdout or b"").decode() if isinstance(exc.stdout, bytes) else (exc.stdout or ""), 124
    return " ".join(["python", f"benchmarks/{script}", *cmd[2:]]), time.perf_counter() - t0, rc, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", nargs="*", choices=sorted(BENCHMARKS), default=None)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=str(HERE.parent / "docs" / "performance.md"))
    ap.add_argument("--timeout", type=float, default=3600.0, help="seconds per benchmark")
    args = ap.parse_args()
    names = args.only or list(BENCHMARKS)
    parts = [f"# Performance\n\nWritten by `python benchmarks/run_all.py{' --quick' if args.quick else ''}"
             f"{' --only ' + ' '.join(names) if args.only else ''}` on {time.strftime('%Y-%m-%d')}: "
             f"{os.cpu_count()} CPUs, {platform.machine()}, Python {platform.python_version()}. "
             f"Load average when it started: {_load()}. "
             "Figures are what each script printed. The development machine is shared by several sessions at "
             "once: wall times are inflated (and multithreaded code gains little), so compare the ratios within "
             "one script's run, whose figures are timed in turns, not absolute times across runs or pages. "
             "Each benchmark's docstring says what it measures.\n"]
    rows: list[str] = []  # the SUMMARY lines of every benchmark, in order
    for name in names:
        cmd, dt, rc, out = run_one(name, args.quick, args.timeout)
        status = "" if rc == 0 else f" (exit {rc})"
        print(f"{name}: {dt:.0f} s{status}", file=sys.stderr, flush=True)
        rows += [line[len(PREFIX):] for line in out.splitlines() if line.startswith(PREFIX)]
        out = "\n".join(line for line in out.splitlines() if not line.startswith(PREFIX))
        parts.append(f"## {name}: {BENCHMARKS[name][3]}\n\n`{cmd}`, {dt:.0f} s{status}\n\n```\n{out.strip()}\n```\n")
    if rows:
        table = ["## Summary", "", "Every figure below that has a goal or a peer, in one table (each row is printed by "
                 "its benchmark as a `SUMMARY` line; the sections below hold the full output).", "",
                 "| work | ours | anchor | ratio | goal | status |", "|---|---|---|---|---|---|",
                 *[f"| {r} |" for r in rows], ""]
        parts.insert(1, "\n".join(table))
    Path(args.out).write_text("\n".join(parts), encoding="utf-8")
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
