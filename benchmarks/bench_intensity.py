"""Benchmark of the intensity finish on a real brain template, side by side with
SimpleITK's own rigid pipelines.

Pairs: nilearn's MNI152 2009 T1 template at 2 mm (A, shipped in nilearn's wheel: offline) and a copy
moved by a known rigid motion (15, 60, 120, 179 degrees about random axes, about the brain's
centroid plus a 5-10 mm shift), resampled (trilinear) onto another grid (2.5 mm, 88^3, centred on the
moved brain), both with Rician noise (2% of the maximum). Columns, every one registering the same
pair with Mattes mutual information:

(a) SimpleITK from ``CenteredTransformInitializer(..., MOMENTS)`` (centres of mass, no rotation),
    the versor optimized in place: SimpleITK's standard rigid recipe;
(b) the same from ``CenteredVersorTransformInitializer`` (principal axes, no sign fixing);
(c) :func:`invpose.objects3d.intensity.refine_intensity` from the TRUE pose perturbed by 2-3 degrees
    and 2 mm (what a moment start gives; ``align(refine="intensity")`` starts from the moment pose);
(d) ``invpose.align`` (the current moment pose) followed by ``refine_intensity``, where ``align``
    runs on the pair.

Errors: rotation angle of ``R R_true^T`` (degrees) and displacement of A's brain centroid
``|R c + t - (R_true c + t_true)|`` (mm); success = within 1 degree. Time: wall seconds per pair
(and CPU seconds of this process, all threads), this machine.

Run: ``python benchmarks/bench_intensity.py [--angles 15 60 120 179] [--seed 0] [--no-align]``.
Needs nilearn (not an invpose dependency) and SimpleITK (the ``[medical]`` extra).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from invpose.datasets import rotoreflected_volume
from invpose.density import Volume
from invpose.objects3d._itk import image_from_volume, motion_of, require_sitk
from invpose.objects3d.intensity import _intensity_centroid as intensity_centroid, refine_intensity

NOISE = 0.02  # Rician noise sigma, fraction of the template's maximum
GRID_B = (88, 88, 88), 2.5  # shape, voxel size (mm) of the moving grid


@dataclass(frozen=True)
class Pair:
    """A realistic pair: ``b`` is ``a`` carried by ``x_b = rotation @ x_a + translation``."""

    a: Volume
    b: Volume
    rotation: np.ndarray
    translation: np.ndarray
    centre: np.ndarray  # A's brain centroid (noise-free template), where translation errors are measured
    angle: float


def _rician(clean: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """Magnitude of the clean signal plus complex Gaussian noise: Rician, as MRI magnitude images."""
    return np.hypot(clean + rng.normal(0.0, sigma, clean.shape), rng.normal(0.0, sigma, clean.shape)).astype(np.float32)


def template() -> Volume:
    """nilearn's MNI152 2009 T1 template, 2 mm (99 x 117 x 95), float32, its RAS affine."""
    from nilearn import datasets

    img = datasets.load_mni152_template(resolution=2)
    return Volume(np.asarray(img.dataobj, dtype=np.float32), affine=np.asarray(img.affine, dtype=float))


def make_pair(clean: Volume, angle: float, rng: np.random.Generator) -> Pair:
    """The template moved by ``angle`` degrees about a random axis, resampled onto grid B, noisy."""
    axis = rng.normal(size=3)
    r = Rotation.from_rotvec(np.radians(angle) * axis / np.linalg.norm(axis)).as_matrix()
    c = intensity_centroid(clean)
    shift = rng.normal(size=3)
    t = c + (5.0 + 5.0 * rng.random()) * shift / np.linalg.norm(shift) - r @ c
    shape, vox = GRID_B
    aff_b = np.diag([vox, vox, vox, 1.0])
    aff_b[:3, 3] = r @ c + t - vox * (np.asarray(shape) - 1) / 2
    moved = rotoreflected_volume(clean, r, t, shape, affine=aff_b, order=1)
    sigma = NOISE * float(clean.data.max())
    a = Volume(_rician(clean.data, sigma, rng), affine=clean.affine)
    b = Volume(_rician(np.asarray(moved.data), sigma, rng), affine=aff_b)
    return Pair(a, b, r, t, c, angle)


def errors(pair: Pair, r: np.ndarray, t: np.ndarray) -> tuple[float, float]:
    """(degrees, mm): rotation angle of ``R R_true^T``, displacement of A's centroid."""
    deg = float(np.degrees(Rotation.from_matrix(r @ pair.rotation.T).magnitude()))
    c = pair.centre
    return deg, float(np.linalg.norm(r @ c + t - (pair.rotation @ c + pair.translation)))


def sitk_rigid(pair: Pair, initializer: str) -> tuple[np.ndarray, np.ndarray]:
    """SimpleITK's rigid Mattes-MI recipe from one of its initializers, the versor optimized in place.

    The same metric, optimizer, scales and pyramid as :func:`refine_intensity` (RSGD, physical-shift
    scales, shrink 4/2/1, sigmas 2/1/0 voxels, 5% random samples, seed 1).
    """
    sitk = require_sitk()
    fixed, moving = image_from_volume(pair.a), image_from_volume(pair.b)
    if initializer == "moments":
        tx = sitk.CenteredTransformInitializer(
            fixed, moving, sitk.VersorRigid3DTransform(), sitk.CenteredTransformInitializerFilter.MOMENTS
        )
    else:
        tx = sitk.CenteredVersorTransformInitializer(fixed, moving, sitk.VersorRigid3DTransform(), True)
    tx = sitk.VersorRigid3DTransform(tx)
    reg = sitk.ImageRegistrationMethod()
    reg.SetMetricAsMattesMutualInformation(numberOfHistogramBins=50)
    reg.SetInterpolator(sitk.sitkLinear)
    reg.SetMetricSamplingStrategy(reg.RANDOM)
    reg.SetMetricSamplingPercentage(0.05, 1)
    reg.SetOptimizerAsRegularStepGradientDescent(learningRate=1.0, minStep=1e-3, numberOfIterations=200,
                                                 relaxationFactor=0.5, gradientMagnitudeTolerance=1e-8)
    reg.SetOptimizerScalesFromPhysicalShift()
    reg.SetShrinkFactorsPerLevel([4, 2, 1])
    reg.SetSmoothingSigmasPerLevel([2.0, 1.0, 0.0])
    reg.SmoothingSigmasAreSpecifiedInPhysicalUnitsOff()
    reg.SetInitialTransform(tx, inPlace=True)
    reg.Execute(fixed, moving)
    return motion_of(tx)


def perturbed_truth(pair: Pair, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """The true pose turned by 2-3 degrees about a random axis through A's centroid and shifted by 2 mm."""
    axis, shift = rng.normal(size=3), rng.normal(size=3)
    p = Rotation.from_rotvec(np.radians(2.0 + rng.random()) * axis / np.linalg.norm(axis)).as_matrix()
    r0 = p @ pair.rotation
    c = pair.centre
    t0 = pair.rotation @ c + pair.translation - r0 @ c + 2.0 * shift / np.linalg.norm(shift)
    return r0, t0


def finish_from_truth(pair: Pair, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    r0, t0 = perturbed_truth(pair, rng)
    res = refine_intensity(pair.a, pair.b, r0, t0)
    return res.rotation, res.translation


def finish_from_align(pair: Pair) -> tuple[np.ndarray, np.ndarray]:
    import invpose

    al = invpose.align(pair.a, pair.b)
    res = refine_intensity(pair.a, pair.b, al.rotation, al.translation)
    return res.rotation, res.translation


def timed(name: str, fn: Callable[[], tuple[np.ndarray, np.ndarray]], pair: Pair) -> tuple[float, float, float, float]:
    """(deg, mm, wall s, cpu s) of one method on one pair; NaNs where the method raised."""
    w0, c0 = time.perf_counter(), time.process_time()
    try:
        r, t = fn()
    except Exception as exc:  # a column that cannot run (e.g. align refusing the pair) says so
        print(f"    ({name} failed: {type(exc).__name__}: {str(exc)[:100]})")
        return np.nan, np.nan, time.perf_counter() - w0, time.process_time() - c0
    return (*errors(pair, r, t), time.perf_counter() - w0, time.process_time() - c0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--angles", type=float, nargs="+", default=[15.0, 60.0, 120.0, 179.0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-align", action="store_true", help="skip column (d)")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    clean = template()
    methods: dict[str, Callable[[Pair], Callable[[], tuple[np.ndarray, np.ndarray]]]] = {
        "(a) sitk MOMENTS init": lambda p: lambda: sitk_rigid(p, "moments"),
        "(b) sitk versor init": lambda p: lambda: sitk_rigid(p, "versor"),
        "(c) truth+2-3deg -> refine": lambda p: lambda: finish_from_truth(p, rng),
    }
    if not args.no_align:
        methods["(d) align -> refine"] = lambda p: lambda: finish_from_align(p)
    print(f"# MNI152 T1 2 mm (A, {clean.shape}) vs moved copies on {GRID_B[0]} x {GRID_B[1]} mm voxels, "
          f"Rician noise {NOISE:.0%}; error deg / mm (at the brain centroid), wall s (cpu s)")
    print(f"{'angle':>6s} " + " ".join(f"{k:>30s}" for k in methods))
    table: dict[str, list[tuple[float, float, float, float]]] = {k: [] for k in methods}
    for angle in args.angles:
        pair = make_pair(clean, angle, rng)
        cells = []
        for name, make in methods.items():
            deg, mm, wall, cpu = timed(name, make(pair), pair)
            table[name].append((deg, mm, wall, cpu))
            cells.append(f"{deg:8.3f} / {mm:6.3f}  {wall:5.1f}s ({cpu:4.1f})")
        print(f"{angle:6.0f} " + " ".join(f"{c:>30s}" for c in cells), flush=True)
    print(f"{'ok<1deg':>6s} " + " ".join(
        f"{sum(1 for r in rows if r[0] < 1.0):>24d} of {len(rows):<3d}" for rows in table.values()))
    worst = [
        (np.nanmax([r[0] for r in rows]), np.nanmax([r[1] for r in rows])) if rows else (np.nan, np.nan)
        for rows in table.values()
    ]
    print(f"{'worst':>6s} " + " ".join(f"{w0:8.3f} / {w1:6.3f}{'':14s}" for w0, w1 in worst))


if __name__ == "__main__":
    main()
