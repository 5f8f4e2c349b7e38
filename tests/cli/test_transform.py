"""``invpose transform apply|compare`` and ``align --save-transform/--init/--transform-format`` (issue 23)."""

from __future__ import annotations

import json
import subprocess
import sys

import nibabel as nib
import numpy as np
import pytest
from scipy import ndimage
from scipy.spatial.transform import Rotation

from invpose.io._transforms import read_transform, write_transform


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "invpose", *args], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """A smooth asymmetric volume A (2 mm, RAS) and B = A moved by a known M onto an oblique LAS grid."""
    from invpose.io._transforms import Grid
    from invpose.density import Volume
    from invpose.objects3d.intensity import resample_matrix

    d = tmp_path_factory.mktemp("pair")
    rng = np.random.default_rng(0)
    data = ndimage.gaussian_filter(rng.random((40, 44, 36)), 3.0).astype(np.float32)
    data[:20, :30, 10:30] += 0.2
    ijk = np.stack(np.indices(data.shape), -1) - (np.array(data.shape) - 1) / 2
    data *= np.clip((0.85 - np.linalg.norm(ijk / (np.array(data.shape) / 2), axis=-1)) / 0.3, 0, 1)  # 0 at the border
    aff_a = np.diag([2.0, 2.0, 2.0, 1.0])
    aff_a[:3, 3] = [-40.0, -44.0, -36.0]
    m = np.eye(4)
    m[:3, :3] = Rotation.from_rotvec([0.1, -0.2, 0.25]).as_matrix()
    m[:3, 3] = [3.0, -2.0, 5.0]
    aff_b = np.eye(4)
    aff_b[:3, :3] = Rotation.from_rotvec([0.05, 0.1, 0.0]).as_matrix() @ np.diag([-2.0, 2.0, 2.0])
    aff_b[:3, 3] = m[:3, 3] - aff_b[:3, :3] @ np.array([24.5, 24.5, 22.5])
    b = resample_matrix(Volume(data, affine=aff_a), Grid(aff_b, (50, 50, 46)), np.linalg.inv(m)).astype(np.float32)
    pa, pb = d / "a.nii.gz", d / "b.nii.gz"
    nib.save(nib.Nifti1Image(data, aff_a), pa)
    nib.save(nib.Nifti1Image(b, aff_b), pb)
    return pa, pb, m


@pytest.mark.parametrize("name", ["t.tfm", "t.lta", "t.aff12.1D", "t.mat", "t.x5"])
def test_apply_and_compare(pair, tmp_path, name):
    pa, pb, m = pair
    t = write_transform(tmp_path / name, m, reference=pa, moving=pb)
    out = tmp_path / "b_in_a.nii.gz"
    p = run("transform", "apply", str(t), str(pb), "--reference", str(pa), "-o", str(out), "--json")
    assert p.returncode == 0, p.stderr
    back, a = nib.load(out).get_fdata(), nib.load(pa).get_fdata()
    assert np.corrcoef(back.ravel(), a.ravel())[0, 1] >= 0.99
    other = write_transform(tmp_path / "other.x5", m @ _turn(1.0), reference=pa, moving=pb)
    q = run("transform", "compare", str(t), str(other), "--reference", str(pa), "--moving", str(pb), "--json")
    assert q.returncode == 0, q.stderr
    d = json.loads(q.stdout)
    assert abs(d["rotation_deg"] - 1.0) < 1e-4 and d["points"] == 9
    assert d["displacement"]["max"] >= d["displacement"]["mean"] > 0


def _turn(deg: float) -> np.ndarray:
    r = np.eye(4)
    r[:3, :3] = Rotation.from_rotvec([0.0, 0.0, np.radians(deg)]).as_matrix()
    return r


def test_align_writes_every_format_and_starts_from_init(pair, tmp_path):
    pa, pb, m = pair
    for name, fmt in (("a.lta", None), ("a.aff12.1D", None), ("a_ants.mat", "ants"), ("a.h5", None)):
        args = ["align", str(pa), str(pb), "--save-transform", str(tmp_path / name), "--json"]
        p = run(*args, *(["--transform-format", fmt] if fmt else []))
        assert p.returncode == 0, p.stderr
        res = json.loads(p.stdout)
        got = read_transform(tmp_path / name, format=fmt, reference=pa, moving=pb)
        assert np.allclose(got, np.array(res["matrix"]), atol=1e-5)
    init = write_transform(tmp_path / "init.tfm", m @ _turn(30.0), reference=pa, moving=pb)
    p = run("align", str(pa), str(pb), "--init", str(init), "--json")
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout)
    assert res["refine"]["init"]["rotation_deg"] > 20 and any("init pose" in w for w in res["warnings"])


def test_bad_transform_inputs_are_one_line_errors(pair, tmp_path):
    pa, pb, _ = pair
    bad = tmp_path / "bad.tfm"
    bad.write_text("nonsense\n")
    for args in (("transform", "compare", str(bad), str(bad)),
                 ("transform", "apply", str(bad), str(pb), "--reference", str(pa), "-o", str(tmp_path / "o.nii")),
                 ("align", str(pa), str(pb), "--save-transform", str(tmp_path / "x.xfm")),
                 ("transform", "apply", str(bad), str(pb), "--reference", str(pa), "-o", str(pb))):
        p = run(*args)
        assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, (args, p.stderr)
