"""Out-of-core volume moments: peak memory and time per voxel for 256^3, 512^3 and 1024^3 float32.

Each volume (a sum of three separable anisotropic Gaussian blobs, asymmetric) is written to disk as a
``.npy`` file slab by slab (never whole in memory), then measured in a fresh child process so that its
peak resident set size (``VmHWM``, or ``ru_maxrss`` off Linux) is the moments' alone:

* ``moments``: ``invpose.io.load(path, lazy=True)`` (a dask array read slab by slab) and
  ``invpose.geometric_moments(vol, order)``: dask's threaded scheduler, chunks of
  ``io.LAZY_CHUNK_BYTES`` (8 MiB); a warm-up call on a tiny array first (dask's one-off setup);
* anchor ``read+sum``: one plain pass over the same file (``np.fromfile`` slab by slab + ``np.sum``),
  the least any out-of-core pass can cost; the ratio moments / read+sum is printed;
* for the sizes that fit (<= 512^3 by default): the in-memory path on the whole array (``np.load``).

The mass and first moments are checked against float64 sums taken while writing. The files are in the
page cache right after writing (warm reads); a cold disk adds its read time to both lines alike.
Needs 4 GiB of free disk for 1024^3 (``--dir``, default the system temp dir); files are removed
afterwards unless ``--keep``.

Run: ``python benchmarks/bench_outofcore.py [--sizes 256 512 1024] [--order 3] [--dir /tmp]``
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

BLOBS = (  # (centre as a fraction of the size, sigma as a fraction of the size, amplitude)
    ((0.40, 0.45, 0.50), (0.12, 0.08, 0.10), 1.0),
    ((0.62, 0.55, 0.42), (0.06, 0.09, 0.05), 0.8),
    ((0.45, 0.65, 0.62), (0.05, 0.05, 0.08), 0.6),
)


def _gauss(n: int, c: float, s: float, idx: np.ndarray) -> np.ndarray:
    return np.exp(-0.5 * ((idx - c * (n - 1)) / (s * n)) ** 2)


def write_volume(path: Path, n: int, slab: int = 16) -> dict[str, float]:
    """Write an n^3 float32 .npy slab by slab; return its mass and centroid (float64 sums)."""
    ax = np.arange(n, dtype=np.float64)
    factors = [tuple(_gauss(n, c[k], s[k], ax) for k in range(3)) + (a,) for c, s, a in BLOBS]
    m0 = 0.0
    m1 = np.zeros(3)
    with open(path, "wb") as f:
        np.lib.format.write_array_header_1_0(f, {"descr": "<f4", "fortran_order": False, "shape": (n, n, n)})
        for i0 in range(0, n, slab):
            i1 = min(n, i0 + slab)
            block = np.zeros((i1 - i0, n, n), dtype=np.float32)
            for gx, gy, gz, a in factors:
                block += (a * gx[i0:i1, None, None] * gy[None, :, None] * gz[None, None, :]).astype(np.float32)
            b64 = block.astype(np.float64)
            m0 += b64.sum()
            m1 += [np.einsum("ijk,i->", b64, ax[i0:i1]), np.einsum("ijk,j->", b64, ax), np.einsum("ijk,k->", b64, ax)]
            f.write(block.tobytes())
    return {"mass": m0, "centroid": (m1 / m0).tolist()}


def _rss_mib() -> float:
    """Peak resident set size of this process image in MiB: ``VmHWM`` from /proc (Linux), else
    ``ru_maxrss`` (which on Linux also keeps the parent's RSS at the time of the fork)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: KiB; macOS: bytes


def child(path: str, what: str, order: int) -> None:
    """Measure one thing on one file in this (fresh) process and print one JSON line."""
    import dask.array  # noqa: F401  (imports are not part of the timing)

    from invpose import geometric_moments, io

    geometric_moments(dask.array.ones((8, 8, 8), chunks=4), order)  # warm-up: dask's first-call setup
    baseline = _rss_mib()
    t0 = time.perf_counter()
    if what == "moments":
        vol = io.load(path, lazy=True)
        M = geometric_moments(vol, order)
        centroid = np.array([M[1, 0, 0], M[0, 1, 0], M[0, 0, 1]]) / M[0, 0, 0]
        out = {"mass": float(M[0, 0, 0]), "centroid": centroid.tolist()}
    elif what == "inmemory":
        arr = np.load(path)
        M = geometric_moments(arr, order)
        out = {"mass": float(M[0, 0, 0])}
    else:  # read+sum anchor
        with open(path, "rb") as f:
            version = np.lib.format.read_magic(f)
            if version == (1, 0):
                shape, _, dtype = np.lib.format.read_array_header_1_0(f)
            else:
                shape, _, dtype = np.lib.format.read_array_header_2_0(f)
            offset = f.tell()
        plane = shape[1] * shape[2]
        step = max(1, (64 << 20) // (plane * dtype.itemsize))
        total = 0.0
        for i0 in range(0, shape[0], step):
            n = min(step, shape[0] - i0)
            block = np.fromfile(path, dtype, n * plane, offset=offset + i0 * plane * dtype.itemsize)
            total += float(block.sum(dtype=np.float64))
        out = {"mass": total}
    out.update({"seconds": time.perf_counter() - t0, "peak_rss_mib": _rss_mib(), "baseline_rss_mib": baseline})
    print(json.dumps(out))


def _run_child(path: Path, what: str, order: int) -> dict[str, float]:
    cmd = [sys.executable, __file__, "--child", str(path), "--what", what, "--order", str(order)]
    res = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 512, 1024])
    ap.add_argument("--order", type=int, default=3)
    ap.add_argument("--dir", default=tempfile.gettempdir())
    ap.add_argument("--inmemory-max", type=int, default=512, help="largest size also run in memory")
    ap.add_argument("--keep", action="store_true")
    ap.add_argument("--child")
    ap.add_argument("--what", default="moments")
    args = ap.parse_args()
    if args.child:
        if args.what == "write":
            print(json.dumps(write_volume(Path(args.child), args.order)))
        else:
            child(args.child, args.what, args.order)
        return
    workdir = Path(tempfile.mkdtemp(prefix="invpose-bench-", dir=args.dir))
    need = 4 * max(args.sizes) ** 3 + (1 << 28)
    if shutil.disk_usage(workdir).free < need:
        raise SystemExit(f"need {need / 2**30:.1f} GiB free in {workdir}")
    print(f"out-of-core moments, order {args.order}, float32 .npy, {os.cpu_count()} CPUs, files in {workdir}")
    print(
        f"{'size':>6} {'GiB':>6} {'what':>10} {'s':>8} {'ns/voxel':>9} {'peak RSS MiB':>13} {'(imports)':>10}"
        f" {'ratio':>7}  check"
    )
    try:
        for n in args.sizes:
            path = workdir / f"vol{n}.npy"
            truth = _run_child(path, "write", n)  # written by a child: this process stays small
            anchor = _run_child(path, "readsum", args.order)
            rows = [("read+sum", anchor), ("moments", _run_child(path, "moments", args.order))]
            if n <= args.inmemory_max:
                rows.append(("in-memory", _run_child(path, "inmemory", args.order)))
            for what, r in rows:
                check = f"mass rel. err {abs(r['mass'] - truth['mass']) / truth['mass']:.1e}"
                if "centroid" in r:
                    centroid_err = np.abs(np.subtract(r['centroid'], truth['centroid'])).max()
                    check += f", centroid err {centroid_err:.1e} voxels"
                print(
                    f"{n:>5}^3 {4 * n**3 / 2**30:6.3f} {what:>10} {r['seconds']:8.2f} {r['seconds'] / n**3 * 1e9:9.2f} "
                    f"{r['peak_rss_mib']:13.0f} {r['baseline_rss_mib']:10.0f}"
                    f" {r['seconds'] / anchor['seconds']:7.2f}  {check}"
                )
            path.unlink()
    finally:
        if not args.keep:
            shutil.rmtree(workdir, ignore_errors=True)


if __name__ == "__main__":
    main()
