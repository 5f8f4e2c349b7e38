"""``invpose calibrate``: camera self-calibration from image pairs (Kruppa or Pascal).

MATCHES.csv has the header ``x1,y1,x2,y2`` (pixels); POSE.json is ``{"R": 3x3, "t": [3]}`` with
``X2 = R X1 + t``. Exit 2 for bad files or too few matches, 3 when the motion does not determine K.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from .._files import csv_rows, read_text
from ..errors import InputError
from ._common import CommandResult, add_command, bounded_number, degenerate_exit, format_matrix, jsonable


#: A pose file is a few numbers: anything larger is not one.
MAX_POSE_BYTES = 1 << 20
#: Pixel coordinates and image sizes beyond this are not an image (and would overflow the conic algebra).
MAX_PIXEL_COORD = 1e7


def _read_matches(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """``(x1, x2)`` (N, 2) each from a CSV with the header ``x1,y1,x2,y2``."""
    path = Path(path)
    rows = csv_rows(path)
    if not rows:
        raise InputError(f"{path}: empty file")
    header = [h.strip().lower() for h in rows[0]]
    need = ["x1", "y1", "x2", "y2"]
    if not set(need) <= set(header):
        raise InputError(f"{path}: header must be x1,y1,x2,y2, got {','.join(header)}")
    cols = [header.index(n) for n in need]
    try:
        data = np.array([[float(r[c]) for c in cols] for r in rows[1:] if any(v.strip() for v in r)], dtype=float)
    except (ValueError, IndexError):
        raise InputError(f"{path}: every row needs four numbers x1,y1,x2,y2") from None
    if data.size == 0:
        raise InputError(f"{path}: no correspondences")
    if not np.all(np.isfinite(data)):
        raise InputError(f"{path}: coordinates must be finite")
    if np.abs(data).max() > MAX_PIXEL_COORD:
        raise InputError(f"{path}: coordinates must be within +-{MAX_PIXEL_COORD:g} pixels")
    return data[:, :2], data[:, 2:]


def _json_numbers(value: object) -> bool:
    """Whether a parsed JSON value is a number or (nested) lists of numbers, ``bool`` not being one."""
    if isinstance(value, list):
        return all(_json_numbers(v) for v in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _read_pose(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """``(R, t)`` from ``{"R": 3x3, "t": [3]}``."""
    path = Path(path)
    text = read_text(path, MAX_POSE_BYTES)
    try:
        obj = json.loads(text)
        R = np.array(obj["R"], dtype=float)
        t = np.array(obj["t"], dtype=float).reshape(-1)
    except (ValueError, KeyError, TypeError, IndexError, RecursionError, OverflowError):
        raise InputError(f'{path}: expected {{"R": 3x3, "t": [3]}}') from None
    for key in ("R", "t"):  # numpy reads true/false and "1.5" as numbers: JSON numbers only
        if not _json_numbers(obj[key]):
            raise InputError(f"{path}: {key} must hold JSON numbers only (not true/false, strings or null)")
    if R.shape != (3, 3) or t.shape != (3,):
        raise InputError(f"{path}: R must be 3x3 and t a 3-vector")
    if not (np.isfinite(R).all() and np.isfinite(t).all()):
        raise InputError(f"{path}: R and t must be finite")
    return R, t


def _handler(args: argparse.Namespace) -> CommandResult:
    from ..camera.selfcalib import ImagePair, calibrate

    pairs = []
    for spec in args.pair:
        parts = spec.split(",")
        if len(parts) > 2 or not parts[0]:
            raise InputError(f"--pair takes MATCHES.csv[,POSE.json], got {spec!r}")
        x1, x2 = _read_matches(parts[0])
        R = t = None
        if len(parts) == 2:
            R, t = _read_pose(parts[1])
        pairs.append(ImagePair(x1, x2, R, t))
    cal = calibrate(
        pairs,
        args.method,
        tuple(args.image_size),
        zero_skew=not args.skew,
        aspect=args.aspect,
        same_intrinsics=not args.different_intrinsics,
        refine=not args.no_refine,
        pascal_transfer=args.pascal_transfer,
    )
    payload = jsonable(cal.as_dict())
    payload["warnings"] = []
    text = [f"K ({cal.method}, {cal.n_pairs} pair(s), {cal.n_matches} inlier matches):", format_matrix(cal.K, digits=3)]
    text.append(f"residual: {cal.residual:.4g} px (RMS Sampson)")
    if cal.std:
        text.append("std (px): " + ", ".join(f"{k} {v:.3g}" for k, v in cal.std.items()))
    if cal.degenerate:
        text.append(f"DEGENERATE: {cal.reason}")
    return CommandResult(payload=payload, text="\n".join(text), exit_code=degenerate_exit(cal.degenerate))


def register(sub) -> None:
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
    >>> "calibrate" in build_parser().format_help()
    True
    """
    p = add_command(sub, "calibrate", _handler, "self-calibrate K from image pairs (Kruppa or Pascal)")
    p.add_argument("--pair", action="append", required=True, metavar="MATCHES.csv[,POSE.json]",
                   help="one image pair, repeat for more: MATCHES.csv has the header x1,y1,x2,y2 (pixels, one "
                        "correspondence a row, >= 8); POSE.json (needed by pascal) is the motion "
                        '{"R": [[r11,r12,r13],[r21,r22,r23],[r31,r32,r33]], "t": [tx,ty,tz]} with X2 = R X1 + t: '
                        "R a rotation (det +1), t non-zero, any scale")
    p.add_argument("--method", choices=["kruppa", "pascal"], default="pascal",
                   help="pascal: Pascal's theorem with the known motions (one pair can suffice); kruppa: "
                        "Kruppa's equations, no motion needed (>= 3 pairs)")
    p.add_argument("--image-size", nargs=2, required=True, metavar=("W", "H"),
                   type=bounded_number("--image-size", low=2, high=MAX_PIXEL_COORD),
                   help="image width and height in pixels (the default principal point is ((W-1)/2, (H-1)/2))")
    p.add_argument("--aspect", type=bounded_number("--aspect", positive=True, low=1e-3, high=1e3), default=None,
                   help="known aspect ratio k22/k11 (default: estimated)")
    p.add_argument("--skew", action="store_true", help="estimate k12 too (default: zero skew)")
    p.add_argument("--different-intrinsics", action="store_true",
                   help="the second image of each pair has its own K, the first camera is calibrated "
                        "(default: one K for all images)")
    p.add_argument("--no-refine", action="store_true",
                   help="skip the maximum-likelihood refinement (default: refine K over all pairs)")
    p.add_argument("--pascal-transfer", action="store_true",
                   help="pascal: also use the tangents carried through F (a variant, not the thesis' method; "
                        "docs/selfcalib.md)")
