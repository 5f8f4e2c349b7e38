"""``listing fit`` on files as eye trackers export them: every input format, fixations, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.cli import main
from invpose.errors import InputError
from invpose.eye import gaze_direction, listing_plane, quaternion_to_gimbal, simulate_listing
from invpose.rotations import quaternion_from_axis_angle as qaxis_angle, quaternion_product as qmul
from invpose.eye.fixations import average_fixations
from invpose.eye.formats import read_orientation_table, to_quaternions
from invpose.eye.simulate import simulate_recording

#: A head rotation applied to the whole data set (the "rotated copy").
HEAD = Rotation.from_rotvec([0.05, -0.12, 0.2])
HEAD_Q = HEAD.as_quat(scalar_first=True)


@pytest.fixture(scope="module")
def rotated() -> tuple[np.ndarray, np.ndarray]:
    """A known Listing data set turned by HEAD (orientations, true primary position after turning)."""
    sim = simulate_listing(300, [0.96, 0.22, -0.17], 25.0, 0.5, outlier_fraction=0.05, seed=21)
    q = qmul(np.broadcast_to(HEAD_Q, sim.quaternions.shape), sim.quaternions)
    return np.where(q[:, :1] < 0, -q, q), HEAD.apply(sim.primary_position)


def _save(path: Path, cols: np.ndarray, header: str | None) -> Path:
    np.savetxt(path, cols, delimiter=",", header=header or "", comments="", fmt="%.17g")
    return path


def _files(tmp: Path, q: np.ndarray) -> dict[str, tuple[Path, list[str]]]:
    """The same orientations in every accepted layout: name -> (file, extra CLI flags)."""
    n = len(q)
    t = 0.01 * np.arange(n)
    rv = Rotation.from_quat(q, scalar_first=True).as_rotvec()
    fick = quaternion_to_gimbal(q, "fick", degrees=True)
    helm = quaternion_to_gimbal(q, "helmholtz", degrees=True)
    xyzw = q[:, [1, 2, 3, 0]]
    return {
        "wxyz": (_save(tmp / "a.csv", q, "w,x,y,z"), []),
        "q-named, shuffled, time": (_save(tmp / "b.csv", np.c_[t, q[:, [2, 0, 3, 1]]], "time,qy,qw,qz,qx"), []),
        "xyzw named": (_save(tmp / "c.csv", xyzw, "x,y,z,w"), ["--scalar-last"]),
        "q0..q3 scalar last": (_save(tmp / "d.csv", xyzw, "q0,q1,q2,q3"), ["--scalar-last"]),
        "q0..q3 scalar first": (_save(tmp / "e.csv", q, "q0,q1,q2,q3"), []),
        "no header": (_save(tmp / "f.csv", q, None), []),
        "rotvec": (_save(tmp / "g.csv", np.c_[rv, t], "rx,ry,rz,time"), []),
        "rotvec degrees": (_save(tmp / "h.csv", np.degrees(rv), "rx,ry,rz"), ["--degrees"]),
        "fick": (_save(tmp / "i.csv", fick, "horizontal,vertical,torsion"), ["--format", "fick"]),
        "helmholtz": (_save(tmp / "j.csv", helm[:, [2, 0, 1]], "torsion,horizontal,vertical"),
                      ["--format", "helmholtz"]),
    }


def _fit(capsys, *args: str) -> tuple[int, dict]:
    code = main(["listing", "fit", *args, "--json"])
    cap = capsys.readouterr()
    return code, (json.loads(cap.out) if cap.out else {"stderr": cap.err})


def test_every_format_gives_the_same_plane(tmp_path, capsys, rotated):
    q, p_true = rotated
    ref = listing_plane(q)
    assert np.degrees(np.arccos(min(ref.primary_position @ p_true, 1.0))) < 0.5  # the rotated copy's plane
    for name, (path, flags) in _files(tmp_path, q).items():
        code, out = _fit(capsys, str(path), *flags)
        assert code == 0, (name, out)
        assert np.allclose(out["primary_position"], ref.primary_position, atol=1e-9), name
        assert np.allclose(out["plane_normal"], ref.normal, atol=1e-9), name
        assert out["thickness_deg"] == pytest.approx(ref.thickness, rel=1e-8), name
        assert out["n_inliers"] == ref.n_inliers and out["n_orientations"] == 300, name


def test_the_fit_turns_with_the_head(rotated):
    """Fitting the rotated copy equals rotating the fit of the original (equivariance, exact)."""
    q, _ = rotated
    back = qmul(np.broadcast_to(HEAD.inv().as_quat(scalar_first=True), q.shape), q)
    a, b = listing_plane(back), listing_plane(q)
    assert np.allclose(HEAD.apply(a.primary_position), b.primary_position, atol=1e-9)
    assert a.thickness == pytest.approx(b.thickness, rel=1e-9)


@pytest.mark.parametrize("system", ["fick", "helmholtz"])
def test_gimbal_files_look_where_they_say(tmp_path, system):
    """Head frame x forward, y left, z up: horizontal + looks left, vertical + looks down, and the
    torsion column turns the eye about its own line of sight."""
    ang = np.array([[20.0, 0, 0], [0, 15.0, 0], [30.0, -10.0, 0], [30.0, -10.0, 7.0], [-25.0, 12.0, -4.0]])
    table = read_orientation_table(_save(tmp_path / "g.csv", ang, "horizontal,vertical,torsion"), system)
    g = gaze_direction(table.quaternions)
    h, v = np.radians(ang[:, 0]), np.radians(ang[:, 1])
    if system == "fick":  # longitude h, then latitude -v
        want = np.c_[np.cos(h) * np.cos(v), np.sin(h) * np.cos(v), -np.sin(v)]
    else:  # latitude h (asin of the left component), then about the interaural axis
        want = np.c_[np.cos(v) * np.cos(h), np.sin(h), -np.sin(v) * np.cos(h)]
    assert np.allclose(g, want, atol=1e-12)
    assert g[0, 1] > 0.3 and abs(g[0, 2]) < 1e-12  # horizontal 20: left
    assert g[1, 2] < -0.2 and abs(g[1, 1]) < 1e-12  # vertical 15: down
    torsion = qmul(qaxis_angle(g[2], np.radians(7.0)), table.quaternions[2])  # R_g(7 deg) after (30, -10, 0)
    assert abs(abs(torsion @ table.quaternions[3]) - 1) < 1e-12
    seq = "ZYX" if system == "fick" else "YZX"
    order = [0, 1, 2] if system == "fick" else [1, 0, 2]
    direct = Rotation.from_euler(seq, ang[:, order], degrees=True).as_quat(scalar_first=True, canonical=True)
    assert np.allclose(table.quaternions, direct, atol=1e-12)


def test_horizontal_vertical_torsion_needs_the_system(tmp_path, capsys):
    f = _save(tmp_path / "a.csv", np.zeros((10, 3)), "horizontal,vertical,torsion")
    code, out = _fit(capsys, str(f))
    assert code == 2 and "fick or helmholtz" in out["stderr"].lower()


def _recording(tmp: Path, blink: bool = True) -> tuple[Path, object]:
    rec = simulate_recording(50, [0.97, -0.15, 0.18], 25.0, 0.5, seed=8, sample_noise_deg=0.05)
    q = rec.quaternions.copy()
    if blink:  # a blink in the middle of a fixation: empty cells in the export
        mid = np.flatnonzero(rec.fixation == 20)
        q[mid[len(mid) // 2 : len(mid) // 2 + 5]] = np.nan
    f = tmp / "rec.csv"
    np.savetxt(f, np.c_[rec.time, q], delimiter=",", header="time,w,x,y,z", comments="", fmt="%.17g")
    f.write_text(f.read_text().replace("nan", ""))
    return f, rec


def test_fixations_average_a_recording(tmp_path, capsys):
    f, rec = _recording(tmp_path)
    truth = listing_plane(rec.fixations.quaternions)
    code, out = _fit(capsys, str(f), "--fixations")
    assert code == 0, out
    assert 50 <= out["n_fixations"] <= 52  # the blink may split one fixation in two
    assert out["n_samples"] == len(rec.time) and out["samples_in_fixations"] > 0.85 * np.sum(rec.fixation >= 0)
    p = np.array(out["primary_position"])
    assert np.degrees(np.arccos(min(p @ truth.primary_position, 1.0))) < 0.05
    assert out["thickness_deg"] == pytest.approx(truth.thickness, rel=0.05)
    code, out = _fit(capsys, str(f))  # without --fixations the empty cells are bad input
    assert code == 2 and "line" in out["stderr"]


def test_fixation_rule():
    rec = simulate_recording(12, [1, 0, 0], 20.0, 0.5, seed=2, sample_noise_deg=0.02)
    fix = average_fixations(rec.quaternions, rec.time)
    assert len(fix.quaternions) == 12
    for k, qk in enumerate(fix.quaternions):  # each mean is its fixation's orientation to the noise / sqrt(n)
        assert np.degrees(2 * np.arccos(min(abs(qk @ rec.fixations.quaternions[k]), 1.0))) < 0.02
    assert np.all(fix.end - fix.start >= 0.1) and np.all(fix.start[1:] > fix.end[:-1])
    none = average_fixations(rec.quaternions, rec.time, min_duration=10.0)
    assert none.quaternions.shape == (0, 4) and none.n_used == 0
    with pytest.raises(InputError):
        average_fixations(rec.quaternions, rec.time[::-1])


def test_conversions_use_scipy_scalar_first():
    rv = np.array([[0.1, -0.2, 0.3]])
    assert np.allclose(to_quaternions(rv, "rotvec"), Rotation.from_rotvec(rv).as_quat(scalar_first=True))
    assert np.allclose(to_quaternions(np.degrees(rv), "rotvec", degrees=True), to_quaternions(rv, "rotvec"))
    q = Rotation.from_rotvec(rv).as_quat(scalar_first=True)
    assert np.allclose(to_quaternions(q[:, [1, 2, 3, 0]], "quaternion", scalar_last=True), q)


@pytest.mark.parametrize(
    "content,flags,needle",
    [
        ("w,x,y\n1,0,0\n", [], "header must name"),
        ("rx,ry\n0,0\n", ["--format", "rotvec"], "missing rz"),
        ("w,x,y,z\n1,0,0,0\nnan,0,0,1\n", [], "line 3"),
        ("w,x,y,z\n1,0,0,0\n2,0,0,0\n", [], "not a unit quaternion"),
        ("w,x,y,z\n1,0,0,0\n0.5,0.5,0.5,0.1\n", [], "not a unit quaternion"),
        ("x,y,z,w\n0,0,0,1\n", [], ""),  # consistent: fine (exit 0 path is checked below)
        ("w,x,y,z\n1,0,0,0\n", ["--scalar-last"], "comes before"),
        ("w,x,y,z\n1,0,0,0\n", ["--degrees"], "--degrees"),
        ("rx,ry,rz\n0,0,0\n", ["--scalar-last"], "--scalar-last"),
        ("w,x,y,z,rx,ry,rz\n1,0,0,0,0,0,0\n", [], "several"),
        ("1,0,0\n", [], "no header"),
        ("w,x,y,z\n1,0,0,0\n", ["--fixations"], "time column"),
        ("time,w,x,y,z\n0,1,0,0,0\n0,1,0,0,0\n", ["--fixations"], "increase"),
        ("time,w,x,y,z\nnan,1,0,0,0\n1,1,0,0,0\n", ["--fixations"], "time"),
    ],
)
def test_bad_input_exit_2_one_line(tmp_path, capsys, content, flags, needle):
    f = tmp_path / "bad.csv"
    f.write_text(content)
    code = main(["listing", "fit", str(f), "--json", *flags])
    cap = capsys.readouterr()
    if not needle:
        assert code == 3  # one orientation: degenerate, not bad input
        return
    assert code == 2 and cap.out == ""
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and needle.lower() in lines[0].lower(), lines
