"""CLI for transform files: ``invpose transform apply`` and ``invpose transform compare`` (docs/interop.md)."""

from __future__ import annotations

import argparse
from typing import Any

from ..errors import InputError
from ._common import CommandResult, add_command, bounded_int, jsonable

FORMATS = ("itk", "ants", "fsl", "afni", "lta", "x5")


def register(sub: Any) -> None:
    """Add the ``transform`` group with its ``apply`` and ``compare`` subcommands.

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
    >>> build_parser().parse_args(["transform", "compare", "a.tfm", "b.lta"]).transform_command
    'compare'
    """
    group = sub.add_parser("transform", help="apply or compare transform files (ITK, ANTs, FSL, AFNI, LTA, X5)",
                           description="transform files: resample an image with one (transform apply), or measure "
                                       "how far two are apart (transform compare)")
    tsub = group.add_subparsers(dest="transform_command", metavar="SUBCOMMAND", parser_class=type(group))
    p = add_command(tsub, "apply", _apply, "resample MOVING into the reference's grid with a transform file "
                    "(reference points -> moving points, as align writes it)", reads_volumes=True)
    p.add_argument("transform", metavar="T", help="transform file (.tfm .txt .h5 .mat .aff12.1D .lta .x5)")
    p.add_argument("moving", metavar="MOVING", help="the image to resample (NIfTI)")
    p.add_argument("--reference", required=True, metavar="FIXED", help="the image whose grid the output takes")
    p.add_argument("-o", "--output", required=True, metavar="OUT.nii.gz", help="the resampled image (NIfTI)")
    p.add_argument("--order", type=bounded_int(0, 5), default=1,
                   help="spline order: 0 nearest, 1 trilinear, 3 cubic")
    _format_option(p)

    p = add_command(tsub, "compare", _compare, "rotation angle and displacement between two transform files",
                    reads_volumes=True)
    p.add_argument("first", metavar="T1", help="transform file")
    p.add_argument("second", metavar="T2", help="transform file")
    p.add_argument("--reference", default=None, metavar="FIXED",
                   help="reference image: displacements at its centre and 8 corners (default: at the origin only)")
    p.add_argument("--moving", default=None, metavar="MOVING",
                   help="moving image (FSL files need it; default: none)")
    _format_option(p, "[,FORMAT2]")


def _format_option(p: argparse.ArgumentParser, pair: str = "") -> None:
    p.add_argument("--transform-format", default=None, metavar=f"FORMAT{pair}",
                   help=f"one of {', '.join(FORMATS)} (default: from the suffix; .mat: FSL text or ITK binary "
                        "by content)" + ("; two values: one for each file" if pair else ""))


def _formats(spec: str | None, n: int) -> list[str | None]:
    if spec is None:
        return [None] * n
    parts = [s.strip() or None for s in spec.split(",")]
    if len(parts) > n:
        raise InputError(f"--transform-format takes at most {n} value{'s' if n > 1 else ''}")
    return (parts * n)[:n] if len(parts) == 1 else parts + [None] * (n - len(parts))


def _volume(path: str, what: str) -> Any:
    from ..density import Volume
    from ..io import load

    vol = load(path)
    if not isinstance(vol, Volume):
        raise InputError(f"{what} {path} is not a volume")
    return vol


def _apply(args: argparse.Namespace) -> CommandResult:
    from ..io._transforms import read_transform
    from ..objects3d.intensity import resample_matrix, write_nifti

    inputs = [args.transform, args.moving, args.reference]
    ref, mov = _volume(args.reference, "--reference"), _volume(args.moving, "MOVING")
    m = read_transform(args.transform, format=_formats(args.transform_format, 1)[0], reference=ref, moving=mov)
    out = write_nifti(args.output, resample_matrix(mov, ref, m, order=args.order), ref.affine, inputs=inputs)
    payload = {"transform": args.transform, "moving": args.moving, "reference": args.reference,
               "output": str(out), "matrix": m}
    return CommandResult(jsonable(payload), f"{args.moving} resampled into {args.reference}'s grid: {out}")


def _compare(args: argparse.Namespace) -> CommandResult:
    from ..io._transforms import read_transform, transform_difference

    ref = None if args.reference is None else _volume(args.reference, "--reference")
    mov = None if args.moving is None else _volume(args.moving, "--moving")
    f1, f2 = _formats(args.transform_format, 2)
    m1 = read_transform(args.first, format=f1, reference=ref, moving=mov)
    m2 = read_transform(args.second, format=f2, reference=ref, moving=mov)
    diff = transform_difference(m1, m2, ref)
    where = "the reference's centre and 8 corners" if ref is not None else "the origin"
    d = diff["displacement"]
    text = (f"rotation between them: {diff['rotation_deg']:.6g} deg\n"
            f"displacement at {where}: centre {d['centre']:.6g}, max {d['max']:.6g}, mean {d['mean']:.6g} (mm)")
    return CommandResult(jsonable({**diff, "first": m1, "second": m2}), text)
