"""Point-cloud formats and objects (``invpose.io._points``, ``_memory``): .pcd, .las/.laz and .e57 written by
their own libraries and read back to the precision each format stores; a rotated copy written to a file
is recovered by ``align``; damaged files are exit 2 with one line; Open3D objects (real where open3d
imports, else a stand-in with the same module, class names and attributes) and trimesh scenes."""

from __future__ import annotations

import struct
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

import invpose
from invpose import io
from invpose.cli import main
from invpose.datasets import sample_mesh, sample_points
from invpose.density import Mesh, PointSet
from invpose.errors import InputError
from invpose.rotations import random_rotoreflection

pypcd4 = pytest.importorskip("pypcd4")
laspy = pytest.importorskip("laspy")
pye57 = pytest.importorskip("pye57")

try:  # open3d (open3d-cpu) is in no extra; where it imports, the real objects are tested too
    import open3d as o3d
except Exception:  # noqa: BLE001 - not installed, or its shared libraries (libusb) missing
    o3d = None

CLOUD = sample_points(n=1500, seed=2)[0] * 10.0  # an asymmetric cloud, about 50 units across
EPS32 = np.finfo(np.float32).eps


def _angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    """The angle (rad) of Ra^T Rb, from the sine (accurate for small angles, unlike the arccos of the trace)."""
    W = Ra.T @ Rb - Rb.T @ Ra  # 2 sin(theta) [n]_x
    return float(np.arcsin(min(1.0, np.linalg.norm([W[2, 1], W[0, 2], W[1, 0]]) / 2)))


def _moved(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    R = random_rotoreflection(rng, reflection=False)
    t = rng.uniform(-20, 20, size=3)
    return R, t, CLOUD @ R.T + t


# ------------------------------------------------------------------------------------------------ PCD


def _write_pcd(path: Path, pts: np.ndarray, encoding: str, dtype=np.float64, extra: bool = True) -> None:
    """``pts`` as a .pcd by pypcd4; a constant intensity field makes binary_compressed data compressible."""
    columns = [pts[:, 0], pts[:, 1], pts[:, 2]]
    fields, types = ["x", "y", "z"], [dtype] * 3
    if extra:
        columns.append(np.zeros(len(pts), np.float32))
        fields.append("intensity")
        types.append(np.float32)
    pypcd4.PointCloud.from_points(columns, tuple(fields), tuple(types)).save(path, encoding=pypcd4.Encoding(encoding))


@pytest.mark.parametrize("encoding", ["ascii", "binary", "binary_compressed"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_pcd_reads_what_pypcd4_wrote(encoding, dtype, tmp_path):
    path = tmp_path / "c.pcd"
    _write_pcd(path, CLOUD, encoding, dtype)
    assert f"DATA {encoding}\n".encode() in path.read_bytes()[:400]  # pypcd4 did not fall back to another encoding
    cloud = io.load(path)
    assert isinstance(cloud, PointSet) and cloud.weights is None and cloud.points.shape == CLOUD.shape
    stored = CLOUD.astype(dtype).astype(float)
    if encoding == "ascii":  # pypcd4 writes "%.10f": within 5e-11 (plus the float's own rounding)
        atol = 0.5e-10 + np.spacing(np.abs(stored).max(), dtype=dtype)
        np.testing.assert_allclose(cloud.points, stored, rtol=0, atol=atol)
    else:  # binary data are the stored bytes
        np.testing.assert_array_equal(cloud.points, stored)


def test_pcd_integer_fields_and_organized_width_height(tmp_path):
    pts = np.arange(24, dtype=np.int16).reshape(8, 3)
    meta = pypcd4.PointCloud.from_points([pts[:, 0], pts[:, 1], pts[:, 2]], ("x", "y", "z"), (np.int16,) * 3)
    path = tmp_path / "grid.pcd"
    meta.save(path, encoding=pypcd4.Encoding.BINARY)
    text = path.read_bytes().replace(b"WIDTH 8\nHEIGHT 1", b"WIDTH 4\nHEIGHT 2")  # an organized 4 x 2 cloud
    path.write_bytes(text)
    np.testing.assert_array_equal(io.load(path).points, pts)


def test_pcd_without_xyz_or_with_nan_is_refused(tmp_path):
    normals = tmp_path / "normals.pcd"
    pypcd4.PointCloud.from_points([CLOUD[:, 0], CLOUD[:, 1]], ("normal_x", "x"), (np.float32,) * 2).save(normals)
    with pytest.raises(InputError, match=r"normals\.pcd: the PCD has no y, z field \(fields: normal_x x\)"):
        io.load(normals)
    holes = CLOUD.copy()
    holes[[3, 9], 1] = np.nan  # an organized cloud's missing returns
    path = tmp_path / "holes.pcd"
    _write_pcd(path, holes, "binary")
    with pytest.raises(InputError, match="2 of 1500 points have NaN or infinite coordinates"):
        io.load(path)


# ------------------------------------------------------------------------------------------------ LAS

SCALES = np.array([0.001, 0.002, 0.0005])
OFFSETS = np.array([451234.5, 5212345.25, 120.0])  # UTM-like: coordinates far from the origin


def _write_las(path: Path, pts: np.ndarray, scales=SCALES, offsets=OFFSETS, fmt: int = 3, withheld=None) -> None:
    header = laspy.LasHeader(point_format=fmt, version="1.4" if fmt >= 6 else "1.2")
    header.scales, header.offsets = np.asarray(scales, float), np.asarray(offsets, float)
    las = laspy.LasData(header)
    las.x, las.y, las.z = pts[:, 0], pts[:, 1], pts[:, 2]
    if withheld is not None:
        las.withheld[:] = withheld
    las.write(path)


@pytest.mark.parametrize("suffix", [".las", ".laz"])
@pytest.mark.parametrize("fmt", [3, 6])
def test_las_applies_scale_and_offset(suffix, fmt, tmp_path):
    pts = CLOUD + OFFSETS + 1.0
    path = tmp_path / f"c{suffix}"
    _write_las(path, pts, fmt=fmt)
    cloud = io.load(path)
    assert isinstance(cloud, PointSet) and cloud.weights is None and len(cloud.points) == len(pts)
    err = np.abs(cloud.points - pts)
    ulp = np.spacing(np.abs(pts)).max(axis=0)  # float64 at 5e6
    assert (err <= SCALES / 2 + 4 * ulp).all(), err.max(axis=0)  # LAS stores round((x - offset) / scale)
    assert (err.max(axis=0) > SCALES / 10).all()  # and the data really were quantized at those scales


def test_las_withheld_points_are_left_out(tmp_path):
    withheld = np.zeros(len(CLOUD), bool)
    withheld[::7] = True
    path = tmp_path / "w.las"
    _write_las(path, CLOUD, scales=[1e-6] * 3, offsets=[0, 0, 0], withheld=withheld)
    np.testing.assert_allclose(io.load(path).points, CLOUD[~withheld], rtol=0, atol=0.5e-6 + 1e-12)


# ------------------------------------------------------------------------------------------------ E57


def test_e57_reads_every_scan_with_its_pose(tmp_path):
    R = random_rotoreflection(np.random.default_rng(5), reflection=False)
    q = invpose.rotations.quaternion_from_matrix(R)  # scalar-first (w, x, y, z), as E57 stores it
    t = np.array([10.0, -4.0, 2.5])
    first, second = CLOUD[:1000], CLOUD[1000:]
    invalid = np.zeros(len(second), np.int32)
    invalid[[0, 5]] = 2  # "invalid": no return for these two
    path = tmp_path / "scans.e57"
    e57 = pye57.E57(str(path), mode="w")
    e57.write_scan_raw({"cartesianX": first[:, 0], "cartesianY": first[:, 1], "cartesianZ": first[:, 2]})
    e57.write_scan_raw({"cartesianX": second[:, 0], "cartesianY": second[:, 1], "cartesianZ": second[:, 2],
                        "cartesianInvalidState": invalid}, rotation=q, translation=t)
    e57.close()
    cloud = io.load(path)
    stored = CLOUD.astype(np.float32).astype(float)  # pye57 writes single-precision coordinates
    expected = np.concatenate([stored[:1000], stored[1000:][invalid == 0] @ R.T + t])
    assert isinstance(cloud, PointSet) and cloud.points.shape == expected.shape
    np.testing.assert_allclose(cloud.points, expected, rtol=0, atol=1e-12 * 100)


# --------------------------------------------------------------------------- align recovers the motion


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_align_recovers_a_rotated_copy_written_to_pcd(seed, tmp_path):
    R, t, moved = _moved(seed)
    _write_pcd(tmp_path / "a.pcd", CLOUD, "binary_compressed")
    _write_pcd(tmp_path / "b.pcd", moved, "binary")
    al = invpose.align(tmp_path / "a.pcd", tmp_path / "b.pcd")
    assert not al.degenerate
    assert _angle(al.rotation, R) < 1e-10 and np.abs(al.translation - t).max() < 1e-9  # float64: exact copies


@pytest.mark.parametrize("seed", [3, 4])
def test_align_recovers_a_rotated_copy_written_to_las(seed, tmp_path):
    R, t, moved = _moved(seed)
    scale = 1e-7  # each coordinate within 5e-8 of the truth: the data's own precision
    _write_las(tmp_path / "a.las", CLOUD, scales=[scale] * 3, offsets=[0, 0, 0])
    _write_las(tmp_path / "b.laz", moved, scales=[scale] * 3, offsets=[0, 0, 0])
    al = invpose.align(tmp_path / "a.las", tmp_path / "b.laz")
    extent = np.ptp(CLOUD, axis=0).max()
    assert not al.degenerate
    assert _angle(al.rotation, R) < 10 * scale / extent and np.abs(al.translation - t).max() < 10 * scale


# ----------------------------------------------------------------------- damaged files: exit 2, one line


def _damage(kind: str, tmp_path: Path) -> Path:
    """A damaged file of the given kind (written whole by its library, then broken)."""
    if kind.startswith("pcd"):
        path = tmp_path / f"{kind}.pcd"
        _write_pcd(path, CLOUD, {"pcd-truncated": "binary", "pcd-compressed-truncated": "binary_compressed"}.get(
            kind, "ascii" if "ascii" in kind else "binary"))
        data = path.read_bytes()
        if kind.endswith("truncated"):
            path.write_bytes(data[:-101])
        else:  # the header claims more points than the file holds
            path.write_bytes(data.replace(b"WIDTH 1500", b"WIDTH 1600").replace(b"POINTS 1500", b"POINTS 1600"))
        return path
    if kind.startswith("las") or kind.startswith("laz"):
        suffix = ".laz" if kind.startswith("laz") else ".las"
        path = tmp_path / f"{kind}{suffix}"
        _write_las(path, CLOUD, offsets=[0, 0, 0])
        data = bytearray(path.read_bytes())
        if kind.endswith("truncated"):
            data = data[:-1000]
        else:  # LAS 1.2 header: the legacy point count (uint32) at byte 107
            count = {"las-count": len(CLOUD) + 3, "laz-count": len(CLOUD) + 3, "laz-huge": 1 << 31}[kind]
            data[107:111] = struct.pack("<I", count)
        path.write_bytes(bytes(data))
        return path
    path = tmp_path / f"{kind}.e57"
    e57 = pye57.E57(str(path), mode="w")
    e57.write_scan_raw({"cartesianX": CLOUD[:, 0], "cartesianY": CLOUD[:, 1], "cartesianZ": CLOUD[:, 2]})
    e57.close()
    data = bytearray(path.read_bytes())
    if kind.endswith("truncated"):
        data = data[: len(data) // 2]
    else:  # one flipped byte in the point data: each 1 KiB page of an E57 file has a checksum
        data[5000] ^= 0xFF
    path.write_bytes(bytes(data))
    return path


RECORD = 3 * 8 + 4  # bytes per point of _write_pcd: x, y, z float64 and the float32 intensity
DAMAGED = {
    "pcd-truncated": f"declares {1500 * RECORD} bytes of data, the file holds {1500 * RECORD - 101}",
    "pcd-compressed-truncated": "truncated or damaged",
    "pcd-more-points": f"declares {1600 * RECORD} bytes of data, the file holds {1500 * RECORD}",
    "pcd-ascii-more-points": "declares 1600 points, the file holds 1500",
    "las-truncated": "truncated or damaged",
    "las-count": "truncated or damaged",
    "laz-truncated": "cannot read as LAZ",
    "laz-count": "cannot read as LAZ",
    "laz-huge": "declares 2147483648 points: 6442450944 coordinates are more than the --max-voxels limit",
    "e57-truncated": "cannot read as E57 (size in file header not same as actual",
    "e57-corrupted": "cannot read as E57 (checksum mismatch",
}


@pytest.mark.parametrize("kind", list(DAMAGED))
def test_damaged_files_exit_2_with_one_line(kind, tmp_path, capfd):
    path = _damage(kind, tmp_path)
    code = main(["invariants", str(path)])
    out, err = capfd.readouterr()  # file descriptors: libE57's own report must not reach stdout either
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith(f"invpose invariants: {path}: "), err
    assert DAMAGED[kind] in err, err
    with pytest.raises(InputError):
        io.load(path)


@pytest.mark.parametrize(("module", "suffix"), [("pypcd4", ".pcd"), ("laspy", ".las"), ("pye57", ".e57")])
def test_missing_reader_names_the_points_extra(module, suffix, tmp_path, monkeypatch):
    path = tmp_path / f"c{suffix}"
    path.write_bytes(b"not read")
    monkeypatch.setitem(sys.modules, module, None)  # "import module" raises ImportError
    with pytest.raises(InputError) as exc:  # a MissingExtraError, prefixed with the path by load
        io.load(path)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(f"{path}: ") and msg.endswith(f"needs {module}: pip install "
                                                                           "'invpose[points]'")


# ------------------------------------------------------------------------------------- objects in memory


def _stand_in(name: str):
    """Plays an Open3D legacy geometry: its module and class name; the caller sets the attributes invpose reads."""
    return type(name, (), {"__module__": "open3d.pybind.geometry"})()


def _open3d_cloud(kind: str, pts: np.ndarray):
    if kind == "open3d":
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
        cloud.estimate_normals()
        return cloud
    cloud = _stand_in("PointCloud")
    cloud.points, cloud.normals = pts.copy(), np.tile([0.0, 0.0, 1.0], (len(pts), 1))
    return cloud


def _open3d_mesh(kind: str, mesh: trimesh.Trimesh):
    if kind == "open3d":
        return o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(mesh.vertices),
                                         o3d.utility.Vector3iVector(mesh.faces))
    out = _stand_in("TriangleMesh")
    out.vertices, out.triangles = np.asarray(mesh.vertices).copy(), np.asarray(mesh.faces, np.int32).copy()
    return out


OPEN3D = ["stand-in"] + (["open3d"] if o3d is not None else [])


@pytest.mark.parametrize("kind", OPEN3D)
def test_open3d_point_cloud_is_a_point_set(kind):
    cloud = io.as_object(_open3d_cloud(kind, CLOUD))
    assert isinstance(cloud, PointSet) and cloud.weights is None
    np.testing.assert_array_equal(cloud.points, CLOUD)  # normals are not used
    weighted = io.as_object(_open3d_cloud(kind, CLOUD), weights=np.full(len(CLOUD), 2.0))
    np.testing.assert_array_equal(weighted.weights, 2.0)
    R, t, moved = _moved(7)
    al = invpose.align(_open3d_cloud(kind, CLOUD), _open3d_cloud(kind, moved))
    assert _angle(al.rotation, R) < 1e-10
    if kind == "stand-in" and o3d is None:
        assert "open3d" not in sys.modules  # recognized without importing it


@pytest.mark.parametrize("kind", OPEN3D)
def test_open3d_triangle_mesh_stays_a_mesh(kind):
    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    mesh = io.as_object(_open3d_mesh(kind, box))
    assert isinstance(mesh, Mesh) and mesh.mode == "solid" and len(mesh.faces) == 12  # not its 8 vertices
    np.testing.assert_allclose(invpose.geometric_moments(mesh, 2), invpose.geometric_moments(box, 2), atol=1e-12)
    assert isinstance(io.as_object(_open3d_mesh(kind, box), mode="points"), PointSet)  # only when asked
    src = sample_mesh("asymmetric")
    R, t, _ = _moved(8)
    moved = src.copy().apply_transform(np.block([[R, t[:, None]], [np.zeros((1, 3)), np.ones((1, 1))]]))
    al = invpose.align(_open3d_mesh(kind, src), _open3d_mesh(kind, moved))
    assert isinstance(io.as_object(_open3d_mesh(kind, src)), Mesh) and _angle(al.rotation, R) < 1e-8


def test_open3d_stand_in_mesh_checks_its_arrays():
    box = trimesh.creation.box()
    bad = _open3d_mesh("stand-in", box)
    bad.vertices[2, 1] = np.inf
    with pytest.raises(InputError, match="NaN or infinite"):
        io.as_object(bad)
    bad = _open3d_mesh("stand-in", box)
    bad.triangles[0, 0] = 8
    with pytest.raises(InputError, match="index vertices that do not exist"):
        io.as_object(bad)
    empty = _open3d_mesh("stand-in", box)
    empty.triangles = np.empty((0, 3), np.int32)
    with pytest.raises(InputError, match=r"no triangles .*np\.asarray\(mesh\.vertices\)"):
        io.as_object(empty)


@pytest.mark.parametrize("kind", OPEN3D)
def test_other_open3d_types_are_refused_with_what_is_accepted(kind):
    other = o3d.geometry.LineSet() if kind == "open3d" else _stand_in("LineSet")
    with pytest.raises(InputError, match=r"cannot use an Open3D LineSet: invpose takes .*Open3D PointCloud or "
                                         r"TriangleMesh.*np\.asarray\(cloud\.points\)"):
        io.as_object(other)


def _homogeneous(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    return T


def test_trimesh_scene_applies_each_node_transform():
    src = sample_mesh("asymmetric")
    R, t, _ = _moved(9)
    scene = trimesh.Scene()
    scene.add_geometry(src, transform=_homogeneous(R, t))  # the node moves the mesh; the geometry is untouched
    mesh = io.as_object(scene)
    assert isinstance(mesh, Mesh) and mesh.mode == "solid" and len(mesh.faces) == len(src.faces)
    al = invpose.align(src, scene)
    assert _angle(al.rotation, R) < 1e-8 and np.abs(al.translation - t).max() < 1e-8
    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    scene.add_geometry(box, transform=_homogeneous(np.eye(3), [30.0, 0.0, 0.0]))
    both = trimesh.util.concatenate([src.copy().apply_transform(_homogeneous(R, t)),
                                     box.copy().apply_translation([30.0, 0.0, 0.0])])
    np.testing.assert_allclose(invpose.geometric_moments(io.as_object(scene), 3),
                               invpose.geometric_moments(both, 3), rtol=1e-12, atol=1e-9)


def test_trimesh_scene_of_point_clouds_and_mixed_scenes():
    R, t, moved = _moved(10)
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.PointCloud(CLOUD[:700]), transform=_homogeneous(R, t))
    scene.add_geometry(trimesh.PointCloud(CLOUD[700:]), transform=_homogeneous(R, t))
    cloud = io.as_object(scene)
    assert isinstance(cloud, PointSet)
    np.testing.assert_allclose(cloud.points, moved, rtol=0, atol=1e-12)
    scene.add_geometry(trimesh.creation.box())
    with pytest.raises(InputError, match=r"holds 1 meshes and 2 point clouds: pass scene\.to_mesh\(\)"):
        io.as_object(scene)
    with pytest.raises(InputError, match="holds no mesh or point cloud"):
        io.as_object(trimesh.Scene())


@pytest.mark.parametrize("obj", [object(), {"points": CLOUD}, ["a", "b"]], ids=["object", "dict", "strings"])
def test_unsupported_types_say_what_is_accepted_and_how_to_convert(obj):
    with pytest.raises(InputError) as exc:
        io.as_object(obj)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith("cannot use ")
    for accepted in ("trimesh mesh, point cloud or Scene", "Open3D PointCloud or TriangleMesh", "ndarray",
                     "np.asarray(cloud.points)", "trimesh.Trimesh(vertices, faces)"):
        assert accepted in msg, msg


@pytest.mark.skipif(o3d is None, reason="open3d is not installed (a benchmark peer: the [bench] extra)")
@pytest.mark.parametrize(("ascii_", "compressed"), [(True, False), (False, False), (False, True)])
def test_pcd_written_by_open3d(ascii_, compressed, tmp_path):
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(CLOUD))
    cloud.estimate_normals()  # extra fields that are not read
    path = tmp_path / "o3d.pcd"
    assert o3d.io.write_point_cloud(str(path), cloud, write_ascii=ascii_, compressed=compressed)
    stored = CLOUD.astype(np.float32).astype(float)  # Open3D writes float32 coordinates
    np.testing.assert_allclose(io.load(path).points, stored, rtol=1e-7, atol=1e-7)


@pytest.mark.skipif(o3d is None, reason="open3d is not installed (a benchmark peer: the [bench] extra)")
def test_open3d_tensor_geometries_go_through_to_legacy():
    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    cloud = io.as_object(o3d.t.geometry.PointCloud.from_legacy(_open3d_cloud("open3d", CLOUD)))
    np.testing.assert_allclose(cloud.points, CLOUD.astype(np.float32), rtol=0, atol=0)  # the tensor copy is float32
    mesh = io.as_object(o3d.t.geometry.TriangleMesh.from_legacy(_open3d_mesh("open3d", box)))
    assert isinstance(mesh, Mesh) and mesh.mode == "solid" and len(mesh.faces) == 12
