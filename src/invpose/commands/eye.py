"""``invpose listing fit`` and ``invpose listing figure``: Listing's law from the command line.

``listing fit ORIENTATIONS.csv [--json] [--plot OUT.png]``: a CSV with a header naming the columns
``w,x,y,z`` (unit quaternions, scalar first, eye -> head; other columns are ignored), one fixation per
row. Prints the primary position, the plane normal and the thickness (ARCHITECTURE.md); exit 3 with
``"degenerate": true`` when the plane is undetermined (too few orientations, or gazes that do not
spread in two directions).

``listing figure --out DIR``: the thesis' figures as PNG (Abb. 14, 15/16 of 003).
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .common import CommandResult, add_command, degenerate_exit, jsonable

_COLUMNS = ("w", "x", "y", "z")


def register(sub: Any) -> None:
    """Add the ``listing`` group with its ``fit`` and ``figure`` subcommands."""
    group = sub.add_parser(
        "listing", help="Listing's law for eyes and camera heads", description=__doc__.splitlines()[0]
    )
    lsub = group.add_subparsers(dest="listing_command", metavar="SUBCOMMAND", parser_class=type(group))
    fit = add_command(lsub, "fit", _fit, "fit Listing's plane to eye orientations (CSV with header w,x,y,z)")
    fit.add_argument("orientations", metavar="ORIENTATIONS.csv", help="unit quaternions, header w,x,y,z")
    fit.add_argument("--plot", metavar="OUT.png", help="also draw the fit (needs matplotlib)")
    fig = add_command(lsub, "figure", _figure, "draw Listing's plane (Abb. 15/16) and the curved plane (Abb. 14)")
    fig.add_argument("--out", metavar="DIR", required=True, help="folder for the PNG files")


def read_orientations(path: str | Path) -> np.ndarray:
    """Quaternions (n, 4) from a CSV file with a header naming ``w, x, y, z`` (any order).

    Raises
    ------
    InputError
        Unreadable file, missing columns, non-numeric or non-finite entries, zero quaternions, no rows.
    """
    p = Path(path)
    try:
        with p.open(newline="", encoding="utf-8-sig") as fh:
            rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read {p}: {exc}") from None
    if not rows:
        raise InputError(f"{p} is empty: expected a header w,x,y,z")
    header = [c.strip().lower() for c in rows[0]]
    missing = [c for c in _COLUMNS if c not in header]
    if missing:
        raise InputError(f"{p}: the header must name columns w,x,y,z (missing {','.join(missing)})")
    idx = [header.index(c) for c in _COLUMNS]
    out = np.empty((len(rows) - 1, 4))
    for i, row in enumerate(rows[1:]):
        try:
            out[i] = [float(row[j]) for j in idx]
        except (ValueError, IndexError):
            raise InputError(f"{p} line {i + 2}: expected numbers in columns w,x,y,z") from None
    if len(out) == 0:
        raise InputError(f"{p} has a header but no orientations")
    if not np.all(np.isfinite(out)):
        raise InputError(f"{p}: orientations contain NaN or infinite values")
    if np.any(np.linalg.norm(out, axis=1) < 1e-12):
        raise InputError(f"{p}: a quaternion is zero")
    return out


def _fit(args: argparse.Namespace) -> CommandResult:
    from ..eye import listing_plane

    q = read_orientations(args.orientations)
    warnings: list[str] = []
    norms = np.linalg.norm(q, axis=1)
    if np.max(np.abs(norms - 1.0)) > 1e-3:
        warnings.append(f"quaternions were normalized (norms {norms.min():.4g} .. {norms.max():.4g})")
    fit = listing_plane(q)
    payload = jsonable(fit.summary())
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

    lines = [f"orientations:      {p['n_orientations']} ({p['n_inliers']} inliers)"]
    if p["degenerate"]:  # no numbers from an undetermined plane
        lines.append(f"DEGENERATE:        {p['reason']}")
    else:
        lines += [
            f"primary position:  {vec(p['primary_position'])}  +- {num(p['primary_position_uncertainty_deg'], '.3f')} deg",
            f"plane normal:      {vec(p['plane_normal'])}  (Gibbs vectors: normal . g = {num(p['plane_offset'], '.6f')})",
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
