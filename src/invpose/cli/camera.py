"""CLI for images under camera rotation: ``camrot`` and ``warp`` (ARCHITECTURE.md contract)."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ._common import CommandResult, add_command, bounded_number, degenerate_exit, format_matrix, jsonable

#: Focal lengths and principal points beyond this many pixels are not a camera (and overflow K's algebra).
MAX_PIXELS_FOCAL = 1e7
_PP = bounded_number("--principal-point", low=-MAX_PIXELS_FOCAL, high=MAX_PIXELS_FOCAL)
_FOCAL = bounded_number("--focal", positive=True, high=MAX_PIXELS_FOCAL)


def register(sub: Any) -> None:
    """Add this module's subcommands to the ``invpose`` parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers of :func:`invpose.cli.build_parser`.

    Returns
    -------
    None

    Examples
    --------
    >>> from invpose.cli import build_parser
    >>> "camrot" in build_parser().format_help()
    True
    """
    p = add_command(sub, "camrot", _camrot,
                    "camera rotation between two views of one region (Kanatani), without correspondences")
    p.add_argument("image_a", metavar="IMG_A", help="first view (.png/.jpg/.tif/.npy; colour is made grey)")
    p.add_argument("image_b", metavar="IMG_B", help="second view, same camera after a rotation")
    p.add_argument("--focal", type=_FOCAL, required=True, help="focal length in pixels")
    p.add_argument("--principal-point", type=_PP, nargs="+", metavar="C", default=None,
                   help="CX CY (both views) or CX CY CX_B CY_B (one per view); default: the image centre "
                        "((W-1)/2, (H-1)/2), which needs both images of one size")
    p.add_argument("--background", default="auto", metavar="auto|none|VALUE[,VALUE_B]",
                   help="background model (default auto: level and noise from each image's border, "
                        "gain- and offset-free weights, common cap where a view is clipped); none: the raw "
                        "pixel values are the weights; VALUE: that level (for both, or VALUE_A,VALUE_B)")
    p.add_argument("--threshold", type=bounded_number("--threshold"), default=None, metavar="T",
                   help="region = a hard mask of the pixels brighter than T (a level set of the texture, "
                        "which gain moves: not recommended; default: the background model of --background)")
    p.add_argument("--equivalence-threshold", type=bounded_number("--equivalence-threshold", positive=True),
                   default=None, metavar="S",
                   help="score threshold of the equivalence test (default: noise-scaled, see docs/camera.md)")
    p.add_argument("--no-refine", action="store_true",
                   help="skip the least-squares refinement (default: refine the closed-form rotation)")

    p = add_command(sub, "warp", _warp, "render the view after the camera turns by a rotation vector")
    p.add_argument("image", metavar="IMG", help="the view before the turn (.png/.jpg/.tif/.npy, grey or colour)")
    p.add_argument("--rotation-vector", type=bounded_number("--rotation-vector"), nargs=3,
                   metavar=("RX", "RY", "RZ"), required=True,
                   help="camera rotation as a rotation vector: axis times angle (radians unless --degrees)")
    p.add_argument("--degrees", action="store_true", help="the rotation vector is in degrees (default: radians)")
    p.add_argument("--focal", type=_FOCAL, required=True, help="focal length in pixels")
    p.add_argument("--principal-point", type=_PP, nargs=2, metavar=("CX", "CY"), default=None,
                   help="principal point in pixels (default: the image centre ((W-1)/2, (H-1)/2))")
    p.add_argument("--interp", choices=("nearest", "bilinear"), default="bilinear",
                   help="pixel interpolation: nearest (keeps the values, e.g. labels) or bilinear")
    p.add_argument("-o", "--output", required=True, metavar="OUT", help=".png/.tif/.npy output (never the input)")


def _load(path: str) -> np.ndarray:
    from ..io import load_image

    return load_image(path)


def _background(spec: str) -> str | float | tuple | None:
    """``auto``, ``none``, ``VALUE`` or ``VALUE_A,VALUE_B`` (each part auto|none|number)."""
    parts = [p.strip().lower() for p in str(spec).split(",")]
    if len(parts) not in (1, 2):
        raise InputError(f"--background takes auto, none, VALUE or VALUE_A,VALUE_B, got {spec!r}")
    out = []
    for p in parts:
        if p in ("auto", "none"):
            out.append(None if p == "none" else "auto")
            continue
        try:
            v = float(p)
        except ValueError:
            raise InputError(f"--background takes auto, none, VALUE or VALUE_A,VALUE_B, got {spec!r}") from None
        if not np.isfinite(v):
            raise InputError("--background levels must be finite")
        out.append(v)
    return out[0] if len(out) == 1 else tuple(out)


def _weights(imgs: list, args: argparse.Namespace, pp) -> tuple[list, tuple]:
    """The two views' weights: a hard threshold mask, or the background model (default)."""
    if args.threshold is not None:  # finite: its argparse type checks
        return [(im > args.threshold).astype(float) for im in imgs], (None, None)
    from ..camera._region import pair_weights

    wa, wb, models = pair_weights(imgs[0], imgs[1], args.focal, pp, background=_background(args.background))
    return [wa, wb], models


def _principal_points(values: list[float] | None, images: list[np.ndarray]) -> list[tuple[float, float] | None]:
    """One principal point per view: given (2 or 4 numbers), or both image centres when the sizes agree."""
    if values is None:
        if images[0].shape[:2] != images[1].shape[:2]:
            (ha, wa), (hb, wb) = images[0].shape[:2], images[1].shape[:2]
            raise InputError(f"the images differ in size ({wa}x{ha} vs {wb}x{hb}): their centres are not one "
                             "principal point; give --principal-point CX CY [CX_B CY_B]")
        return [None, None]
    if len(values) == 2:
        return [(values[0], values[1])] * 2
    if len(values) == 4:
        return [(values[0], values[1]), (values[2], values[3])]
    raise InputError(f"--principal-point takes CX CY or CX CY CX_B CY_B, got {len(values)} numbers")


def _camrot(args: argparse.Namespace) -> CommandResult:
    from ..camera import equivalence, estimate_camera_rotation, rotation_features, rotation_invariants

    raw = [_load(p) for p in (args.image_a, args.image_b)]
    pps = _principal_points(args.principal_point, raw)
    imgs, models = _weights(raw, args, None if pps[0] is None else (pps[0], pps[1]))
    feats = [rotation_features(im, args.focal, pp) if m is None else rotation_features(r, args.focal, pp, background=m)
             for r, im, m, pp in zip(raw, imgs, models, pps)]
    eq = equivalence(feats[0], feats[1], args.equivalence_threshold)
    est = estimate_camera_rotation(feats[0], feats[1], refine=not args.no_refine, images=(imgs[0], imgs[1]))
    from scipy.spatial.transform import Rotation

    rv = Rotation.from_matrix(est.rotation).as_rotvec()
    angle = float(np.degrees(np.linalg.norm(rv)))
    warnings = [] if eq.equivalent else [
        f"the regions are not equivalent (score {eq.score:.3g} > threshold {eq.threshold:.3g}): "
        "they cannot be one stationary object seen after a camera rotation"]
    for name, im, m in zip((args.image_a, args.image_b), imgs, models):
        if m is not None and m.cap is not None and m.clipped_fraction > 0:
            warnings.append(f"{100 * m.clipped_fraction:.1f}% of the region in {name} is clipped at {m.top:g}: "
                            "both views are weighted up to one intensity below it")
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
        "invariants_a": rotation_invariants(feats[0]),
        "invariants_b": rotation_invariants(feats[1]),
        "degenerate": est.degenerate,
        "reason": est.reason,
        "case": est.case,
        "residual": est.residual,
        "margin": est.margin,
        "focal": args.focal,
        "principal_point": feats[0].principal_point,
        "warnings": warnings,
        "inputs": [{"background": None if m is None else m.as_dict()} for m in models],
    }
    first = [] if eq.equivalent else [
        f"NOT EQUIVALENT (score {eq.score:.3g} > threshold {eq.threshold:.3g}): the regions cannot be one stationary "
        "object seen after a camera rotation; the rotation below is the best fit only"]
    text = "\n".join(first + [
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
    """Write ``img`` to ``path`` atomically (:func:`invpose._files.atomic_write`: killed mid-write, an
    existing output stays whole)."""
    from .._files import atomic_write

    suffix = path.suffix.lower()
    if suffix not in (".npy", ".tif", ".tiff", ".png", ".jpg", ".jpeg", ".bmp"):
        raise InputError(f"unknown output type {suffix or '(none)'!r}: use .png, .jpg, .bmp, .tif or .npy")
    atomic_write(path, lambda tmp: _write_image(tmp, suffix, img))


def _write_image(tmp: str, suffix: str, img: np.ndarray) -> None:
    if suffix == ".npy":
        np.save(tmp, img)
        return
    if suffix in (".tif", ".tiff"):
        import tifffile

        tifffile.imwrite(tmp, img.astype(np.float32))
        return
    import imageio.v3 as iio

    top = float(img.max()) if img.size else 0.0
    dtype = np.uint8 if top <= 255 or suffix != ".png" else np.uint16
    lim = np.iinfo(dtype).max
    iio.imwrite(tmp, np.clip(np.rint(img), 0, lim).astype(dtype), extension=suffix)


def _warp(args: argparse.Namespace) -> CommandResult:
    from scipy.spatial.transform import Rotation

    from ..camera.pinhole import intrinsics, rotation_homography
    from ..imaging.warp import warp_projective

    src, out = Path(args.image), Path(args.output)
    if src.resolve() == out.resolve() or _same_file(src, out):
        raise InputError(f"refusing to overwrite the input file {src}")
    from ..io import load_image

    img = load_image(args.image, colour=True)  # a colour image is warped channel by channel
    rv = np.asarray(args.rotation_vector, dtype=float)  # finite: its argparse type checks
    R = Rotation.from_rotvec(rv, degrees=args.degrees).as_matrix()
    H, W = img.shape[:2]
    cx, cy = args.principal_point if args.principal_point else ((W - 1) / 2.0, (H - 1) / 2.0)
    Hm = rotation_homography(intrinsics(args.focal, cx, cy), R)
    warped, valid = warp_projective(img, Hm, interp=args.interp, return_mask=True)
    if not valid.any():
        raise InputError("no pixel of the input is visible in the output (rotation too large for this focal length?)")
    _save(out, warped)
    payload = {
        "output": str(out),
        "rotation": R,
        "homography": Hm,
        "interp": args.interp,
        "shape": [H, W],
        "channels": int(img.shape[2]) if img.ndim == 3 else 1,
        "valid_fraction": float(valid.mean()),
        "degenerate": False,
    }
    text = f"wrote {out} ({W}x{H}, {args.interp}); {100 * valid.mean():.1f}% of the pixels see the input"
    return CommandResult(jsonable(payload), text)
