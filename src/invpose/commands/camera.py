"""CLI for images under camera rotation: ``camrot`` and ``warp`` (ARCHITECTURE.md contract)."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .common import CommandResult, add_command, degenerate_exit, format_matrix, jsonable


def register(sub: Any) -> None:
    p = add_command(sub, "camrot", _camrot,
                    "camera rotation between two views of one region (Kanatani), without correspondences")
    p.add_argument("image_a", metavar="IMG_A")
    p.add_argument("image_b", metavar="IMG_B")
    p.add_argument("--focal", type=float, required=True, help="focal length in pixels")
    p.add_argument("--principal-point", type=float, nargs=2, metavar=("CX", "CY"), default=None,
                   help="default: the image centre ((W-1)/2, (H-1)/2)")
    p.add_argument("--threshold", type=float, default=None,
                   help="region = pixels brighter than T (default: the pixel values weight the region)")
    p.add_argument("--equivalence-threshold", type=float, default=None,
                   help="score threshold of the equivalence test (default: noise-scaled, see docs/camera.md)")
    p.add_argument("--no-refine", action="store_true", help="skip the least-squares refinement")

    p = add_command(sub, "warp", _warp, "render the view after the camera turns by a rotation vector")
    p.add_argument("image", metavar="IMG")
    p.add_argument("--rotation-vector", type=float, nargs=3, metavar=("RX", "RY", "RZ"), required=True,
                   help="camera rotation as a rotation vector (radians unless --degrees)")
    p.add_argument("--degrees", action="store_true", help="the rotation vector is in degrees")
    p.add_argument("--focal", type=float, required=True, help="focal length in pixels")
    p.add_argument("--principal-point", type=float, nargs=2, metavar=("CX", "CY"), default=None)
    p.add_argument("--interp", choices=("nearest", "bilinear"), default="bilinear")
    p.add_argument("-o", "--output", required=True, metavar="OUT", help=".png/.tif/.npy output (never the input)")


def _load(path: str) -> np.ndarray:
    from ..io import load_image

    return load_image(path)


def _region(img: np.ndarray, threshold: float | None) -> np.ndarray:
    """The region's density: a threshold mask, a two-valued mask as 0/1, else the gray values."""
    if threshold is not None:
        if not np.isfinite(threshold):
            raise InputError("--threshold must be finite")
        return (img > threshold).astype(float)
    vals = np.unique(img)
    if vals.size <= 2 and vals[0] == 0 and vals[-1] > 0:
        return (img > 0).astype(float)
    return img


def _check_focal(f: float) -> None:
    if not np.isfinite(f) or f <= 0:
        raise InputError(f"--focal must be a positive number, got {f}")


def _camrot(args: argparse.Namespace) -> CommandResult:
    from ..camera import equivalence, estimate_camera_rotation, invariants, rotation_features

    _check_focal(args.focal)
    imgs = [_region(_load(p), args.threshold) for p in (args.image_a, args.image_b)]
    pp = tuple(args.principal_point) if args.principal_point else None
    feats = [rotation_features(im, args.focal, pp) for im in imgs]
    eq = equivalence(feats[0], feats[1], args.equivalence_threshold)
    est = estimate_camera_rotation(feats[0], feats[1], refine=not args.no_refine, images=(imgs[0], imgs[1]))
    from scipy.spatial.transform import Rotation

    rv = Rotation.from_matrix(est.rotation).as_rotvec()
    angle = float(np.degrees(np.linalg.norm(rv)))
    warnings = [] if eq.equivalent else [
        f"the regions are not equivalent (score {eq.score:.3g} > threshold {eq.threshold:.3g}): "
        "they cannot be one stationary object seen after a camera rotation"]
    for name, im in zip((args.image_a, args.image_b), imgs):
        if _touches_border(im):
            warnings.append(f"the region in {name} touches the image border: it is cut off, its features "
                            "(and so the rotation and the equivalence test) describe only the visible part")
    payload: dict[str, Any] = {
        "rotation": est.rotation,
        "rotation_vector": rv,
        "angle_deg": angle,
        "equivalent": eq.equivalent,
        "score": eq.score,
        "threshold": eq.threshold,
        "invariants_a": invariants(feats[0]),
        "invariants_b": invariants(feats[1]),
        "degenerate": est.degenerate,
        "reason": est.reason,
        "case": est.case,
        "residual": est.residual,
        "margin": est.margin,
        "focal": args.focal,
        "principal_point": feats[0].principal_point,
        "warnings": warnings,
    }
    text = "\n".join([
        "camera rotation (view a -> view b):",
        format_matrix(est.rotation),
        f"angle {angle:.4f} deg, case {est.case}, residual {est.residual:.3g}",
        f"equivalent: {eq.equivalent} (score {eq.score:.3g}, threshold {eq.threshold:.3g})",
    ] + ([f"degenerate: {est.reason}"] if est.degenerate else []))
    return CommandResult(jsonable(payload), text, degenerate_exit(est.degenerate))


def _touches_border(im: np.ndarray) -> bool:
    """Whether the region (non-zero pixels) reaches the outermost rows or columns."""
    return bool(np.any(im[0]) or np.any(im[-1]) or np.any(im[:, 0]) or np.any(im[:, -1]))


def _same_file(a: Path, b: Path) -> bool:
    try:
        return b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def _save(path: Path, img: np.ndarray) -> None:
    suffix = path.suffix.lower()
    if suffix == ".npy":
        np.save(path, img)
        return
    if suffix in (".tif", ".tiff"):
        import tifffile

        tifffile.imwrite(path, img.astype(np.float32))
        return
    if suffix not in (".png", ".jpg", ".jpeg", ".bmp"):
        raise InputError(f"unknown output type {suffix or '(none)'!r}: use .png, .jpg, .bmp, .tif or .npy")
    import imageio.v3 as iio

    top = float(img.max()) if img.size else 0.0
    dtype = np.uint8 if top <= 255 or suffix != ".png" else np.uint16
    lim = np.iinfo(dtype).max
    iio.imwrite(path, np.clip(np.rint(img), 0, lim).astype(dtype))


def _warp(args: argparse.Namespace) -> CommandResult:
    from scipy.spatial.transform import Rotation

    from ..camera.pinhole import intrinsics, rotation_homography
    from ..imaging.warp import warp_projective

    _check_focal(args.focal)
    src, out = Path(args.image), Path(args.output)
    if src.resolve() == out.resolve() or _same_file(src, out):
        raise InputError(f"refusing to overwrite the input file {src}")
    img = _load(args.image)
    rv = np.asarray(args.rotation_vector, dtype=float)
    if not np.all(np.isfinite(rv)):
        raise InputError("--rotation-vector must be finite")
    R = Rotation.from_rotvec(rv, degrees=args.degrees).as_matrix()
    H, W = img.shape[:2]
    cx, cy = args.principal_point if args.principal_point else ((W - 1) / 2.0, (H - 1) / 2.0)
    Hm = rotation_homography(intrinsics(args.focal, cx, cy), R)
    warped, valid = warp_projective(img, Hm, interp=args.interp, return_mask=True)
    _save(out, warped)
    payload = {
        "output": str(out),
        "rotation": R,
        "homography": Hm,
        "interp": args.interp,
        "shape": [H, W],
        "valid_fraction": float(valid.mean()),
        "degenerate": False,
    }
    text = f"wrote {out} ({W}x{H}, {args.interp}); {100 * valid.mean():.1f}% of the pixels see the input"
    return CommandResult(jsonable(payload), text)
