"""Point clouds as scanners give them (invpose.objects3d._clouds): partial views, outliers, symmetric
objects, clean resamplings, and the default finish."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

import invpose
from invpose import datasets
from invpose.cli import main
from invpose.rotations import angle_between, matrix_from_rotvec

N = 6000  # points per side: small enough for a 2-core machine, dense enough for the bunny's ears


@pytest.fixture(scope="module")
def bunny(mesh_dir):
    return trimesh.load(mesh_dir / "bunny.ply", force="mesh")


def _samples(mesh, n, seed):
    return np.asarray(trimesh.sample.sample_surface(mesh, n, seed=seed)[0])


def _motion(deg, axis=(0.3, -0.5, 0.8)):
    u = np.asarray(axis) / np.linalg.norm(axis)
    return matrix_from_rotvec(np.radians(deg) * u)


def _ellipsoid():
    """An ellipsoid (semi-axes 1, 0.75, 0.55): symmetric under the half turns about its axes."""
    e = trimesh.creation.icosphere(subdivisions=4)
    e.vertices = e.vertices * [1.0, 0.75, 0.55]
    return e


@pytest.mark.parametrize("keep", [0.9, 0.75, 0.5])
def test_a_cropped_view_is_recovered_and_its_overlap_reported(bunny, keep):
    """b sees 75% of the bunny (a half-space cut): the moments alone are far off (their principal frame
    is another one), the candidate search finds the pose within 2 deg and reports the overlap."""
    a, b0 = _samples(bunny, N, 1), _samples(bunny, N, 2)
    h = b0 @ np.array([0.6, 0.0, 0.8])
    b0 = b0[h <= np.quantile(h, keep)]
    R, t = _motion(120), np.array([0.2, -0.1, 0.05])
    b = b0 @ R.T + t
    res = invpose.align(a, b)  # the default for point sets: icp
    assert res.refine["method"] == "icp" and not res.degenerate
    assert angle_between(res.rotation, R) < 2.0
    c = a.mean(axis=0)
    assert np.linalg.norm(res.rotation @ c + res.translation - (R @ c + t)) < 0.01 * np.linalg.norm(np.ptp(a, axis=0))
    assert abs(res.refine["overlap"]["a"] - keep) < 0.1 and res.refine["overlap"]["b"] > 0.95
    assert keep >= 0.9 or any("partial view" in w for w in res.warnings)  # at 90% it is borderline
    assert angle_between(invpose.align(a, b, refine="moments").rotation, R) > (2.0 if keep == 0.9 else 5.0)


def test_twenty_percent_outliers(bunny):
    """20% uniform outliers in b's bounding box: weighted out of the start and of the finish."""
    rng = np.random.default_rng(3)
    a, b0 = _samples(bunny, N, 3), _samples(bunny, N, 4)
    lo, hi = b0.min(axis=0), b0.max(axis=0)
    b0 = np.r_[b0, lo + rng.random((N // 5, 3)) * (hi - lo)]
    R = _motion(70, (1.0, 0.2, -0.4))
    res = invpose.align(a, b0 @ R.T, refine="icp")
    assert angle_between(res.rotation, R) < 2.0 and not res.degenerate
    assert res.refine["outliers"]["b"] > 0.05 and res.refine["outliers"]["a"] == 0.0


def test_five_percent_outliers_and_a_decimated_view(bunny):
    """5% outliers in b (weighted out), and b decimated to a tenth of a's points: both within 0.2 deg."""
    rng = np.random.default_rng(4)
    a, b0 = _samples(bunny, N, 7), _samples(bunny, N, 8)
    lo, hi = b0.min(axis=0), b0.max(axis=0)
    R = _motion(95, (0.1, 1.0, 0.3))
    res = invpose.align(a, np.r_[b0, lo + rng.random((N // 20, 3)) * (hi - lo)] @ R.T)
    assert not res.degenerate and angle_between(res.rotation, R) < 0.2 and res.refine["outliers"]["b"] > 0.02
    sparse = invpose.align(a, b0[:: 10] @ R.T)
    assert not sparse.degenerate and angle_between(sparse.rotation, R) < 0.2


def test_clean_resamplings_raise_no_congruence_warning(bunny):
    """Two clean samplings of one surface: no "may not be congruent", no ambiguity, full overlap."""
    a, b = _samples(bunny, N, 5), _samples(bunny, N, 6)
    R = _motion(150)
    res = invpose.align(a, b @ R.T)
    assert not any("congruent" in w for w in res.warnings), res.warnings
    assert not res.degenerate and angle_between(res.rotation, R) < 0.5
    assert min(res.refine["overlap"].values()) > 0.95 and res.refine["ambiguity"] < 0.8
    # the top-level ambiguity is the surface one that decided the outcome, the moment start's kept apart
    assert res.ambiguity == res.refine["ambiguity"] and "moments_ambiguity" in res.refine


def test_a_symmetric_ellipsoid_is_undetermined():
    """An ellipsoid is its own twin under half turns: exit 3 with a reason, never a confident twin."""
    e = _ellipsoid()
    a, b = _samples(e, 4000, 7), _samples(e, 4000, 8)
    res = invpose.align(a, b @ _motion(60).T, refine="icp")
    assert res.degenerate and "fits the surfaces about as well" in res.reason


def test_cli_exits_3_on_the_ellipsoid_with_json(tmp_path, capsys):
    e = _ellipsoid()
    a, b = _samples(e, 3000, 9), _samples(e, 3000, 10) @ _motion(80).T
    fa, fb = tmp_path / "a.xyz", tmp_path / "b.xyz"
    np.savetxt(fa, a)
    np.savetxt(fb, b)
    rc = main(["align", str(fa), str(fb), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 3 and out["degenerate"] is True and out["reason"]
    assert out["refine"]["method"] == "icp" and "overlap" in out["refine"]
    assert out["ambiguity"] == out["refine"]["ambiguity"] > 0.8  # the number that made it exit 3


def test_cli_text_reports_the_surface_check(bunny, tmp_path, capsys):
    """The readable report of an ICP result names the surfaces' numbers (trimmed distance, overlap, the
    surface ambiguity and its threshold) and labels the moment start's as such: a moment ambiguity near
    1 next to exit 0 read as a contradiction."""
    a, b = _samples(bunny, N, 13), _samples(bunny, N, 14) @ _motion(110).T
    fa, fb = tmp_path / "a.xyz", tmp_path / "b.xyz"
    np.savetxt(fa, a)
    np.savetxt(fb, b)
    rc = main(["align", str(fa), str(fb)])
    text = capsys.readouterr().out
    assert rc == 0 and "checked against the surfaces: trimmed distance" in text
    assert "surface ambiguity" in text and "above 0.8 undetermined" in text
    assert "moment start (before the ICP): conditioning" in text and "(residual of this fit" not in text


def test_default_finish_by_kind(rng):
    """auto: icp for point sets without weights; the moments then ICP for two meshes; moments for weighted
    points and volumes."""
    from invpose.density import PointSet
    from invpose.objects3d._clouds import default_finish

    mesh = invpose.io.as_object(datasets.sample_mesh())
    x = rng.random((100, 3))
    assert default_finish(PointSet(x), PointSet(x)) == "icp"
    assert default_finish(PointSet(x), mesh) == "icp"
    assert default_finish(mesh, mesh) == "moments+icp"
    assert default_finish(PointSet(x, np.ones(100)), PointSet(x, np.ones(100))) == "moments"
    assert default_finish(PointSet(x[:99]), PointSet(x[:99])) == "moments"  # too few for local planes
    pts, w = datasets.sample_points(n=500)
    assert invpose.align(pts, pts + 1.0, weights=w).refine["method"] == "moments"


def test_surface_area_of_a_view_against_the_whole(bunny):
    """Cloud.area: two samplings of one surface agree within 5%; a half-space crop to 50% reads half."""
    from invpose.objects3d.icp import Cloud

    a, b = _samples(bunny, N, 1), _samples(bunny, N, 2)
    h = b @ np.array([0.6, 0.0, 0.8])
    half = b[h <= np.median(h)]
    assert abs(Cloud(b).area() / Cloud(a).area() - 1.0) < 0.05
    sub = Cloud(a[: len(half)])  # the same count: the estimate's bias depends on the density
    assert abs(Cloud(half).area() / sub.area() - 0.5) < 0.05


def test_noise_on_both_sides_is_detected_and_smoothed_alike(bunny):
    """Noise of 1% of the diagonal on both clouds: their thickness is far above a clean sampling's, the
    last ICP runs on both smoothed (refine["smoothed"]), and the pose is within 0.5 deg; a clean pair
    is not smoothed."""
    from invpose.objects3d import _cloud_levels
    from invpose.objects3d.icp import Cloud

    rng = np.random.default_rng(3)
    a, b0 = _samples(bunny, 3 * N, 1), _samples(bunny, 3 * N, 2)
    diag = float(np.linalg.norm(np.ptp(a, axis=0)))
    na, nb = a + rng.normal(scale=0.01 * diag, size=a.shape), b0 + rng.normal(scale=0.01 * diag, size=b0.shape)
    assert Cloud(a).thickness() < 0.4 < _cloud_levels.NOISY < 0.6 < Cloud(na).thickness()
    R, t = _motion(100), np.array([0.1, 0.2, -0.1])
    res = invpose.align(na, nb @ R.T + t)
    assert res.refine["smoothed"] and not res.degenerate
    assert angle_between(res.rotation, R) < 0.5
    assert not invpose.align(a, b0 @ R.T + t).refine["smoothed"]


def test_rotoreflections_are_searched_where_allowed(bunny):
    """allow_reflection=True: a mirrored scan of the bunny seeing 75% of it is recovered as the
    rotoreflection (the mirrored cuts' candidates), the unmirrored one stays a rotation, and a
    bilaterally symmetric object (the ellipsoid) exits 3 naming the mirror or a twin."""
    M = np.diag([1.0, 1.0, -1.0])
    a, b0 = _samples(bunny, N, 1), _samples(bunny, N, 2)
    h = b0 @ np.array([0.6, 0.0, 0.8])
    b0 = b0[h <= np.quantile(h, 0.75)]
    R, t = _motion(120), np.array([0.2, -0.1, 0.05])
    b = b0 @ R.T + t
    mirrored = invpose.align(a @ M, b, allow_reflection=True)
    assert not mirrored.degenerate and mirrored.reflection
    assert np.linalg.norm(mirrored.rotation - R @ M) < np.radians(2.0)
    proper = invpose.align(a, b, allow_reflection=True)
    assert not proper.degenerate and not proper.reflection and angle_between(proper.rotation, R) < 2.0
    e = _samples(_ellipsoid(), N, 3)
    sym = invpose.align(e, _samples(_ellipsoid(), N, 4) @ R.T, allow_reflection=True)
    assert sym.degenerate and "symmetric" in sym.reason


def test_an_init_pose_is_searched(bunny, monkeypatch):
    """init= is one more ICP candidate (the screening never drops it): with the other candidates made wrong
    (two 180 deg twins of the truth) the result is wrong or undetermined, and an init 10 deg off solves it."""
    from invpose.objects3d import _clouds

    a, b0 = _samples(bunny, N, 1), _samples(bunny, N, 2)
    h = b0 @ np.array([0.0, 0.6, -0.8])
    b0 = b0[h <= np.quantile(h, 0.75)]
    R, t = _motion(150), np.array([0.1, 0.0, -0.2])
    b = b0 @ R.T + t
    twins = [(R @ _motion(180, axis=u), t) for u in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0))]
    monkeypatch.setattr(_clouds, "_candidates", lambda *args: list(twins))
    monkeypatch.setattr(_clouds, "_cut_candidates", lambda *args: ([], []))
    monkeypatch.setattr(_clouds, "SCREENED", 1)
    blind = invpose.align(a, b)
    assert blind.degenerate or angle_between(blind.rotation, R) > 10.0
    seeded = invpose.align(a, b, init=(_motion(10, axis=(1.0, 0.0, 0.0)) @ R, t))
    assert not seeded.degenerate and angle_between(seeded.rotation, R) < 0.5


def test_two_views_of_their_own_parts_are_warned_about(bunny):
    """a sees the bunny's upper 70%, b its lower 70%: neither lies wholly on the other, which a warning
    says (or the pose is undetermined); a view inside the whole raises no such warning."""
    a0, b0 = _samples(bunny, N, 11), _samples(bunny, N, 12)
    u = np.array([0.0, 0.6, -0.8])
    a = a0[a0 @ u >= np.quantile(a0 @ u, 0.3)]
    b = b0[b0 @ u <= np.quantile(b0 @ u, 0.7)]
    R = _motion(60)
    res = invpose.align(a, b @ R.T)
    assert res.degenerate or any("neither cloud lies wholly" in w for w in res.warnings), res.warnings
    inside = invpose.align(a0, b @ R.T)
    assert not any("neither cloud" in w for w in inside.warnings)


def test_an_alternative_that_explains_more_points_is_taken(bunny):
    """_ambiguity: with a wrong pose first and the truth as the alternative the ratio is above SWAP (the
    finish then takes the alternative); with the truth first it is far below AMBIGUOUS."""
    from invpose.objects3d import _clouds
    from invpose.objects3d.icp import Cloud

    a, b0 = _samples(bunny, 3000, 15), _samples(bunny, 3000, 16)
    R, t = _motion(70), np.array([0.05, 0.0, 0.1])
    ma, mb = Cloud(a), Cloud(b0 @ R.T + t)
    wrong = (R @ _motion(25, axis=(0.0, 0.0, 1.0)), t)
    entries = [(0.0, _clouds._distances(*p, ma, mb, False), False, *p) for p in (wrong, (R, t))]
    diag = float(np.linalg.norm(np.ptp(a, axis=0)))
    amb_wrong, _, _, alt = _clouds._ambiguity(entries, ma, mb, diag)
    assert amb_wrong > _clouds.SWAP and alt == 1
    amb_right, _, _, _ = _clouds._ambiguity(entries[::-1], ma, mb, diag)
    assert amb_right < 0.5 < _clouds.AMBIGUOUS


def test_a_noisy_scan_against_a_clean_surface_is_smoothed_alone(bunny, monkeypatch):
    """A scan with 1% noise against clean samples of the model: the scan alone is smoothed, before the
    search (refine["smoothed"] == ["b"]), which brings the pose closer than the raw GICP (the benchmark's
    such pairs: median 0.33 -> 0.18 deg); with ALONE_MIN out of reach it is left raw."""
    from invpose.objects3d import _cloud_levels

    rng = np.random.default_rng(5)
    a, b = _samples(bunny, 3 * N, 3), _samples(bunny, 3 * N, 4)
    diag = float(np.linalg.norm(np.ptp(a, axis=0)))
    b = b + rng.normal(scale=0.01 * diag, size=b.shape)
    R, t = _motion(70), np.array([0.05, -0.1, 0.2])
    res = invpose.align(a, b @ R.T + t)
    assert res.refine["smoothed"] == ["b"] and not res.degenerate
    monkeypatch.setattr(_cloud_levels, "ALONE_MIN", 10**9)
    raw = invpose.align(a, b @ R.T + t)
    assert raw.refine["smoothed"] == []
    err, err_raw = angle_between(res.rotation, R), angle_between(raw.rotation, R)
    assert err < 0.2 and err < 0.6 * err_raw, (err, err_raw)


def test_two_different_objects_do_not_match(bunny):
    """The bunny against an ellipsoid, both scaled to a unit diagonal: at the best pose the closest half of
    the points lie several sampling distances apart (a right pose: about 1), so the answer is degenerate
    and says the surfaces do not match; the bunny against another sampling of itself reads about 1."""
    def unit(x):
        return (x - x.mean(0)) / np.linalg.norm(np.ptp(x, axis=0))

    a, other, e = unit(_samples(bunny, N, 21)), unit(_samples(bunny, N, 23)), unit(_samples(_ellipsoid(), N, 22))
    res = invpose.align(a, e @ _motion(40).T)
    assert res.degenerate and "do not match" in res.reason and res.refine["spacings"] > 2.0
    same = invpose.align(a, other @ _motion(40).T)
    assert not same.degenerate and 0.5 < same.refine["spacings"] < 1.5


@pytest.mark.parametrize("keep", [0.9, 0.75])
def test_a_part_of_a_mesh_against_the_whole_mesh(bunny, keep):
    """Two meshes that are no copies (b the faces of the bunny on one side of a plane): the moments alone
    are 26-30 deg off (exit 0 before the ICP finish took over for such pairs); the default finishes by ICP
    on the surfaces. An exact copy keeps the exact moments."""
    u = np.array([0.3, 0.5, -0.8]) / np.linalg.norm([0.3, 0.5, -0.8])
    h = bunny.triangles_center @ u
    part = bunny.submesh([np.nonzero(h <= np.quantile(h, keep))[0]], append=True)
    R = _motion(75)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [0.1, 0.2, 0.3]
    part.apply_transform(T)
    moments = invpose.align(bunny, part, refine="moments")
    res = invpose.align(bunny, part)
    assert angle_between(moments.rotation, R) > 10.0
    assert res.refine["method"] == "icp" and not res.degenerate and angle_between(res.rotation, R) < 0.05
    copy = bunny.copy()
    copy.apply_transform(T)
    exact = invpose.align(bunny, copy)
    assert exact.refine["method"] != "icp" and angle_between(exact.rotation, R) < 1e-8
