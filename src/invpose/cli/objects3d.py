"""CLI for 3-D objects: ``align``, ``invariants``, ``moments`` (ARCHITECTURE.md contract)."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ..errors import InputError
from ._common import (CommandResult, add_command, bounded_int, bounded_number, degenerate_exit, format_matrix,
                     jsonable)

#: Highest moment order that ``invariants`` and ``moments`` accept on the command line.
MAX_ORDER = 20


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
    >>> "align" in build_parser().format_help()
    True
    """
    p = add_command(sub, "align", _align, "align two objects (x_b = R x_a + t) without correspondences",
                    reads_volumes=True)
    p.add_argument("files", nargs="*", metavar="A B",
                   help="two object files (meshes, point sets, volumes); none: the built-in demo")
    _object_options(p)
    _density_options(p, pair=True)
    p.add_argument("--allow-reflection", action="store_true",
                   help="allow a rotoreflection (det R = -1); default: a rigid motion (proper rotation)")
    p.add_argument("--proper-only", action="store_true",
                   help="a proper rotation only: the default, accepted for old scripts")
    from ..objects3d._methods import METHODS, method_help  # the one table of closed forms
    p.add_argument("--method", choices=("auto", *METHODS), default="auto", help=method_help())
    p.add_argument("--refine", choices=("auto", "moments", "intensity", "icp", "none"), default=None,
                   help="finish: auto (default: icp for point sets without weights; for two meshes icp unless they are "
                        "copies or the surfaces confirm no pose; else moments), moments "
                        "(least squares over spherical moments), intensity (rigid Mattes mutual information with "
                        "SimpleITK from the moment pose; volumes; extra [medical]), icp (meshes and point sets: "
                        "candidate poses checked by ICP and the trimmed surface distance; small_gicp from the extra "
                        "[points], else a scipy loop), none")
    p.add_argument("--no-refine", action="store_true", help="same as --refine none")
    p.add_argument("--save-transform", metavar="OUT.tfm", default=None,
                   help="write the transform, A fixed, B moving: ITK .tfm/.txt/.h5 (LPS for NIfTI/DICOM), FSL .mat, "
                        "AFNI .aff12.1D, FreeSurfer .lta, X5 .x5 (docs/interop.md; default: none written)")
    p.add_argument("--transform-format", default=None, choices=("itk", "ants", "fsl", "afni", "lta", "x5"),
                   help="format of --save-transform and --init (default: from the suffix; .mat is FSL unless itk or "
                        "ants: ITK's binary .mat)")
    p.add_argument("--init", metavar="T", default=None,
                   help="start pose from a transform file (any format above; A its reference, B its moving image): "
                        "with --refine intensity one more start of the finish, the images choose; the result's "
                        "distance from it is reported (default: none)")
    p.add_argument("--resample", metavar="OUT.nii.gz", default=None,
                   help="write B resampled into A's grid (two volumes; default: none written)")
    p.add_argument("--sample", choices=("asymmetric", "isotropic"), default="asymmetric",
                   help="built-in object for the demo (isotropic: inertia ellipsoid is a sphere)")
    p.add_argument("--seed", type=bounded_int(0), default=None,
                   help="seed of the demo's random motion (default: a fresh one, printed)")
    p.add_argument("--plot", metavar="OUT.png", default=None,
                   help="draw both objects before and after alignment (default: no figure)")

    p = add_command(sub, "invariants", _invariants, "complete O(3) / SO(3) invariants of an object",
                    reads_volumes=True)
    p.add_argument("file", metavar="FILE", help="an object file (mesh, point set or volume)")
    _object_options(p)
    _density_options(p)
    p.add_argument("--order", type=bounded_int(3, MAX_ORDER), default=4, help="highest moment order")
    p.add_argument("--reflection-invariant", action="store_true", help="O(3) instead of SO(3) invariants")
    p.add_argument("--scale-invariant", action="store_true",
                   help="divide order n by m0 r^n (m0 the mass, r the radius of gyration)")
    p.add_argument("--plot", metavar="OUT.png", default=None,
                   help="draw the invariants as bar charts by (n, l) (default: no figure)")

    p = add_command(sub, "moments", _moments, "geometric moments M[p][q][r] of an object",
                    reads_volumes=True)
    p.add_argument("file", metavar="FILE", help="an object file (mesh, point set or volume)")
    _object_options(p)
    p.add_argument("--order", type=bounded_int(0, MAX_ORDER), default=3, help="highest total order p + q + r")
    p.add_argument("--central", action="store_true", help="about the centroid (default: about the origin)")


def _object_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mode", choices=("auto", "solid", "surface", "points"), default="auto",
                   help="mesh density: solid (watertight only), surface (area), points (vertices); "
                        "auto: solid for a watertight mesh, else surface")
    p.add_argument("--force", action="store_true", help="allow --mode solid on an open mesh")
    p.add_argument("--spacing", type=bounded_number("--spacing", positive=True, low=1e-9, high=1e9), nargs=3,
                   metavar=("SX", "SY", "SZ"), default=None,
                   help="voxel spacing for .npy/.tif volumes (default: 1 1 1, or the file's own)")
    p.add_argument("--exact", action="store_true",
                   help="integrate voxels as cubes (default: each voxel a point sample at its centre)")
    p.add_argument("--format", choices=("auto", "freesurfer", "gifti", "dicom"), default="auto",
                   help="reader for the input files (auto: by name; freesurfer: a surface not named lh.*/rh.*)")


def _density_options(p: argparse.ArgumentParser, pair: bool = False) -> None:
    """--background, --mask, --signed (volumes)."""
    both = "[,VALUE_B]" if pair else ""
    p.add_argument("--background", default=None, metavar=f"auto|none|VALUE{both}",
                   help="volume background: auto (default for NIfTI/DICOM/TIFF: Otsu level of each input's own "
                        "histogram, voxels weighted by max(v - level, 0)), none (raw values; default for .npy/.npz), "
                        f"otsu, noise, or a level{' (one for both, or A,B)' if pair else ''}")
    p.add_argument("--mask", default=None, metavar="MASK_A[,MASK_B]" if pair else "MASK",
                   help="binary mask volume(s), each on its own input's grid" + (" (one: for A)" if pair else "")
                        + "; default: no mask")
    p.add_argument("--signed", action="store_true",
                   help="negative voxel values are real signed weights (default: a small negative mass is kept "
                        "with a warning, a large one is refused unless --background removes it)")


def _density_kwargs(args: argparse.Namespace, pair: bool = False) -> dict[str, Any]:
    from ..background import parse_background

    out: dict[str, Any] = {"signed": bool(getattr(args, "signed", False))}
    if args.background is not None:
        specs = parse_background(args.background)
        out["background"] = (specs[0], specs[-1]) if pair else specs[0]
        if len(specs) == 2 and not pair:
            raise InputError("--background takes one value here")
    if args.mask is not None:
        masks = [m.strip() or None for m in args.mask.split(",")]
        if len(masks) > (2 if pair else 1):
            raise InputError("--mask takes " + ("MASK_A[,MASK_B]" if pair else "one file"))
        out["mask"] = (masks + [None])[:2] if pair else masks[0]
    return out


def _load(path: str, args: argparse.Namespace) -> Any:
    from ..io import load

    return load(path, mode=args.mode, spacing=args.spacing, force=args.force, format=args.format,
                signed=bool(getattr(args, "signed", False)))


def _opts(args: argparse.Namespace) -> dict[str, Any]:
    return {"exact": True} if args.exact else {}


def _align(args: argparse.Namespace) -> CommandResult:
    from ..objects3d.align import align

    truth = None
    if len(args.files) == 0:
        a, b, truth = _demo_pair(args.sample, args.seed, args.allow_reflection)
    elif len(args.files) == 2:
        a, b = (_load(f, args) for f in args.files)
    else:
        raise InputError("align takes two files A B, or none for the built-in demo")
    refine = "none" if args.no_refine else (args.refine or "auto")
    if args.no_refine and args.refine not in (None, "none"):
        raise InputError(f"--no-refine contradicts --refine {args.refine}")
    for flag, out in (("--save-transform", args.save_transform), ("--resample", args.resample), ("--plot", args.plot)):
        if out:
            _check_output_path(out, args.files, flag)
    init = None
    if args.init:
        from ..io._transforms import read_transform

        init = read_transform(args.init, format=args.transform_format, reference=_grid(a), moving=_grid(b))
    res = align(a, b, method=args.method, allow_reflection=args.allow_reflection, refine=refine, init=init,
                **_density_kwargs(args, pair=True), **_opts(args))
    payload = _alignment_payload(res, a, b)
    lines = []
    if truth is not None:
        lines += _demo_lines(payload, res, truth, args.sample)
    lines += _alignment_text(res)
    if truth is not None and not res.degenerate:
        lines.append(f"error: rotation {payload['demo']['rotation_error_deg']:.3g} deg, "
                     f"translation {payload['demo']['translation_error']:.3g}")
    if not res.degenerate:
        lines += _write_outputs(args, res, a, b, payload)
    if args.plot:
        from ..plot import plot_alignment

        payload["plot"] = str(plot_alignment(a, b, args.plot, alignment=res, **_opts(args)))
        lines.append(f"figure: {payload['plot']}")
    return CommandResult(jsonable(payload), "\n".join(lines), degenerate_exit(res.degenerate))


def _units(obj: Any) -> str:
    from ..io import units_of

    return units_of(obj)


def _alignment_payload(res: Any, a: Any, b: Any) -> dict[str, Any]:
    """The JSON object of ``invpose align`` (ARCHITECTURE.md contract plus ``method``, ``residual``, ...)."""
    return {
        "rotation": res.rotation,
        "translation": res.translation,
        "matrix": res.matrix,
        "units": _units(a),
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
        "inputs": [{k: v for k, v in info.items() if k != "notes"} for info in res.inputs],
        "refine": res.refine,
        "uncertainty": res.uncertainty,
        "verification": res.verification,
    }


def _alignment_text(res: Any) -> list[str]:
    """The readable report of ``invpose align``: the matrix named by its determinant (a rotoreflection
    for det -1, and then ``reflection: yes``), and one line each on what conditioning and ambiguity mean."""
    if res.degenerate:
        return [f"DEGENERATE: {res.reason} (conditioning {res.conditioning:.3g})"]
    mirrored = bool(np.linalg.det(res.rotation) < 0)
    kind = "rotoreflection" if mirrored else "rotation"
    modes = ", ".join(f"{x}: {_input_text(i)}" for x, i in zip("ab", res.inputs))
    unc = res.uncertainty or {}
    shown = np.isfinite(unc.get("rotation_deg", np.nan))
    out = [f"recovered {kind} R (x_b = R x_a + t):", format_matrix(res.rotation),
           f"reflection: {'yes (det R = -1)' if mirrored else 'no (det R = +1)'}",
           f"translation t: {np.round(res.translation, 6).tolist()}",
           f"inputs: {modes}",
           f"method: {res.method}   refine: {res.refine.get('method')}"
           + (f"   uncertainty: {unc['rotation_deg']:.2g} deg, {unc['translation']:.2g}" if shown else ""),
           *(_icp_lines(res) if res.refine.get("method") == "icp" else [
               *_quality_lines(res),
               f"invariant distance {res.invariant_distance:.3g} (0 for congruent copies)   "
               f"moment residual {res.residual:.3g}"]),
           *_verification_lines(res.verification)]
    return out


def _icp_lines(res: Any) -> list[str]:
    """After the ICP finish: how the surfaces confirm the pose (its trimmed distance, the overlap, the
    surface ambiguity and its threshold), then the moment start's numbers on one line, labelled as such."""
    from ..objects3d._clouds import AMBIGUOUS

    r = res.refine
    ov = r.get("overlap", {})
    return [f"checked against the surfaces: trimmed distance {r['metric_after']:.3g} at this pose "
            f"({r['metric_before']:.3g} at the moment start), {ov.get('a', np.nan):.0%} of a and "
            f"{ov.get('b', np.nan):.0%} of b in the overlap, {r.get('candidates', 0)} candidate poses"
            + (f", {' and '.join(r['smoothed'])} smoothed against noise" if r.get("smoothed") else ""),
            f"surface ambiguity {r['ambiguity']:.2g} (the best other pose's points within reach over this pose's: "
            f"above {AMBIGUOUS:g} undetermined, e.g. a symmetric object)",
            f"moment start (before the ICP): conditioning {res.conditioning:.3g}, "
            f"ambiguity {r['moments_ambiguity']:.2g}, "
            f"invariant distance {res.invariant_distance:.3g}, moved {r['moved_deg']:.2g} deg by the ICP"]


def _verification_lines(v: dict[str, Any] | None) -> list[str]:
    """One line on how the images confirm a volume alignment (none for meshes and point sets)."""
    if not v:
        return []
    return [f"checked against the images: mutual information {v['score']:.3f} at this pose, {v['typical']:.3f} "
            f"at a typical candidate, {v['runner_up']:.3f} at the best other pose ({v['runner_up_deg']:.0f} deg away); "
            f"{v['overlap']:.0%} of a's object inside b's field of view"
            + (f"; moments of the {v['density']}" if v.get("density") else "")]


def _input_text(info: dict[str, Any]) -> str:
    """``solid`` or ``volume (background 12.5, kept 31.0%)``."""
    bg = info.get("background")
    return str(info.get("mode")) + (f" (background {bg['level']:.4g}, kept {100 * bg['kept_fraction']:.1f}%)"
                                    if bg else "")


def _quality_lines(res: Any) -> list[str]:
    """One line each: conditioning (how far the closed form is from dividing by zero) and ambiguity
    (how close the runner-up alignment comes), with the thresholds the library applies."""
    from ..objects3d.align import AMBIGUITY_DEGENERATE, AMBIGUITY_WARN
    from ..objects3d.pose import WEAK_TOL

    return [f"conditioning {res.conditioning:.3g} (scale-free size of the smallest quantity the closed form divides "
            f"by: 0 = undetermined, below {WEAK_TOL:g} sensitive to noise)",
            f"ambiguity {res.ambiguity:.2g} (residual of this fit over that of the best different alignment: "
            f"above {AMBIGUITY_WARN:g} a warning, above {AMBIGUITY_DEGENERATE:g} undetermined, "
            "e.g. a symmetric object)"]


def _demo_lines(payload: dict[str, Any], res: Any, truth: tuple[np.ndarray, np.ndarray, int], sample: str) -> list[str]:
    from ..rotations import angle_between

    R_true, t_true, seed = truth
    err = angle_between(R_true, res.rotation) if not res.degenerate else float("nan")
    terr = float(np.linalg.norm(res.translation - t_true))
    refl = bool(np.linalg.det(R_true) < 0)
    payload["demo"] = {"object": f"built-in {sample} sample mesh", "seed": seed, "true_rotation": R_true,
                       "true_translation": t_true, "true_reflection": refl,
                       "rotation_error_deg": err, "translation_error": terr}
    what = "rotoreflected" if refl else "rotated"
    return [f"demo: built-in {sample} sample mesh and a copy {what} and moved at random (seed {seed})",
            "true R:", format_matrix(R_true), f"true translation: {np.round(t_true, 6).tolist()}", ""]


def _write_outputs(args: argparse.Namespace, res: Any, a: Any, b: Any, payload: dict[str, Any]) -> list[str]:
    """--save-transform and --resample."""
    lines = []
    if args.save_transform:
        from ..io._transforms import transform_format
        from ..objects3d.intensity import save_transform

        lps = _units(a) == "mm" and hasattr(a, "affine")
        fmt = transform_format(args.save_transform, args.transform_format)
        save_transform(args.save_transform, res.rotation, res.translation, lps=lps, fixed=_grid(a), moving=_grid(b),
                       inputs=list(args.files), format=args.transform_format)
        payload["transform_file"] = args.save_transform
        label = ("ITK, LPS" if lps else "ITK") if fmt == "itk" else fmt.upper()
        lines.append(f"transform: {args.save_transform} ({label})")
    if args.resample:
        from ..density import Volume
        from ..objects3d.intensity import resample_into, write_nifti

        if not (isinstance(a, Volume) and isinstance(b, Volume)):
            raise InputError("--resample needs two volumes")
        moved = resample_into(b, a, res.rotation, res.translation)
        write_nifti(args.resample, moved, a.affine, inputs=list(args.files))
        payload["resampled_file"] = args.resample
        lines.append(f"B resampled into A's grid: {args.resample}")
    return lines


def _grid(obj: Any) -> Any:
    """A volume's grid for the transform formats (None for meshes and point sets)."""
    from ..density import Volume
    from ..io._transforms import Grid

    return Grid.of(obj) if isinstance(obj, Volume) else None


def _check_output_path(out: str, inputs: list[str], flag: str = "--plot") -> None:
    """An output named by ``flag`` must not be one of the inputs (never written over)."""
    from pathlib import Path

    if any(Path(out).resolve() == Path(f).resolve() for f in inputs):
        raise InputError(f"{flag} {out} would write over an input file")


def _demo_pair(kind: str, seed: int | None,
               reflect: bool = False) -> tuple[Any, Any, tuple[np.ndarray, np.ndarray, int]]:
    """The built-in sample mesh and a copy moved by a random rotation (a random rotoreflection with
    ``reflect``) and translation."""
    from ..datasets import sample_mesh
    from ..rotations import random_rotoreflection

    if seed is None:
        seed = int(np.random.default_rng().integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    R = random_rotoreflection(rng) if reflect else random_rotoreflection(rng, False)
    t = rng.uniform(-5, 5, size=3)
    mesh_a = sample_mesh(kind)
    mesh_b = mesh_a.copy()
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    mesh_b.apply_transform(T)  # trimesh flips the winding for det < 0, so the solid stays valid
    return mesh_a, mesh_b, (R, t, seed)


def _invariants(args: argparse.Namespace) -> CommandResult:
    from ..objects3d.invariants import compute_invariants

    obj = _load(args.file, args)
    inv = compute_invariants(obj, args.order, reflection_invariant=args.reflection_invariant,
                             scale_invariant=args.scale_invariant, **_density_kwargs(args), **_opts(args))
    payload = {"order": args.order, "invariants": inv.values, "labels": list(inv.labels), "norms": inv.norms,
               "degenerate": inv.degenerate, "reason": inv.reason,
               "group": "O(3)" if args.reflection_invariant else "SO(3)"}
    if inv.degenerate:
        text = (f"DEGENERATE: {inv.reason}\n"
                f"classical invariants |F_nl| (incomplete): {np.array2string(inv.norms, precision=6)}")
    else:
        text = "\n".join(f"{lab:>16s} {v: .10g}" for lab, v in zip(inv.labels, inv.values))
    if args.plot:
        from pathlib import Path

        from ..plot import plot_invariants

        _check_output_path(args.plot, [args.file])
        title = (f"{Path(args.file).name}: {payload['group']} invariants up to order {args.order}"
                 + (", scale-invariant" if args.scale_invariant else ""))
        payload["plot"] = str(plot_invariants(inv, args.plot, title=title))
        text += f"\nfigure: {payload['plot']}"
    return CommandResult(jsonable(payload), text, degenerate_exit(inv.degenerate))


def _moments(args: argparse.Namespace) -> CommandResult:
    from ..moments.geometric import central_moments, geometric_moments

    obj = _load(args.file, args)
    fn = central_moments if args.central else geometric_moments
    M = fn(obj, order=args.order, **_opts(args))
    rows = [f"M[{p}][{q}][{r}] = {M[p, q, r]:.10g}" for p in range(args.order + 1)
            for q in range(args.order + 1 - p) for r in range(args.order + 1 - p - q)]
    return CommandResult(jsonable({"order": args.order, "central": args.central, "moments": M}), "\n".join(rows))
