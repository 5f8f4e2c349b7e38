"""CLI for 3-D objects: ``align``, ``invariants``, ``moments`` (ARCHITECTURE.md contract)."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ..errors import InputError
from .common import CommandResult, add_command, degenerate_exit, format_matrix, jsonable


def register(sub: Any) -> None:
    p = add_command(sub, "align", _align, "align two objects (x_b = R x_a + t) without correspondences")
    p.add_argument("files", nargs="*", metavar="A B", help="two object files; none: the built-in demo")
    _object_options(p)
    p.add_argument("--proper-only", action="store_true", help="forbid reflections")
    p.add_argument("--method", choices=("auto", "principal", "canterakis"), default="auto")
    p.add_argument("--no-refine", action="store_true", help="skip the least-squares refinement")
    p.add_argument("--sample", choices=("asymmetric", "isotropic"), default="asymmetric",
                   help="built-in object for the demo (isotropic: inertia ellipsoid is a sphere)")
    p.add_argument("--seed", type=int, default=None, help="seed of the demo's random rotoreflection")
    p.add_argument("--plot", metavar="OUT.png", default=None, help="draw both objects before and after alignment")

    p = add_command(sub, "invariants", _invariants, "complete O(3) / SO(3) invariants of an object")
    p.add_argument("file")
    _object_options(p)
    p.add_argument("--order", type=int, default=4, help="highest moment order (>= 3)")
    p.add_argument("--reflection-invariant", action="store_true", help="O(3) instead of SO(3) invariants")
    p.add_argument("--scale-invariant", action="store_true", help="divide order n by m0 r^n")
    p.add_argument("--plot", metavar="OUT.png", default=None, help="draw the invariants as bar charts by (n, l)")

    p = add_command(sub, "moments", _moments, "geometric moments M[p][q][r] of an object")
    p.add_argument("file")
    _object_options(p)
    p.add_argument("--order", type=int, default=3)
    p.add_argument("--central", action="store_true", help="about the centroid")


def _object_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mode", choices=("auto", "solid", "surface", "points"), default="auto",
                   help="mesh density: solid (watertight only), surface (area), points (vertices)")
    p.add_argument("--force", action="store_true", help="allow --mode solid on an open mesh")
    p.add_argument("--spacing", type=float, nargs=3, metavar=("SX", "SY", "SZ"), default=None,
                   help="voxel spacing for .npy/.tif volumes")
    p.add_argument("--exact", action="store_true", help="integrate voxels as cubes instead of centre samples")
    p.add_argument("--format", choices=("auto", "freesurfer", "gifti", "dicom"), default="auto",
                   help="reader for the input files (auto: by name; freesurfer: a surface not named lh.*/rh.*)")


def _load(path: str, args: argparse.Namespace) -> Any:
    from ..io import load

    return load(path, mode=args.mode, spacing=args.spacing, force=args.force, format=args.format)


def _opts(args: argparse.Namespace) -> dict[str, Any]:
    return {"exact": True} if args.exact else {}


def _align(args: argparse.Namespace) -> CommandResult:
    from ..objects3d.align import align

    truth = None
    if len(args.files) == 0:
        a, b, truth = _demo_pair(args.sample, args.seed)
    elif len(args.files) == 2:
        a, b = (_load(f, args) for f in args.files)
    else:
        raise InputError("align takes two files A B, or none for the built-in demo")
    res = align(a, b, method=args.method, proper_only=args.proper_only, refine=not args.no_refine, **_opts(args))
    payload: dict[str, Any] = {
        "rotation": res.rotation,
        "translation": res.translation,
        "reflection": res.reflection,
        "degenerate": res.degenerate,
        "reason": res.reason,
        "conditioning": res.conditioning,
        "invariant_distance": res.invariant_distance,
        "method": res.method,
        "residual": res.residual,
        "refinement_deg": res.refinement_deg,
        "ambiguity": res.ambiguity,
        "warnings": list(res.warnings),
    }
    lines = []
    if truth is not None:
        from ..rotations import angle_between

        R_true, t_true, seed = truth
        err = angle_between(R_true, res.rotation) if not res.degenerate else float("nan")
        terr = float(np.linalg.norm(res.translation - t_true))
        payload.update({"demo": {"object": f"built-in {args.sample} sample mesh", "seed": seed, "true_rotation": R_true,
                                 "true_translation": t_true, "true_reflection": bool(np.linalg.det(R_true) < 0),
                                 "rotation_error_deg": err, "translation_error": terr}})
        lines += [f"demo: built-in {args.sample} sample mesh and a copy rotoreflected at random (seed {seed})",
                  "true rotation:", format_matrix(R_true), f"true translation: {np.round(t_true, 6).tolist()}", ""]
    if res.degenerate:
        lines.append(f"DEGENERATE: {res.reason} (conditioning {res.conditioning:.3g})")
    else:
        lines += ["recovered rotation (x_b = R x_a + t):", format_matrix(res.rotation),
                  f"translation: {np.round(res.translation, 6).tolist()}",
                  f"reflection: {'yes' if res.reflection else 'no'}   method: {res.method}   "
                  f"conditioning: {res.conditioning:.3g}",
                  f"invariant distance: {res.invariant_distance:.3g}   moment residual: {res.residual:.3g}   "
                  f"ambiguity: {res.ambiguity:.2g}"]
        if truth is not None:
            lines.append(f"error: rotation {payload['demo']['rotation_error_deg']:.3g} deg, "
                         f"translation {payload['demo']['translation_error']:.3g}")
    if args.plot:
        from ..plot import plot_alignment

        _check_plot_path(args.plot, args.files)
        payload["plot"] = str(plot_alignment(a, b, args.plot, alignment=res, **_opts(args)))
        lines.append(f"figure: {payload['plot']}")
    return CommandResult(jsonable(payload), "\n".join(lines), degenerate_exit(res.degenerate))


def _check_plot_path(plot: str, inputs: list[str]) -> None:
    from pathlib import Path

    if any(Path(plot).resolve() == Path(f).resolve() for f in inputs):
        raise InputError(f"--plot {plot} would write over an input file")


def _demo_pair(kind: str, seed: int | None) -> tuple[Any, Any, tuple[np.ndarray, np.ndarray, int]]:
    from ..datasets import sample_mesh
    from ..rotations import random_rotoreflection

    if seed is None:
        seed = int(np.random.default_rng().integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    R = random_rotoreflection(rng)
    t = rng.uniform(-5, 5, size=3)
    mesh_a = sample_mesh(kind)
    mesh_b = mesh_a.copy()
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    mesh_b.apply_transform(T)  # trimesh flips the winding for det < 0, so the solid stays valid
    return mesh_a, mesh_b, (R, t, seed)


def _check_order(order: int, lo: int) -> None:
    if order < lo or order > 20:
        raise InputError(f"--order must be between {lo} and 20, got {order}")


def _invariants(args: argparse.Namespace) -> CommandResult:
    from ..objects3d.invariants import compute_invariants

    _check_order(args.order, 3)
    obj = _load(args.file, args)
    inv = compute_invariants(obj, args.order, reflection_invariant=args.reflection_invariant,
                             scale_invariant=args.scale_invariant, **_opts(args))
    payload = {"order": args.order, "invariants": inv.values, "labels": list(inv.labels), "norms": inv.norms,
               "degenerate": inv.degenerate, "reason": inv.reason,
               "group": "O(3)" if args.reflection_invariant else "SO(3)"}
    if inv.degenerate:
        text = f"DEGENERATE: {inv.reason}\nclassical invariants |F_nl| (incomplete): {np.array2string(inv.norms, precision=6)}"
    else:
        text = "\n".join(f"{lab:>16s} {v: .10g}" for lab, v in zip(inv.labels, inv.values))
    if args.plot:
        from pathlib import Path

        from ..plot import plot_invariants

        _check_plot_path(args.plot, [args.file])
        group = "O(3)" if args.reflection_invariant else "SO(3)"
        title = f"{Path(args.file).name}: {group} invariants up to order {args.order}" + (", scale-invariant" if args.scale_invariant else "")
        payload["plot"] = str(plot_invariants(inv, args.plot, title=title))
        text += f"\nfigure: {payload['plot']}"
    return CommandResult(jsonable(payload), text, degenerate_exit(inv.degenerate))


def _moments(args: argparse.Namespace) -> CommandResult:
    from ..moments.geometric import central_moments, geometric_moments

    _check_order(args.order, 0)
    obj = _load(args.file, args)
    fn = central_moments if args.central else geometric_moments
    M = fn(obj, order=args.order, **_opts(args))
    rows = [f"M[{p}][{q}][{r}] = {M[p, q, r]:.10g}" for p in range(args.order + 1)
            for q in range(args.order + 1 - p) for r in range(args.order + 1 - p - q)]
    return CommandResult(jsonable({"order": args.order, "central": args.central, "moments": M}), "\n".join(rows))
