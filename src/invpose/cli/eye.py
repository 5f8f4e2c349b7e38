"""``invpose listing fit`` and ``invpose listing figure``: Listing's law from the command line.

``listing fit ORIENTATIONS.csv [--format F] [--scalar-last] [--degrees] [--fixations] [--json]
[--plot OUT.png]``: a CSV of eye orientations (eye -> head), one per row, in any of the formats of
:mod:`invpose.eye.formats` (quaternions ``w,x,y,z`` / ``qw,qx,qy,qz``, rotation vectors ``rx,ry,rz``,
Fick or Helmholtz angles ``horizontal,vertical,torsion``; detected from the header except Fick versus
Helmholtz). An optional ``time`` column (seconds) is ignored, or with ``--fixations`` used to average
the samples into fixations (:mod:`invpose.eye.fixations`). Prints the primary position, the plane
normal and the thickness (ARCHITECTURE.md); exit 3 with ``"degenerate": true`` when the plane is
undetermined (too few orientations, or gazes that do not spread in two directions).

``listing figure --out DIR``: the thesis' figures as PNG (Rosenhahn (1999), figures 14 and 15/16: the curved
Listing plane of a camera head, and the displacement planes of saccades from two gazes).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..errors import InputError
from ._common import CommandResult, add_command, bounded_number, degenerate_exit, jsonable


def register(sub: Any) -> None:
    """Add the ``listing`` group with its ``fit`` and ``figure`` subcommands.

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
    >>> "listing" in build_parser().format_help()
    True
    """

    group = sub.add_parser(
        "listing", help="Listing's law for eyes and camera heads",
        description="Listing's law from the command line: fit Listing's plane to eye orientations (listing fit), "
                    "draw the thesis' figures (listing figure)",
    )
    lsub = group.add_subparsers(dest="listing_command", metavar="SUBCOMMAND", parser_class=type(group))
    fit = add_command(
        lsub, "fit", _fit,
        "fit Listing's plane to eye orientations (CSV: quaternions, rotation vectors, Fick/Helmholtz angles)",
    )
    fit.add_argument(
        "orientations", metavar="ORIENTATIONS.csv",
        help="header w,x,y,z | qw,qx,qy,qz | q0,q1,q2,q3 | rx,ry,rz | horizontal,vertical,torsion; optional time",
    )
    fit.add_argument(
        "--format", choices=["quaternion", "rotvec", "fick", "helmholtz"], default=None,
        help="orientation format (default: from the header; Fick or Helmholtz angles must be named)",
    )
    fit.add_argument("--scalar-last", action="store_true", help="quaternions are x,y,z,w (q0..q3 or no header)")
    fit.add_argument("--degrees", action="store_true", help="rotation vectors are in degrees (default radians)")
    fit.add_argument(
        "--fixations", action="store_true",
        help="average samples into fixations by gaze velocity (needs a time column in seconds)",
    )
    fit.add_argument(
        "--velocity-threshold", type=bounded_number("--velocity-threshold", positive=True), default=30.0,
        metavar="DEG_PER_S", help="with --fixations: largest gaze velocity in a fixation, degrees per second",
    )
    fit.add_argument(
        "--min-duration", type=bounded_number("--min-duration", low=0.0), default=0.1, metavar="S",
        help="with --fixations: shortest fixation in seconds",
    )
    fit.add_argument("--plot", metavar="OUT.png", help="also draw the fit (needs matplotlib; default: no figure)")
    fig = add_command(lsub, "figure", _figure,
                      "draw the displacement planes of saccades from two gazes (thesis figures 15/16) and the "
                      "curved Listing plane of a camera head (figure 14)")
    fig.add_argument("--out", metavar="DIR", required=True, help="folder for the PNG files")


def _fit(args: argparse.Namespace) -> CommandResult:
    from ..eye import listing_plane
    from ..eye.fixations import average_fixations
    from ..eye.formats import read_orientation_table

    table = read_orientation_table(
        args.orientations, args.format, scalar_last=args.scalar_last, degrees=args.degrees,
        allow_missing=args.fixations,
    )
    warnings: list[str] = []
    if table.max_norm_error > 1e-3:
        warnings.append(f"quaternions were normalized (largest | |q| - 1 | = {table.max_norm_error:.4g})")
    info: dict[str, Any] = {"input_format": table.format, "n_samples": len(table.quaternions)}
    q = table.quaternions
    if args.fixations:
        if table.time is None:
            raise InputError(f"{args.orientations}: --fixations needs a time column (seconds)")
        fix = average_fixations(
            q, table.time, velocity_threshold=args.velocity_threshold, min_duration=args.min_duration
        )
        q = fix.quaternions
        info["n_fixations"] = len(q)
        info["samples_in_fixations"] = fix.n_used
    fit = listing_plane(q)
    payload = jsonable({**fit.summary(), **info})
    if args.plot:
        out = Path(args.plot)
        if out.resolve() == Path(args.orientations).resolve():
            raise InputError("--plot must not overwrite the input file")
        from ..eye.plot import plot_fit

        payload["plot"] = str(plot_fit(fit, q, out))
    payload["warnings"] = warnings
    return CommandResult(payload, _fit_text(payload), degenerate_exit(fit.degenerate))


def _fit_text(p: dict[str, Any]) -> str:
    def vec(v: list[float | None]) -> str:
        return "(" + ", ".join("nan" if x is None else f"{x:.6f}" for x in v) + ")"

    def num(x: float | None, fmt: str = ".4f") -> str:
        return "nan" if x is None else format(x, fmt)

    src = f"{p['input_format']}, {p['n_samples']} rows"
    if "n_fixations" in p:
        src += f" -> {p['n_fixations']} fixations ({p['samples_in_fixations']} samples)"
    lines = [f"input:             {src}", f"orientations:      {p['n_orientations']} ({p['n_inliers']} inliers)"]
    if p["degenerate"]:  # no numbers from an undetermined plane
        lines.append(f"DEGENERATE:        {p['reason']}")
    else:
        lines += [
            f"primary position:  {vec(p['primary_position'])}  "
            f"+- {num(p['primary_position_uncertainty_deg'], '.3f')} deg",
            f"plane normal:      {vec(p['plane_normal'])}  "
            f"(Gibbs vectors: normal . g = {num(p['plane_offset'], '.6f')})",
            f"thickness:         {num(p['thickness_deg'])} deg  +- {num(p['thickness_uncertainty_deg'])}",
        ]
    if "plot" in p:
        lines.append(f"plot:              {p['plot']}")
    return "\n".join(lines)


def _figure(args: argparse.Namespace) -> CommandResult:
    from ..eye.plot import plot_curved_plane, plot_displacement_planes

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out must be a folder, {out} is a file")
    files = [
        str(plot_displacement_planes(out / "listing_plane_64deg.png")),
        str(plot_curved_plane(out / "curved_listing_plane.png")),
    ]
    return CommandResult({"files": files}, "\n".join(files))
