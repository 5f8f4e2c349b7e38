"""Fuzz round 3 (issue 21): seeded random mutations of the formats this round opened -- MetaImage
``.mhd`` and NRRD ``.nhdr`` with their external data, glTF with its buffers, GIfTI in its three
encodings, DICOM series geometry, the point-cloud readers ``.pcd``/``.las``/``.e57`` and the transform
files ``.tfm``/``.mat``/``.lta``/``.aff12.1D``/``.x5``/``.h5``.

Every mutated input must give :class:`InputError` (the CLI's exit 2) or an answer that holds up:
finite moments up to order 2 (a transform: a finite 4x4 with last row (0, 0, 0, 1)) and the same
answer when read again (a reader of uninitialised memory differs); never another exception (exit 1),
a hang (a 10 s alarm per input) or a non-repeatable answer. Every 6th object input also goes through
``invpose moments`` (exit 0, 2 or 3; on exit 2 one line on stderr). Fixed seeds: the same inputs each
run, about 1,200 of them in about 30 s (``-s`` prints the totals).
"""

from __future__ import annotations

import contextlib
import gzip
import json
import os
import re
import shutil
import signal
import time
import warnings
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import nibabel as nib
import numpy as np
import pytest
import trimesh

from invpose import geometric_moments, io
from invpose.cli import main
from invpose.errors import InputError

sitk = pytest.importorskip("SimpleITK")

NUMBERS = [b"0", b"-1", b"-5", b"1", b"2", b"7", b"1000000000", b"2147483648", b"18446744073709551616", b"nan",
           b"inf", b"-inf", b"1e300", b"1e-320", b"", b"x", b"3.5", b"-0", b"255"]
_NUMBER = re.compile(rb"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def mutate(data: bytes, rng: np.random.Generator) -> bytes:
    """One random damage: a number replaced by a hostile one, a line dropped or repeated, bytes flipped,
    zeroed or inserted, the file cut or extended."""
    op = rng.integers(8)
    numbers = list(_NUMBER.finditer(data[:1 << 16]))
    if op <= 2 and numbers:
        m = numbers[rng.integers(len(numbers))]
        return data[:m.start()] + NUMBERS[rng.integers(len(NUMBERS))] + data[m.end():]
    if op == 3 and b"\n" in data[:1 << 16]:
        lines = data.split(b"\n")
        k = int(rng.integers(min(len(lines), 60)))
        return b"\n".join(lines[:k] + lines[k + 1:] if rng.random() < 0.5 else lines[:k + 1] + lines[k:])
    if op == 4:
        return data[:int(rng.integers(len(data)))]
    if op == 5:
        return data + bytes(rng.integers(0, 256, int(rng.integers(1, 200)), dtype=np.uint8))
    out = bytearray(data)
    for _ in range(int(rng.integers(1, 9))):
        i = int(rng.integers(len(out)))
        if op == 6:
            out[i] ^= 1 << int(rng.integers(8))
        else:
            out[i:i + int(rng.integers(1, 16))] = bytes(int(rng.integers(1, 16)))
    return bytes(out)


# ------------------------------------------------------------------------------------------- seeds


def _volume() -> np.ndarray:
    return np.random.default_rng(0).random((5, 6, 7)).astype(np.float32) + 0.5


def _itk(folder: Path, name: str) -> Path:
    sitk.WriteImage(sitk.GetImageFromArray(_volume()), str(folder / name))
    return folder / name


def _gltf(folder: Path) -> Path:
    for name, data in trimesh.creation.icosphere(1).export(file_type="gltf").items():
        (folder / name).write_bytes(data)
    return folder / "model.gltf"


def _gifti(encoding: str) -> Callable[[Path], Path]:
    def write(folder: Path) -> Path:
        from nibabel.gifti import GiftiDataArray, GiftiImage

        m = trimesh.creation.icosphere(1)
        arrays = [GiftiDataArray(m.vertices.astype(np.float32), intent="NIFTI_INTENT_POINTSET", encoding=encoding),
                  GiftiDataArray(m.faces.astype(np.int32), intent="NIFTI_INTENT_TRIANGLE", encoding=encoding)]
        nib.save(GiftiImage(darrays=arrays), folder / "s.gii")
        return folder / "s.gii"
    return write


def _dicom(folder: Path) -> Path:
    from helpers import write_dicom_series

    img = sitk.GetImageFromArray((_volume() * 1000).astype(np.int16))
    img.SetSpacing((0.9, 1.1, 2.0))
    write_dicom_series(img, folder / "series")
    return folder / "series"


def _pcd(folder: Path) -> Path:
    pypcd4 = pytest.importorskip("pypcd4")
    pts = np.random.default_rng(1).normal(size=(200, 3))
    pypcd4.PointCloud.from_points([pts[:, 0], pts[:, 1], pts[:, 2]], ("x", "y", "z"), (np.float32,) * 3).save(
        folder / "c.pcd", encoding=pypcd4.Encoding.BINARY_COMPRESSED)
    return folder / "c.pcd"


def _las(folder: Path) -> Path:
    laspy = pytest.importorskip("laspy")
    pts = np.random.default_rng(2).normal(size=(200, 3)) * 10
    header = laspy.LasHeader(point_format=3, version="1.2")
    header.scales, header.offsets = np.array([0.001] * 3), np.zeros(3)
    las = laspy.LasData(header)
    las.x, las.y, las.z = pts[:, 0], pts[:, 1], pts[:, 2]
    las.write(folder / "c.las")
    return folder / "c.las"


def _e57(folder: Path) -> Path:
    pye57 = pytest.importorskip("pye57")
    pts = np.random.default_rng(3).normal(size=(200, 3))
    e57 = pye57.E57(str(folder / "c.e57"), mode="w")
    e57.write_scan_raw({"cartesianX": pts[:, 0], "cartesianY": pts[:, 1], "cartesianZ": pts[:, 2]})
    e57.close()
    return folder / "c.e57"


GRID = nib.Nifti1Image(np.zeros((5, 6, 7), np.float32), np.diag([2.0, 1.0, 1.5, 1.0]))


def _transform(name: str) -> Callable[[Path], Path]:
    def write(folder: Path) -> Path:
        from invpose.io._transforms import write_transform

        M = np.eye(4)
        M[:3, :3] = trimesh.transformations.rotation_matrix(0.4, [1, 2, 3])[:3, :3]
        M[:3, 3] = [1.0, -2.0, 3.0]
        return write_transform(folder / name, M, reference=GRID, moving=GRID)
    return write


#: format -> (seed writer, number of mutated inputs)
SEEDS: dict[str, tuple[Callable[[Path], Path], int]] = {
    "mhd": (lambda f: _itk(f, "v.mhd"), 60), "nhdr": (lambda f: _itk(f, "v.nhdr"), 60),
    "gltf": (_gltf, 50), "gii-ascii": (_gifti("ASCII"), 30), "gii-base64": (_gifti("B64BIN"), 30),
    "gii-gzip": (_gifti("B64GZ"), 30), "dicom": (_dicom, 40), "pcd": (_pcd, 40), "las": (_las, 40),
    "e57": (_e57, 30), "tfm": (_transform("t.tfm"), 30), "mat": (_transform("t.mat"), 30),
    "lta": (_transform("t.lta"), 30), "afni": (_transform("t.aff12.1D"), 30), "x5": (_transform("t.x5"), 30),
    "h5": (_transform("t.h5"), 30),
}
#: Each format's count times this: 2 = about 1,200 inputs in about 30 s on a busy 2-core machine
#: (INVPOSE_FUZZ_ROUNDS=6 for a longer round, about 3,500).
ROUNDS = int(os.environ.get("INVPOSE_FUZZ_ROUNDS", "2"))
TRANSFORMS = {"tfm", "mat", "lta", "afni", "x5", "h5"}


class Hang(Exception):
    pass


@contextlib.contextmanager
def alarm(seconds: float):
    def ring(*_):
        raise Hang

    old = signal.signal(signal.SIGALRM, ring)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _answer(kind: str, path: Path) -> np.ndarray:
    """What is checked of an accepted input: the transform, or the object's moments up to order 2."""
    if kind in TRANSFORMS:
        from invpose.io._transforms import read_transform

        m = read_transform(path, reference=GRID, moving=GRID)
        assert m.shape == (4, 4) and np.isfinite(m).all() and np.array_equal(m[3], [0, 0, 0, 1]), m
        return m
    obj = io.load(path)
    m = geometric_moments(obj, 2)
    assert np.isfinite(m).all(), m
    return m


def _targets(entry: Path) -> list[Path]:
    """The files a mutation may hit: the header and the files it names (data, buffers, slices)."""
    if entry.is_dir():
        return sorted(entry.iterdir())
    return sorted(q for q in entry.parent.iterdir() if q.is_file())


def _dicom_tag_damage(target: Path, rng: np.random.Generator) -> bool:
    """Half the DICOM mutations edit the geometry tags through pydicom (the bytes of the rest)."""
    pydicom = pytest.importorskip("pydicom")
    if rng.random() < 0.5:
        return False
    with warnings.catch_warnings():  # pydicom warns on the hostile values it is given
        warnings.simplefilter("ignore")
        ds = pydicom.dcmread(target)
        tag = ["ImagePositionPatient", "ImageOrientationPatient", "PixelSpacing", "Rows", "Columns", "BitsAllocated",
               "PixelData"][int(rng.integers(7))]
        hostile = [0.0, -1.0, 1e300, float("nan"), 2.0, 1e-9]
        if tag == "PixelData":
            ds.PixelData = ds.PixelData[:int(rng.integers(len(ds.PixelData)))]
        elif tag in ("Rows", "Columns", "BitsAllocated"):
            ds[tag].value = int(rng.choice([0, 1, 3, 8, 32, 65535]))
        else:
            n = 6 if tag == "ImageOrientationPatient" else 3 if tag == "ImagePositionPatient" else 2
            ds[tag].value = [str(hostile[int(rng.integers(len(hostile)))]) if rng.random() < 0.5 else str(v)
                             for v in list(ds[tag].value)[:n]]
        with contextlib.suppress(Exception):  # pydicom refuses some values itself: then the bytes are damaged
            ds.save_as(target)
            return True
    return False


def test_fuzz_round3(tmp_path, capfd, monkeypatch):
    from invpose.io import _hdf5

    monkeypatch.setattr(_hdf5, "HDF5_SECONDS", 5.0)  # a read that hangs in libhdf5: its child is ended sooner
    tally: Counter[str] = Counter()
    per_format: dict[str, Counter[str]] = {}
    failures: list[str] = []
    started = time.perf_counter()
    for kind, (write, count) in SEEDS.items():
        seed_dir = tmp_path / f"seed-{kind}"
        seed_dir.mkdir()
        try:
            entry = write(seed_dir)
        except pytest.skip.Exception:
            continue
        _answer(kind, entry)  # the seed itself reads
        rng = np.random.default_rng(sum(map(ord, kind)))  # fixed per format: the same inputs each run
        counts = per_format.setdefault(kind, Counter())
        for k in range(count * ROUNDS):
            case = tmp_path / f"{kind}-{k}"
            shutil.copytree(seed_dir, case)
            path = case / entry.relative_to(seed_dir)
            targets = _targets(path)
            target = targets[int(rng.integers(len(targets)))]
            if not (kind == "dicom" and _dicom_tag_damage(target, rng)):
                target.write_bytes(mutate(target.read_bytes(), rng))
            before = len(failures)
            outcome = _classify(kind, path, failures)
            if kind not in TRANSFORMS and k % 6 == 0:
                outcome_cli = _cli_outcome(path, capfd, failures)
                tally[f"cli {outcome_cli}"] += 1
            tally[outcome] += 1
            counts[outcome] += 1
            if len(failures) == before:  # a failing input stays for a look
                shutil.rmtree(case, ignore_errors=True)
    seconds = time.perf_counter() - started
    total = sum(v for key, v in tally.items() if not key.startswith("cli "))
    with capfd.disabled():
        print(f"\nfuzz round 3: {total} inputs in {seconds:.1f} s: " +
              ", ".join(f"{key} {v}" for key, v in sorted(tally.items())))
        for kind, counts in per_format.items():
            print(f"  {kind:<11} " + ", ".join(f"{key} {v}" for key, v in sorted(counts.items())))
    assert not failures, "\n".join(failures[:20])


def _classify(kind: str, path: Path, failures: list[str]) -> str:
    try:
        with alarm(10):
            first = _answer(kind, path)
            again = _answer(kind, path)
    except InputError as exc:
        if "\n" in str(exc):
            failures.append(f"{kind} {path.name}: a multi-line InputError: {exc!r}")
        return "clean exit 2 (HDF5 read ended)" if "did not finish" in str(exc) else "clean exit 2"
    except Hang:
        failures.append(f"{kind} {path}: hang (more than 10 s)")
        return "hang"
    except AssertionError as exc:
        failures.append(f"{kind} {path}: accepted but wrong: {exc}")
        return "exit 0 wrong"
    except Exception as exc:  # noqa: BLE001 - what the fuzz looks for: the CLI's exit 1
        failures.append(f"{kind} {path}: {type(exc).__name__}: {exc}"[:300])
        return "exit 1 (traceback)"
    if not np.array_equal(first, again, equal_nan=True):
        failures.append(f"{kind} {path}: two reads differ (uninitialised memory?)")
        return "exit 0 not repeatable"
    return "exit 0 checked"


def _cli_outcome(path: Path, capfd, failures: list[str]) -> str:
    capfd.readouterr()
    with alarm(20):
        code = main(["moments", str(path), "--order", "1", "--json"])
    out, err = capfd.readouterr()
    if code not in (0, 2, 3):
        failures.append(f"cli {path}: exit {code}: {err.strip()[:200]}")
    elif code == 2 and (err.count("\n") != 1 or out):
        failures.append(f"cli {path}: exit 2 with {err.count(chr(10))} lines on stderr: {err[:300]!r}")
    elif code == 0:
        json.loads(out)
    return f"exit {code}"


def test_the_mutations_damage():
    """The mutator changes what it is given (so that the round above tests damaged files)."""
    rng = np.random.default_rng(0)
    data = gzip.compress(b"NRRD0004\nsizes: 4 4 4\n" * 20)
    assert sum(mutate(data, rng) != data for _ in range(50)) >= 45
