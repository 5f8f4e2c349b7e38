"""Can the moments tell a left-right flip? The mirror check of ``invpose.align`` on brains and on a chiral mesh.

For each realistic MNI152 pair (``realistic_pairs.standard_pairs``) and for the same pair with B's voxel
array flipped along its first axis (a header/orientation error), it prints the rigid fit's moment
residual, the best mirrored closed-form start and the best refined mirrored fit, both relative to the
rigid residual, and whether ``align`` warned. The same for the bunny (``shared/data``) moved, and
mirrored. Measured (2026-12-15): on brains the mirrored fit is 0.9-1.1x the rigid one whether or not
B is flipped (a head is nearly mirror-symmetric: moments cannot see the flip); a mirrored bunny is
2e-16x. ``align``'s ``MIRROR_GATE`` (20) is checked against the starts column.

Run: ``python benchmarks/bench_mirror.py [--folder /tmp/invpose_real]`` (needs nilearn for the template).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import tempfile
import warnings
from pathlib import Path

import nibabel
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from realistic_pairs import standard_pairs  # noqa: E402

import invpose  # noqa: E402
from invpose.objects3d._hypotheses import best_hypothesis, candidates  # noqa: E402

ALIGN = importlib.import_module("invpose.objects3d.align")


def _recorded() -> list[tuple[float, float, float]]:
    """Wrap align's mirror check so that each call records (rigid residual, best start, best refined)."""
    rows: list[tuple[float, float, float]] = []
    check = ALIGN._mirror_warning

    def recording(fit, ma, mb, chosen, residual):
        hyps = candidates(ma, mb, chosen.split("+")[0], np.eye(3), proper=False)
        if hyps:
            start = min(fit.residual_at(s) for s in fit.starts([R for _, R in hyps]))
            refined = best_hypothesis(fit, hyps, n_refine=2, alternative=False).refinement.residual_after
            rows.append((residual, start, refined))
        return check(fit, ma, mb, chosen, residual)

    ALIGN._mirror_warning = recording
    return rows


def _row(label: str, res, rows) -> None:
    r, start, refined = rows[-1] if rows else (np.nan, np.nan, np.nan)
    warned = any("mirrored alignment" in w for w in res.warnings)
    print(f"| {label} | {r:.3g} | {start / r:.3g} | {refined / r:.3g} | {'yes' if warned else 'no'} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--folder", default=str(Path(tempfile.gettempdir()) / "invpose_real"))
    args = ap.parse_args()
    rows = _recorded()
    print("| pair | rigid residual | mirrored start / rigid | mirrored refined / rigid | warned |")
    print("|---|---|---|---|---|")
    for pair in standard_pairs(Path(args.folder)):
        b = nibabel.load(pair.path_b)
        flipped = nibabel.Nifti1Image(np.asarray(b.dataobj)[::-1].copy(), b.affine)
        for label, other in ((pair.name, str(pair.path_b)), (pair.name + " B flipped", flipped)):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = invpose.align(str(pair.path_a), other)
            _row(label, res, rows)
    bunny = Path(__file__).resolve().parents[2] / "shared" / "data" / "meshes" / "bunny.ply"
    if bunny.exists():
        import trimesh

        mesh = trimesh.load(bunny)
        mirrored = mesh.copy()
        mirrored.apply_transform(np.diag([-1.0, 1.0, 1.0, 1.0]))
        mirrored.invert()  # keep the faces outward
        for label, other in (("bunny, rotated", mesh.copy().apply_transform(
                np.block([[invpose.rotations.matrix_from_rotvec([0.3, -0.2, 0.5]), np.ones((3, 1))],
                          [np.zeros((1, 3)), np.ones((1, 1))]]))), ("bunny, mirrored", mirrored)):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = invpose.align(mesh, other)
            _row(label, res, rows)
    print(f"\nalign refines the mirrored candidates only when the start column is < {ALIGN.MIRROR_GATE:g}")


if __name__ == "__main__":
    main()
