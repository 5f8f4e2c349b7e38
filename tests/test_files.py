"""Issue 10, item by item: hangs, memory bombs, damaged files, CSV quoting, exit codes, one-line stderr.

In-process calls of :func:`invpose.cli.main` (fast); the fuzz suite is ``tests/cli/test_cli_fuzz.py``.
"""

from __future__ import annotations

import csv
import gzip
import json
import os
import stat
from pathlib import Path

import nibabel as nib
import numpy as np
import pytest

from invpose import io
from invpose._files import atomic_write, csv_rows, existing_input, finite_number, limits, read_text
from invpose.retrieval.batch import read_table, write_table
from invpose.cli import main
from invpose.errors import InputError


def run(capsys, *argv):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def assert_bad(capsys, *argv, match=""):
    code, out, err = run(capsys, *argv)
    assert code == 2, (code, out, err)
    assert out == ""
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert match in err, err
    return err


@pytest.fixture
def fifo(tmp_path):
    p = tmp_path / "f.csv"
    os.mkfifo(p)
    return p


@pytest.fixture
def matches(tmp_path):
    p = tmp_path / "m.csv"
    p.write_text("x1,y1,x2,y2\n" + "".join(f"{i},{(3 * i) % 7},{i + 1},{i % 5}\n" for i in range(20)))
    return p


def _nifti_header_only(path, shape, compress):
    hdr = nib.Nifti1Header()
    hdr.set_data_shape(shape)
    hdr.set_data_dtype(np.uint8)
    blob = hdr.binaryblock + b"\0" * 4
    path.write_bytes(gzip.compress(blob) if compress else blob)
    return path


# ------------------------------------------------------------------------- 1. hangs, unbounded reads


@pytest.mark.parametrize("argv", [
    ("moments", "{fifo}"), ("calibrate", "--pair", "{fifo}", "--image-size", "512", "512"),
    ("calibrate", "--pair", "{m},{fifo}", "--image-size", "512", "512"), ("search", "{m}", "--index", "{fifo}"),
    ("moments", "/dev/zero"), ("calibrate", "--pair", "{m},/dev/urandom", "--image-size", "512", "512"),
    ("search", "{m}", "--index", "/dev/zero"), ("batch", "{m}", "--out", "{fifo}"),
])
def test_fifos_and_devices_are_refused_without_reading(capsys, fifo, matches, argv):
    argv = [a.format(fifo=fifo, m=matches) for a in argv]
    assert_bad(capsys, *argv, match="expected a regular file" if "batch" not in argv else "not a regular file")


def test_text_inputs_have_a_size_limit(tmp_path):
    p = tmp_path / "big.xyz"
    p.write_text("1 2 3\n" * 1000)
    with pytest.raises(InputError, match="limit"):
        read_text(p, max_bytes=100)
    with pytest.raises(InputError, match="directory"):
        existing_input(tmp_path, "file")
    assert existing_input(tmp_path, "dir") == tmp_path


# ---------------------------------------------------------------------------- 2. memory bombs


def test_compressed_header_bomb_is_refused_by_the_voxel_limit(capsys, tmp_path):
    bomb = _nifti_header_only(tmp_path / "bomb.nii.gz", (2000, 2000, 2000), compress=True)
    assert_bad(capsys, "moments", bomb, match="--max-voxels")
    with limits(max_voxels=10**10), pytest.raises(InputError, match="bomb.nii.gz"):
        io.load(bomb)  # allowed by the limit, then the short stream is an error, not an allocation


def test_max_voxels_override_lets_a_small_volume_through_or_not(capsys, tmp_path):
    p = tmp_path / "v.nii.gz"
    nib.save(nib.Nifti1Image(np.random.default_rng(0).random((6, 7, 8)).astype(np.float32), np.eye(4)), p)
    assert run(capsys, "moments", p, "--json")[0] == 0
    assert_bad(capsys, "moments", p, "--max-voxels", "100", match="336 voxels")
    assert_bad(capsys, "moments", p, "--max-voxels", "0", match="--max-voxels")


@pytest.mark.parametrize("name,shape", [("short.nii", (2000, 2000, 2000)), ("lie.npy", (100000, 100000, 100000)),
                                        ("short3.npy", (10, 10, 10))])
def test_headers_promising_more_than_the_file_holds(capsys, tmp_path, name, shape):
    p = tmp_path / name
    if name.endswith(".nii"):
        _nifti_header_only(p, shape, compress=False)
    else:
        with open(p, "wb") as f:
            np.lib.format.write_array_header_1_0(f, {"descr": "<f8", "fortran_order": False, "shape": shape})
            f.write(b"\0" * 64)
    assert_bad(capsys, "moments", p, match="truncated or damaged")
    with pytest.raises(InputError, match="truncated"):
        io.load(p, lazy=True)


def test_npz_member_header_checked_before_inflating(tmp_path):
    p = tmp_path / "z.npz"
    np.savez_compressed(p, volume=np.ones((64, 64, 64), np.uint8))
    with limits(max_voxels=1000), pytest.raises(InputError, match="'volume'.*262144 voxels"):
        io.load(p)
    assert io.load(p).shape == (64, 64, 64)  # the default limit lets it through


# ---------------------------------------------------------------------------- 3. damaged user files


def test_atomic_write_replaces_whole_or_not_at_all(tmp_path):
    out = tmp_path / "fig.png"
    out.write_bytes(b"old contents")
    os.chmod(out, 0o640)

    def fail(tmp):
        with open(tmp, "wb") as f:
            f.write(b"half")
        raise KeyboardInterrupt  # as a kill during the write

    with pytest.raises(KeyboardInterrupt):
        atomic_write(out, fail)
    assert out.read_bytes() == b"old contents"
    assert sorted(q.name for q in tmp_path.iterdir()) == ["fig.png"]  # no temporary file left
    atomic_write(out, lambda tmp: Path(tmp).write_bytes(b"new"))
    assert out.read_bytes() == b"new" and stat.S_IMODE(out.stat().st_mode) == 0o640


def test_atomic_write_refuses_fifos_and_directories(tmp_path, fifo):
    for target in (fifo, tmp_path):
        with pytest.raises(InputError, match="not a regular file"):
            atomic_write(target, lambda tmp: None)


def test_batch_keeps_a_users_partial_file(capsys, tmp_path):
    np.save(tmp_path / "a.npy", np.random.default_rng(1).random((6, 7, 8)))
    mine = tmp_path / "res.csv.partial"
    mine.write_text("my notes\n")
    code, out, err = run(capsys, "batch", tmp_path / "a.npy", "--out", tmp_path / "res.csv", "--no-progress")
    assert code == 0, err
    assert mine.read_text() == "my notes\n"
    assert [r["file"] for r in read_table(tmp_path / "res.csv")] == [str((tmp_path / "a.npy").resolve())]


# -------------------------------------------------------------------------- 4. CSV with odd names


@pytest.mark.parametrize("odd", ["a\nb.npy", "a\u2028b.npy", "a\u0085b.npy", 'q"uote,comma.npy'])
def test_tables_round_trip_odd_file_names(tmp_path, odd):
    cols = ["file", "ok", "error", "mass"]
    rows = [{"file": f"/x/{odd}{i}", "ok": True, "error": "", "mass": float(i)} for i in range(3)]
    p = tmp_path / "t.csv"
    for _ in range(3):  # rerun: read and write again, the table must stay 3 rows
        write_table(rows, p, cols)
        rows = read_table(p)
        assert [r["file"] for r in rows] == [f"/x/{odd}{i}" for i in range(3)]
    assert len(csv_rows(p)) == 4


def test_bom_is_accepted_by_every_text_reader(capsys, tmp_path, matches):
    pts = tmp_path / "p.csv"
    pts.write_bytes(b"\xef\xbb\xbfx,y,z\n0,0,0\n1,0,0\n0,2,0\n0,0,3\n1,1,1\n")
    assert run(capsys, "moments", pts, "--json")[0] == 0
    bom = tmp_path / "mb.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + matches.read_bytes())
    assert csv_rows(bom)[0] == ["x1", "y1", "x2", "y2"]


# --------------------------------------------------------------------------- 5. exit 1 is a bug


def test_non_utf8_and_edited_tables_are_bad_input(capsys, tmp_path):
    np.save(tmp_path / "q.npy", np.random.default_rng(2).random((6, 7, 8)))
    latin = tmp_path / "latin.csv"
    latin.write_bytes("file,ok\n/x/caf\xe9.npy,True\n".encode("latin-1"))
    assert_bad(capsys, "search", tmp_path / "q.npy", "--index", latin, match="not UTF-8")
    edited = tmp_path / "edited.csv"
    edited.write_text("file,ok,degenerate,inv_order,inv_0\n/x/a.npy,True,False,abc,1\n")
    assert_bad(capsys, "search", tmp_path / "q.npy", "--index", edited, match="inv_order")
    missing = tmp_path / "missing.csv"
    missing.write_text("file,ok,degenerate,inv_order,inv_0\n/x/a.npy,True,False,4,1\n")
    assert_bad(capsys, "search", tmp_path / "q.npy", "--index", missing, match="no column")
    unrelated = tmp_path / "unrelated.csv"
    unrelated.write_text("file,size\nreport.pdf,12kB\n")
    assert_bad(capsys, "batch", tmp_path / "q.npy", "--out", unrelated, "--no-progress", match="column 'size'")
    assert unrelated.read_text() == "file,size\nreport.pdf,12kB\n"


@pytest.mark.parametrize("size", [("nan", "512"), ("inf", "512"), ("1e308", "512"), ("1", "1"), ("-5", "512")])
def test_calibrate_image_size_is_validated(capsys, matches, size):
    assert_bad(capsys, "calibrate", "--pair", matches, "--image-size", *size, match="--image-size")


@pytest.mark.parametrize("aspect", ["1e308", "nan", "0", "-1"])
def test_calibrate_aspect_is_validated(capsys, matches, aspect):
    assert_bad(capsys, "calibrate", "--pair", matches, "--image-size", "512", "512", "--aspect", aspect,
               match="--aspect")


def test_deep_json_and_huge_values_are_bad_input(capsys, tmp_path, matches):
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100000 + "]" * 100000)
    assert_bad(capsys, "calibrate", "--pair", f"{matches},{deep}", "--image-size", "512", "512", match="expected")
    vol = tmp_path / "huge.npy"
    np.save(vol, np.full((5, 6, 7), 1e300))
    assert_bad(capsys, "invariants", vol, match="overflow")
    code, out, _ = run(capsys, "moments", vol, "--json")  # the moments themselves are finite: a valid answer
    assert code == 0 and None not in json.loads(out)["moments"][0][0]
    pts = tmp_path / "far.xyz"
    pts.write_text("".join(f"{1e300 * (i + 1)} {i} {2 * i}\n" for i in range(5)))
    assert_bad(capsys, "moments", pts, match="overflow")


def test_finite_number_rules():
    assert finite_number("2.5", "x", positive=True) == 2.5
    for bad, rule in (("nan", {}), ("inf", {}), ("0", {"positive": True}), ("1e9", {"high": 1e6}), ("x", {})):
        with pytest.raises(InputError, match="^x "):
            finite_number(bad, "x", **rule)


# ----------------------------------------------------------------------- 7. truncated, lying files


def test_ply_declaring_more_vertices_than_it_holds(capsys, tmp_path):
    p = tmp_path / "lie.ply"
    p.write_text("ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
                 "property float z\nend_header\n0 0 0\n")
    assert_bad(capsys, "moments", p)


def test_obj_with_vertices_only_is_not_a_point_set(capsys, tmp_path):
    p = tmp_path / "v.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n")
    assert_bad(capsys, "moments", p, match="no faces")


def test_image_pixel_limit(tmp_path):
    import imageio.v3 as iio

    p = tmp_path / "big.png"
    iio.imwrite(p, np.zeros((300, 400), np.uint8))
    with limits(max_pixels=100_000), pytest.raises(InputError, match="400 x 300 pixels"):
        io.load_image(p)
    assert io.load_image(p).shape == (300, 400)


# ------------------------------------------------------------------------------ 8. one stderr line


@pytest.mark.parametrize("argv", [(), ("listing",)])
def test_no_subcommand_is_one_usage_line(capsys, argv):
    err = assert_bad(capsys, *argv, match="a subcommand is required")
    assert "usage" not in err


def test_force_is_named_as_the_flag(capsys, tmp_path):
    import trimesh

    p = tmp_path / "open.stl"
    box = trimesh.creation.box()
    box.update_faces(np.arange(len(box.faces)) != 0)  # one face missing: not watertight
    box.export(p)
    err = assert_bad(capsys, "moments", p, "--mode", "solid")
    assert "force=True" not in err and "--force" in err


def test_warnings_do_not_reach_stderr_before_the_error(capsys, tmp_path):
    p = tmp_path / "nan.npy"
    np.save(p, np.array([[[np.nan, 1.0], [1.0, 1.0]], [[1.0, 1.0], [1.0, 1.0]]]))
    assert_bad(capsys, "moments", p)


# ------------------------------------------------------------------------------ 9. exit codes


def test_batch_exits_0_with_failures_counted(capsys, tmp_path):
    np.save(tmp_path / "good.npy", np.random.default_rng(3).random((6, 7, 8)))
    (tmp_path / "bad.npy").write_bytes(b"not an array")
    code, out, err = run(capsys, "batch", tmp_path, "--out", tmp_path / "r.csv", "--no-progress", "--json")
    assert code == 0, err
    summary = json.loads(out)
    assert summary["failed"] == 1 and summary["processed"] == 2
    with open(tmp_path / "r.csv", newline="") as f:
        assert sorted(r["ok"] for r in csv.DictReader(f)) == ["False", "True"]


def test_warp_output_is_replaced_whole_and_a_fifo_refused(capsys, tmp_path):
    import imageio.v3 as iio

    fifo = tmp_path / "f.png"
    os.mkfifo(fifo)
    img = np.zeros((40, 50), np.uint8)
    img[10:30, 12:40] = 180
    src, out = tmp_path / "in.png", tmp_path / "out.png"
    iio.imwrite(src, img)
    out.write_bytes(b"an older result")
    argv = ("warp", src, "--rotation-vector", "0", "0.02", "0", "--focal", "60")
    code, _, err = run(capsys, *argv, "-o", out)
    assert code == 0, err
    assert iio.imread(out).shape == (40, 50)
    assert sorted(q.name for q in tmp_path.iterdir()) == ["f.png", "in.png", "out.png"]
    assert_bad(capsys, *argv, "-o", fifo, match="not a regular file")


@pytest.mark.parametrize("extra", [("--equivalence-threshold", "nan"), ("--equivalence-threshold", "-1"),
                                   ("--focal", "1e308"), ("--principal-point", "1e308", "1e308")])
def test_camrot_numbers_are_validated(capsys, tmp_path, extra):
    import imageio.v3 as iio

    img = np.zeros((40, 50), np.uint8)
    img[10:30, 12:40] = 180
    iio.imwrite(tmp_path / "a.png", img)
    argv = ["camrot", tmp_path / "a.png", tmp_path / "a.png", "--focal", "500", *extra]
    assert_bad(capsys, *argv, match=extra[0])


def test_warp_with_no_visible_pixel_is_bad_input(capsys, tmp_path):
    import imageio.v3 as iio

    iio.imwrite(tmp_path / "a.png", np.full((40, 50), 100, np.uint8))
    assert_bad(capsys, "warp", tmp_path / "a.png", "--rotation-vector", "0", "3", "0", "--focal", "10", "-o",
               tmp_path / "w.png", match="no pixel of the input is visible")
    assert not (tmp_path / "w.png").exists()
