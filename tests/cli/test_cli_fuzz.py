"""Fuzz suite of issue 10: every loader and every command, against the CLI contract.

Contract: the exit code is 0, 2 or 3; on 2, stdout is empty and stderr is one line; no file of the
user changes (outputs are written atomically, nothing is left behind); as a guard (not a performance
target) a child process under a 1 GiB address-space limit exits cleanly within its time on hostile
input (FIFOs, devices, header bombs) and its peak memory stays under 200 MB.

Fixed examples plus a bounded number of generated ones (``max_examples``): the file runs in well
under 90 s. Most calls are in-process (``invpose.cli.main``); a few subprocesses cover hangs and memory.
"""

from __future__ import annotations

import gzip
import hashlib
import io as _io
import json
import os
import resource
import subprocess
import sys
import tempfile
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from invpose.cli import main

FUZZ = settings(max_examples=25, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

# ------------------------------------------------------------------------------ valid seed files


def _seed_files(d: Path) -> dict[str, bytes]:
    """One small valid file of each format the loaders read, as bytes (truncated and mutated below)."""
    import imageio.v3 as iio
    import nibabel as nib
    import tifffile
    import trimesh

    rng = np.random.default_rng(0)
    vol = rng.random((6, 7, 8)).astype(np.float32)
    out: dict[str, bytes] = {}
    b = _io.BytesIO()
    np.save(b, vol)
    out["v.npy"] = b.getvalue()
    b = _io.BytesIO()
    np.savez(b, volume=vol, spacing=np.array([1.0, 2.0, 3.0]))
    out["v.npz"] = b.getvalue()
    for name in ("v.nii", "v.nii.gz"):
        nib.save(nib.Nifti1Image(vol, np.diag([1.0, 2.0, 3.0, 1.0])), d / name)
        out[name] = (d / name).read_bytes()
    tifffile.imwrite(d / "v.tif", (vol * 255).astype(np.uint8))
    out["v.tif"] = (d / "v.tif").read_bytes()
    img = np.zeros((32, 40), np.uint8)
    img[8:20, 10:30] = 200
    iio.imwrite(d / "i.png", img)
    out["i.png"] = (d / "i.png").read_bytes()
    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    for suffix in ("stl", "ply", "obj"):
        out[f"m.{suffix}"] = box.export(file_type=suffix) if suffix != "stl" else box.export(file_type="stl_ascii")
        if isinstance(out[f"m.{suffix}"], str):
            out[f"m.{suffix}"] = out[f"m.{suffix}"].encode()
    pts = rng.normal(size=(12, 3)) * [1, 2, 3]
    out["p.xyz"] = "".join(f"{x} {y} {z}\n" for x, y, z in pts).encode()
    out["p.csv"] = ("x,y,z\n" + "".join(f"{x},{y},{z}\n" for x, y, z in pts)).encode()
    from scipy.spatial.transform import Rotation

    K = np.array([[300.0, 0, 128], [0, 300, 128], [0, 0, 1]])
    R, t = Rotation.from_rotvec([0.05, 0.2, 0.02]).as_matrix(), np.array([1.0, 0.1, 0.05])
    X = rng.uniform([-2, -2, 4], [2, 2, 8], size=(30, 3))  # X2 = R X + t, both views see them
    x1, x2 = (K @ X.T).T, (K @ (X @ R.T + t).T).T
    uv = np.hstack([x1[:, :2] / x1[:, 2:], x2[:, :2] / x2[:, 2:]])
    out["m.csv"] = ("x1,y1,x2,y2\n" + "".join(",".join(map(repr, r)) + "\n" for r in uv.tolist())).encode()
    out["pose.json"] = json.dumps({"R": R.tolist(), "t": t.tolist()}).encode()
    q = np.column_stack([np.ones(12), 0.01 * rng.normal(size=12), 0.2 * rng.normal(size=12), 0.2 * rng.normal(size=12)])
    q /= np.linalg.norm(q, axis=1, keepdims=True)  # eye orientations near Listing's plane x = 0
    out["eye.csv"] = ("w,x,y,z\n" + "".join(",".join(map(repr, r)) + "\n" for r in q.tolist())).encode()
    return out


@pytest.fixture(scope="module")
def seeds(tmp_path_factory) -> dict[str, bytes]:
    return _seed_files(tmp_path_factory.mktemp("seeds"))


#: The command that reads each kind of file (``{f}``: the fuzzed file; ``{d}``: its folder).
COMMAND_OF = {
    "v.npy": ["moments", "{f}"], "v.npz": ["invariants", "{f}"], "v.nii": ["moments", "{f}"],
    "v.nii.gz": ["moments", "{f}", "--central"], "v.tif": ["moments", "{f}"], "i.png": ["warp", "{f}",
    "--rotation-vector", "0", "0.01", "0", "--focal", "50", "-o", "{d}/out.png"],
    "m.stl": ["moments", "{f}"], "m.ply": ["invariants", "{f}"], "m.obj": ["moments", "{f}"],
    "p.xyz": ["moments", "{f}"], "p.csv": ["invariants", "{f}", "--order", "3"],
    "m.csv": ["calibrate", "--pair", "{f},{d}/pose0.json", "--image-size", "256", "256", "--no-refine"],
    "pose.json": ["calibrate", "--pair", "{d}/m0.csv,{f}", "--image-size", "256", "256", "--no-refine"],
    "eye.csv": ["listing", "fit", "{f}"],
}


def _snapshot(d: Path) -> dict[str, str]:
    return {str(p.relative_to(d)): hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(d.rglob("*"))
            if p.is_file()}


def check_contract(capsys, argv: list[str], d: Path, outputs: tuple[str, ...] = ()) -> int:
    """Run ``invpose argv`` in-process and assert the contract; returns the exit code."""
    before = _snapshot(d)
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse usage errors
        code = exc.code
    out, err = capsys.readouterr()
    assert code in (0, 2, 3), (argv, code, err)
    if code == 2:
        assert out == "", (argv, out)
        assert err.count("\n") == 1 and "Traceback" not in err, (argv, err)
    after = _snapshot(d)
    changed = {k for k in before if before[k] != after.get(k)} | (set(after) - set(before))
    assert changed <= set(outputs), (argv, changed)  # no user file changed, no temporary file left
    return code


def _run_fuzzed(capsys, name: str, data: bytes, seeds: dict[str, bytes]) -> int:
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "m0.csv").write_bytes(seeds["m.csv"])
        (d / "pose0.json").write_bytes(seeds["pose.json"])
        f = d / name
        f.write_bytes(data)
        argv = [a.format(f=f, d=d) for a in COMMAND_OF[name]]
        return check_contract(capsys, argv, d, outputs=("out.png",))


# ------------------------------------------------------------------------- loaders: bytes, cuts


@pytest.mark.parametrize("name", sorted(COMMAND_OF))
def test_valid_seed_files_pass_the_contract(capsys, seeds, name):
    assert _run_fuzzed(capsys, name, seeds[name], seeds) in (0, 3)


@FUZZ
@given(name=st.sampled_from(sorted(COMMAND_OF)), cut=st.floats(0.0, 1.0), data=st.binary(max_size=64))
def test_truncated_and_garbled_files(capsys, seeds, name, cut, data):
    seed = seeds[name]
    n = int(len(seed) * cut)
    _run_fuzzed(capsys, name, seed[:n] + data, seeds)


@FUZZ
@given(name=st.sampled_from(sorted(COMMAND_OF)), data=st.binary(min_size=1, max_size=512))
def test_random_bytes(capsys, seeds, name, data):
    _run_fuzzed(capsys, name, data, seeds)


@FUZZ
@given(name=st.sampled_from(sorted(COMMAND_OF)), pos=st.floats(0.0, 1.0), flip=st.integers(1, 255))
def test_one_flipped_byte(capsys, seeds, name, pos, flip):
    seed = bytearray(seeds[name])
    i = min(int(len(seed) * pos), len(seed) - 1)
    seed[i] ^= flip
    _run_fuzzed(capsys, name, bytes(seed), seeds)


DTYPES = ["<f8", "<f4", "<i2", "|u1", "|b1", "<c16", "<U3", "|O", "<m8", ">f8", "|V4"]
SIZES = st.one_of(st.integers(0, 12), st.integers(0, 10**6), st.sampled_from([2**31, 2**32 + 1, 10**12]))


@FUZZ
@given(shape=st.lists(SIZES, min_size=0, max_size=4), dtype=st.sampled_from(DTYPES), fortran=st.booleans(),
       tail=st.integers(0, 4096), compress=st.booleans())
def test_npy_and_nifti_headers_with_random_shapes(capsys, shape, dtype, fortran, tail, compress):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        f = d / "h.npy"
        with open(f, "wb") as fh:
            np.lib.format.write_array_header_2_0(fh, {"descr": dtype, "fortran_order": fortran, "shape": tuple(shape)})
            fh.write(b"\x01" * tail)
        check_contract(capsys, ["moments", str(f)], d)
        if len(shape) in (3, 4) and dtype in ("<f4", "|u1", "<i2"):
            import nibabel as nib

            hdr = nib.Nifti1Header()
            hdr.set_data_shape(tuple(min(s, 32767) for s in shape))
            hdr.set_data_dtype(np.dtype(dtype))
            blob = hdr.binaryblock + b"\0" * (4 + tail)
            g = d / ("h.nii.gz" if compress else "h.nii")
            g.write_bytes(gzip.compress(blob) if compress else blob)
            check_contract(capsys, ["moments", str(g)], d)


ODD_FLOATS = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64),
                       st.sampled_from([1e300, -1e300, 1e-300, 5e-324, 1e154, 0.0, -0.0, 1e30]))


@FUZZ
@given(values=st.lists(ODD_FLOATS, min_size=6, max_size=24), command=st.sampled_from(["moments", "invariants"]))
def test_nan_inf_huge_tiny_numbers(capsys, values, command):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        v = np.zeros((3, 3, 3))
        v.flat[: min(len(values), 27)] = values[:27]
        np.save(d / "v.npy", v)
        check_contract(capsys, [command, str(d / "v.npy")], d)
        k = len(values) // 3 * 3
        (d / "p.xyz").write_text("".join(f"{a!r} {b!r} {c!r}\n" for a, b, c in np.reshape(values[:k], (-1, 3))))
        check_contract(capsys, [command, str(d / "p.xyz")], d)


# ----------------------------------------------------------------------------- CLI arguments

NUMBER_TEXT = st.one_of(st.sampled_from(["nan", "inf", "-inf", "0", "-1", "1e308", "1e-308", "1e200", "3", "x",
                                         "", "1,2", "0x10"]),
                        st.floats(allow_nan=False, allow_infinity=False).map(repr))


def _argv_for(command: str, n: list[str], d: Path) -> tuple[list[str], tuple[str, ...]]:
    """A command line of ``command`` with the fuzzed numbers ``n`` (and the outputs it may write)."""
    f = {"vol": f"{d}/v.npy", "img": f"{d}/i.png", "m": f"{d}/m.csv", "eye": f"{d}/eye.csv", "tab": f"{d}/t.csv"}
    table = {
        "moments": ["moments", f["vol"], "--order", n[0], "--spacing", n[1], n[2], n[3]],
        "invariants": ["invariants", f["vol"], "--order", n[0], "--background", n[1], "--plot", f"{d}/o.png"],
        "align": ["align", f["vol"], f"{d}/v2.npy", "--background", n[0], "--spacing", n[1], "1", "1"],
        "camrot": ["camrot", f["img"], f["img"], "--focal", n[0], "--principal-point", n[1], n[2],
                   "--equivalence-threshold", n[3]],
        "warp": ["warp", f["img"], "--rotation-vector", n[0], n[1], n[2], "--focal", n[3], "-o", f"{d}/o.png"],
        "calibrate": ["calibrate", "--pair", f["m"], "--image-size", n[0], n[1], "--aspect", n[2], "--no-refine"],
        "listing": ["listing", "fit", f["eye"], "--degrees"],
        "batch": ["batch", f["vol"], "--out", f["tab"], "--invariants", n[0], "--workers", n[1], "--no-progress"],
        "search": ["search", f["vol"], "--index", f["tab"], "-k", n[0]],
        "max-voxels": ["moments", f["vol"], "--max-voxels", n[0]],
    }
    return table[command], ("o.png", "t.csv")


@pytest.fixture(scope="module")
def cli_dir(tmp_path_factory, seeds):
    d = tmp_path_factory.mktemp("cli")
    for name, key in (("v.npy", "v.npy"), ("v2.npy", "v.npy"), ("i.png", "i.png"), ("m.csv", "m.csv"),
                      ("eye.csv", "eye.csv")):
        (d / name).write_bytes(seeds[key])
    return d


@settings(FUZZ, max_examples=40)
@given(command=st.sampled_from(["moments", "invariants", "align", "camrot", "warp", "calibrate", "listing", "batch",
                                "search", "max-voxels"]),
       numbers=st.lists(NUMBER_TEXT, min_size=4, max_size=4))
def test_cli_arguments_of_every_command(capsys, cli_dir, command, numbers):
    argv, outputs = _argv_for(command, numbers, cli_dir)
    check_contract(capsys, argv, cli_dir, outputs)


# ------------------------------------------------------- subprocesses: hangs and the memory ceiling

_AS_LIMIT = 1 << 30


def _limited() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (_AS_LIMIT, _AS_LIMIT))


def _png_header(width: int, height: int) -> bytes:
    """A PNG whose IHDR declares ``width`` x ``height`` gray pixels and whose data is a few bytes."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return len(data).to_bytes(4, "big") + kind + data + zlib.crc32(kind + data).to_bytes(4, "big")

    ihdr = width.to_bytes(4, "big") + height.to_bytes(4, "big") + bytes([8, 0, 0, 0, 0])
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b"")


def test_hostile_inputs_in_a_limited_child_process(tmp_path, seeds):
    """FIFOs, devices and header bombs: exit 2 within 60 s, peak memory < 200 MB, under RLIMIT_AS 1 GiB."""
    import nibabel as nib

    fifo = tmp_path / "f.csv"
    os.mkfifo(fifo)
    hdr = nib.Nifti1Header()
    hdr.set_data_shape((2000, 2000, 2000))
    hdr.set_data_dtype(np.uint8)
    (tmp_path / "bomb.nii.gz").write_bytes(gzip.compress(hdr.binaryblock + b"\0" * 4))
    with open(tmp_path / "lie.npy", "wb") as fh:
        np.lib.format.write_array_header_1_0(fh, {"descr": "<f8", "fortran_order": False, "shape": (10**5,) * 3})
    (tmp_path / "big.png").write_bytes(_png_header(12000, 12000))
    (tmp_path / "m.csv").write_bytes(seeds["m.csv"])
    (tmp_path / "ply.ply").write_text("ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\n"
                                      "property float y\nproperty float z\nend_header\n0 0 0\n")
    script = "\n".join([
        "import sys",
        "from invpose.cli import main",
        "cases = [l.split('\\t') for l in sys.stdin.read().splitlines()]",
        "for argv in cases:",
        "    try:",
        "        code = main(argv)",
        "    except SystemExit as e:",
        "        code = e.code",
        "    hwm = [l.split()[1] for l in open('/proc/self/status') if l.startswith('VmHWM')][0]",
        "    with open(sys.argv[1], 'a') as log:",  # VmHWM (kB): this program's peak, not the forking parent's
        "        log.write(f'{code} {hwm}\\n')",
    ])
    cases = [
        ["listing", "fit", str(fifo)], ["calibrate", "--pair", str(fifo), "--image-size", "512", "512"],
        ["search", str(tmp_path / "lie.npy"), "--index", str(fifo)], ["listing", "fit", "/dev/zero"],
        ["calibrate", "--pair", f"{tmp_path}/m.csv,/dev/urandom", "--image-size", "512", "512"],
        ["search", str(tmp_path / "lie.npy"), "--index", "/dev/zero"], ["moments", str(tmp_path / "bomb.nii.gz")],
        ["batch", str(tmp_path), "--out", str(tmp_path / "r.csv"), "--no-progress"],
        ["moments", str(tmp_path / "lie.npy")], ["camrot", str(tmp_path / "big.png"), str(tmp_path / "big.png"),
                                                 "--focal", "500"], ["moments", str(tmp_path / "ply.ply")],
    ]
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    log = tmp_path.parent / f"{tmp_path.name}.log"
    proc = subprocess.run([sys.executable, "-c", script, str(log)], input="\n".join("\t".join(c) for c in cases),
                          capture_output=True, text=True, timeout=120, preexec_fn=_limited, env=env)
    assert proc.returncode == 0, proc.stderr[-2000:]
    results = [line.split() for line in log.read_text().splitlines()]
    assert len(results) == len(cases), (proc.stdout, proc.stderr[-2000:])
    codes = [int(c) for c, _ in results]
    assert codes == [2] * (len(cases) - 4) + [0, 2, 2, 2], list(zip(codes, cases))  # batch: failures as rows
    assert max(int(kb) for _, kb in results) < 200 * 1024, results
    lines = proc.stderr.strip().splitlines()  # one line per rejected input, and batch's count of failed rows
    assert len(lines) == len(cases) and "files failed" in lines[7], lines
