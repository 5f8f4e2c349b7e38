"""Loaders: round trips through every format, world coordinates per format, and every bad input."""

from __future__ import annotations

import hashlib
from pathlib import Path

import nibabel as nib
import numpy as np
import pytest
import tifffile
import trimesh
from scipy.spatial.transform import Rotation

import invpose
from invpose import datasets, io
from invpose.density import Mesh, PointSet, Volume
from invpose.errors import InputError


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def bright_voxel_volume(shape: tuple[int, int, int], index: tuple[int, int, int], dtype=np.float32) -> np.ndarray:
    data = np.zeros(shape, dtype=dtype)
    data[index] = 5.0
    return data


def world_of_peak(vol: Volume) -> np.ndarray:
    idx = np.unravel_index(int(np.argmax(vol.data)), vol.shape)
    return vol.affine[:3, :3] @ np.array(idx, dtype=float) + vol.affine[:3, 3]


def mesh_volume(mesh: Mesh) -> float:
    return float(np.linalg.det(mesh.triangles).sum() / 6.0)


def assert_one_line_error(excinfo: pytest.ExceptionInfo, path: Path | str) -> None:
    msg = str(excinfo.value)
    assert "\n" not in msg and msg.strip() == msg and msg
    assert Path(path).name in msg


# ------------------------------------------------------------------------------------------ NIfTI


@pytest.mark.parametrize("suffix", [".nii", ".nii.gz"])
def test_nifti_rotated_reflected_affine_gives_world_coordinates(tmp_path, suffix):
    rot = Rotation.from_rotvec([0.3, -0.5, 0.8]).as_matrix() @ np.diag([1.0, -1.0, 1.0])  # det < 0
    affine = np.eye(4)
    affine[:3, :3] = rot @ np.diag([0.9, 1.1, 2.5])
    affine[:3, 3] = [-40.0, 12.5, 7.0]
    index = (3, 7, 2)
    path = tmp_path / f"vol{suffix}"
    nib.save(nib.Nifti1Image(bright_voxel_volume((6, 9, 5), index), affine), path)
    before = digest(path)
    vol = io.load(path)
    assert isinstance(vol, Volume) and vol.shape == (6, 9, 5)
    assert vol.data.dtype == np.float32  # no float64 copy
    assert np.linalg.det(vol.affine[:3, :3]) < 0
    expected = affine[:3, :3] @ np.array(index, dtype=float) + affine[:3, 3]
    np.testing.assert_allclose(world_of_peak(vol), expected, atol=1e-4)  # the header stores float32
    if suffix == ".nii":
        assert isinstance(vol.data, np.memmap)
    del vol
    assert digest(path) == before


def test_nifti_trailing_singleton_ok_real_4d_and_spacing_rejected(tmp_path):
    p4 = tmp_path / "t.nii"
    nib.save(nib.Nifti1Image(np.ones((4, 5, 6, 1), np.float32), np.eye(4)), p4)
    assert io.load(p4).shape == (4, 5, 6)
    p5 = tmp_path / "r.nii"
    nib.save(nib.Nifti1Image(np.ones((4, 5, 6, 2), np.float32), np.eye(4)), p5)
    with pytest.raises(InputError) as e:
        io.load(p5)
    assert_one_line_error(e, p5)
    with pytest.raises(InputError) as e:
        io.load(p4, spacing=2.0)
    assert_one_line_error(e, p4)
    p2 = tmp_path / "flat.nii"
    nib.save(nib.Nifti1Image(np.ones((4, 5), np.float32), np.eye(4)), p2)
    with pytest.raises(InputError):
        io.load(p2)


def test_nifti_scaled_integers_become_float32(tmp_path):
    raw = np.arange(60, dtype=np.int16).reshape(3, 4, 5)
    img = nib.Nifti1Image(raw, np.eye(4))
    img.header.set_slope_inter(0.5, 2.0)
    path = tmp_path / "s.nii"
    nib.save(img, path)
    vol = io.load(path)
    assert vol.data.dtype == np.float32
    np.testing.assert_allclose(vol.data, raw * 0.5 + 2.0)


def test_nifti_nan_is_an_input_error(tmp_path):
    data = np.ones((4, 4, 4), np.float32)
    data[1, 2, 3] = np.nan
    path = tmp_path / "nan.nii.gz"
    nib.save(nib.Nifti1Image(data, np.eye(4)), path)
    with pytest.raises(InputError, match="NaN") as e:
        io.load(path)
    assert_one_line_error(e, path)


# ------------------------------------------------------------------------------------------- TIFF


def test_tiff_stack_maps_page_row_column_to_z_y_x(tmp_path):
    page, row, col = 4, 2, 6
    path = tmp_path / "stack.tif"
    tifffile.imwrite(path, bright_voxel_volume((5, 3, 8), (page, row, col), np.uint16), photometric="minisblack")
    vol = io.load(path, spacing=(0.5, 0.75, 2.0))
    assert vol.shape == (5, 3, 8) and vol.data.dtype == np.uint16
    np.testing.assert_allclose(world_of_peak(vol), [col * 0.5, row * 0.75, page * 2.0], atol=1e-12)
    np.testing.assert_allclose(world_of_peak(io.load(path)), [col, row, page], atol=1e-12)


def test_tiff_single_page_and_rgb_stack_are_input_errors(tmp_path):
    path = tmp_path / "page.tiff"
    tifffile.imwrite(path, np.ones((6, 7), np.float32))
    with pytest.raises(InputError, match="2-D page") as e:
        io.load(path)
    assert_one_line_error(e, path)
    rgb = tmp_path / "rgb.tif"
    tifffile.imwrite(rgb, np.ones((3, 6, 7, 3), np.uint8), photometric="rgb")
    with pytest.raises(InputError):
        io.load(rgb)


def test_tiff_rotated_copy_has_rotated_world_coordinates(tmp_path):
    # the same voxel object stored as a (page, row, col) stack and as an .npy (x, y, z) array
    vol = datasets.sample_volume("asymmetric", shape=(20, 24, 28))
    xyz = np.asarray(vol.data)
    tif = tmp_path / "obj.tif"
    # stored as page = z, row = y, column = x
    tifffile.imwrite(tif, np.ascontiguousarray(xyz.transpose(2, 1, 0)), photometric="minisblack")
    npy = tmp_path / "obj.npy"
    np.save(npy, xyz)
    a, b = io.load(tif), io.load(npy)
    np.testing.assert_allclose(world_of_peak(a), world_of_peak(b), atol=1e-12)
    # every voxel: the TIFF's index (page, row, col) lands, through its affine, on the same density
    idx = np.indices(a.shape).reshape(3, -1)
    world = np.rint(a.affine[:3, :3] @ idx + a.affine[:3, 3:]).astype(int)
    np.testing.assert_array_equal(b.data[tuple(world)], a.data[tuple(idx)])
    assert np.linalg.det(a.affine[:3, :3]) < 0


# ------------------------------------------------------------------------------------- .npy / .npz


def test_npy_volume_identity_affine_and_spacing(tmp_path):
    path = tmp_path / "v.npy"
    np.save(path, bright_voxel_volume((5, 6, 7), (1, 4, 2)))
    before = digest(path)
    vol = io.load(path)
    np.testing.assert_allclose(world_of_peak(vol), [1, 4, 2])
    np.testing.assert_allclose(world_of_peak(io.load(path, spacing=(2.0, 0.5, 3.0))), [2.0, 2.0, 6.0])
    assert vol.data.dtype == np.float32
    with pytest.raises((ValueError, TypeError)):
        vol.data[0, 0, 0] = 1.0  # read-only memory map: the input cannot be written through it
    del vol
    assert digest(path) == before


def test_npy_points_and_weighted_points(tmp_path):
    pts = np.random.default_rng(0).standard_normal((20, 3))
    np.save(tmp_path / "p.npy", pts)
    ps = io.load(tmp_path / "p.npy")
    assert isinstance(ps, PointSet) and ps.weights is None
    np.testing.assert_array_equal(ps.points, pts)
    w = np.linspace(0.5, 2.0, 20)
    np.save(tmp_path / "pw.npy", np.column_stack([pts, w]))
    pw = io.load(tmp_path / "pw.npy")
    np.testing.assert_array_equal(pw.points, pts)
    np.testing.assert_array_equal(pw.weights, w)
    ps_pts = io.load(tmp_path / "p.npy", mode="points")
    assert isinstance(ps_pts, PointSet)


def test_npz_variants(tmp_path):
    data = bright_voxel_volume((4, 5, 6), (2, 3, 1), np.float64)
    np.savez(tmp_path / "single.npz", data)
    np.testing.assert_allclose(world_of_peak(io.load(tmp_path / "single.npz")), [2, 3, 1])
    aff = np.diag([2.0, 3.0, 4.0, 1.0])
    aff[:3, 3] = [10, 20, 30]
    np.savez(tmp_path / "aff.npz", volume=data, affine=aff)
    np.testing.assert_allclose(world_of_peak(io.load(tmp_path / "aff.npz")), [14.0, 29.0, 34.0])
    np.savez(tmp_path / "sp.npz", data=data, spacing=np.array([0.5, 0.5, 2.0]))
    np.testing.assert_allclose(world_of_peak(io.load(tmp_path / "sp.npz")), [1.0, 1.5, 2.0])
    pts = np.random.default_rng(1).standard_normal((10, 3))
    np.savez(tmp_path / "pts.npz", points=pts, weights=np.arange(1.0, 11.0))
    ps = io.load(tmp_path / "pts.npz")
    np.testing.assert_array_equal(ps.points, pts)
    np.testing.assert_array_equal(ps.weights, np.arange(1.0, 11.0))
    np.savez(tmp_path / "two.npz", a=data, b=data)
    with pytest.raises(InputError, match="which array") as e:
        io.load(tmp_path / "two.npz")
    assert_one_line_error(e, tmp_path / "two.npz")
    with pytest.raises(InputError):
        io.load(tmp_path / "aff.npz", spacing=1.0)


def test_signed_volumes_need_signed(tmp_path):
    data = np.ones((3, 3, 3))
    data[0, 0, 0] = -1.0
    np.save(tmp_path / "neg.npy", data)
    vol = io.load(tmp_path / "neg.npy")  # refused when its raw values are measured, not when read
    with pytest.raises(InputError, match="negative values .* --background .* --signed"):
        invpose.geometric_moments(vol)
    assert io.load(tmp_path / "neg.npy", signed=True).signed


# ----------------------------------------------------------------------------------------- meshes


@pytest.mark.parametrize("suffix", [".stl", ".ply", ".obj", ".off"])
def test_mesh_round_trip(tmp_path, suffix):
    src = datasets.sample_mesh("asymmetric")
    path = tmp_path / f"m{suffix}"
    src.export(path)
    before = digest(path)
    mesh = io.load(path)
    assert isinstance(mesh, Mesh) and mesh.mode == "solid" and mesh.watertight
    assert len(mesh.faces) == len(src.faces)
    assert mesh_volume(mesh) == pytest.approx(src.volume, rel=1e-6)  # STL stores float32
    np.testing.assert_allclose(mesh.vertices.min(axis=0), src.bounds[0], atol=1e-6)
    assert io.load(path, mode="surface").mode == "surface"
    as_points = io.load(path, mode="points")
    assert isinstance(as_points, PointSet) and len(as_points.points) == len(src.vertices)
    assert digest(path) == before


def test_glb_scene_is_concatenated_with_its_transforms(tmp_path):
    a = datasets.sample_mesh("asymmetric")
    b = trimesh.creation.box(extents=(1.0, 2.0, 0.5))
    scene = trimesh.Scene()
    scene.add_geometry(a, node_name="a")
    shift = np.eye(4)
    shift[:3, 3] = [5.0, 0.0, 0.0]
    scene.add_geometry(b, node_name="b", transform=shift)
    path = tmp_path / "scene.glb"
    scene.export(path)
    mesh = io.load(path)
    assert isinstance(mesh, Mesh) and mesh.mode == "solid"
    assert len(mesh.faces) == len(a.faces) + len(b.faces)
    assert mesh_volume(mesh) == pytest.approx(a.volume + 1.0, rel=1e-6)
    assert mesh.vertices[:, 0].max() == pytest.approx(5.5, abs=1e-6)


def test_ply_without_faces_is_a_point_set(tmp_path):
    pts = np.random.default_rng(2).standard_normal((30, 3))
    path = tmp_path / "cloud.ply"
    trimesh.PointCloud(pts).export(path)
    ps = io.load(path)
    assert isinstance(ps, PointSet)
    np.testing.assert_allclose(ps.points, pts, atol=1e-6)
    with pytest.raises(InputError):
        io.load(path, mode="solid")


WATERTIGHT = {"20mm-xyz-cube.stl": True, "unit_sphere.STL": True, "bunny.ply": False,
              "rabbit.obj": False, "chair_model.obj": False, "soup.stl": False}


@pytest.mark.parametrize("name", sorted(WATERTIGHT))
def test_shared_meshes(mesh_dir, name):
    path = mesh_dir / name
    mesh = io.load(path)
    assert isinstance(mesh, Mesh)
    assert mesh.watertight is WATERTIGHT[name]
    assert mesh.mode == ("solid" if WATERTIGHT[name] else "surface")
    assert io.load(path, mode="surface").mode == "surface"
    if WATERTIGHT[name]:
        assert mesh_volume(mesh) > 0
    else:
        with pytest.raises(InputError, match="watertight") as e:
            io.load(path, mode="solid")
        assert_one_line_error(e, path)
        assert io.load(path, mode="solid", force=True).mode == "solid"


def test_shared_mesh_sizes(mesh_dir):
    cube = io.load(mesh_dir / "20mm-xyz-cube.stl")
    extent = cube.vertices.max(axis=0) - cube.vertices.min(axis=0)
    np.testing.assert_allclose(extent, 20.0, atol=0.5)  # a 20 mm cube (with embossed letters)
    sphere = io.load(mesh_dir / "unit_sphere.STL")
    assert mesh_volume(sphere) == pytest.approx(4.0 / 3.0 * np.pi, rel=0.02)


# ------------------------------------------------------------------------------------- point files


def test_xyz_round_trip_with_and_without_weights(tmp_path):
    rng = np.random.default_rng(3)
    pts = rng.standard_normal((15, 3))
    w = rng.uniform(0.5, 2.0, 15)
    np.savetxt(tmp_path / "p.xyz", pts, header="x y z")  # '#' comment header
    np.testing.assert_allclose(io.load(tmp_path / "p.xyz").points, pts, rtol=1e-15)
    np.savetxt(tmp_path / "pw.xyz", np.column_stack([pts, w]))
    pw = io.load(tmp_path / "pw.xyz")
    np.testing.assert_allclose(pw.points, pts, rtol=1e-15)
    np.testing.assert_allclose(pw.weights, w, rtol=1e-15)


def test_csv_headers(tmp_path):
    rng = np.random.default_rng(4)
    pts = rng.standard_normal((12, 3))
    w = rng.uniform(0.5, 2.0, 12)
    np.savetxt(tmp_path / "h.csv", np.column_stack([pts, w]), delimiter=",", header="x,y,z,w", comments="")
    ps = io.load(tmp_path / "h.csv")
    np.testing.assert_allclose(ps.points, pts, rtol=1e-15)
    np.testing.assert_allclose(ps.weights, w, rtol=1e-15)
    np.savetxt(tmp_path / "n.csv", pts, delimiter=",")
    np.testing.assert_allclose(io.load(tmp_path / "n.csv").points, pts, rtol=1e-15)
    np.savetxt(tmp_path / "o.csv", pts[:, [2, 0, 1]], delimiter=",", header="z,x,y", comments="")
    np.testing.assert_allclose(io.load(tmp_path / "o.csv").points, pts, rtol=1e-15)
    (tmp_path / "bad.csv").write_text("a,b,c\n1,2,3\n")
    with pytest.raises(InputError, match="header") as e:
        io.load(tmp_path / "bad.csv")
    assert_one_line_error(e, tmp_path / "bad.csv")
    (tmp_path / "ragged.csv").write_text("x,y,z\n1,2,3\n4,5\n")
    with pytest.raises(InputError, match="line 3"):
        io.load(tmp_path / "ragged.csv")


# ------------------------------------------------------------------------------------- bad inputs

GARBAGE = b"\x89\xff\xfe\x00 not a real file \x00\x13\x37" * 40


@pytest.mark.parametrize(
    "name", ["g.nii", "g.nii.gz", "g.npy", "g.npz", "g.tif", "g.stl", "g.ply", "g.obj", "g.off", "g.glb",
             "g.xyz", "g.csv"]
)
def test_garbage_bytes_with_a_known_extension(tmp_path, name):
    path = tmp_path / name
    path.write_bytes(GARBAGE)
    with pytest.raises(InputError) as e:
        io.load(path)
    assert_one_line_error(e, path)
    assert path.read_bytes() == GARBAGE


def test_missing_directory_empty_and_unknown(tmp_path):
    for path in (tmp_path / "nope.nii", tmp_path, tmp_path / "x.vtk"):
        if path.suffix == ".vtk":
            path.write_text("# vtk")
        with pytest.raises(InputError) as e:
            io.load(path)
        assert_one_line_error(e, path)
    empty = tmp_path / "empty.stl"
    empty.write_bytes(b"")
    with pytest.raises(InputError, match="empty") as e:
        io.load(empty)
    assert_one_line_error(e, empty)
    with pytest.raises(InputError):
        io.load(tmp_path / "nope.nii", mode="sideways")


@pytest.mark.parametrize(
    "array, match",
    [
        (np.zeros((4, 4, 4)), "empty"),
        (np.zeros((0, 3)), "empty"),
        (np.zeros((0, 4, 4)), "empty"),
        (np.full((3, 3, 3), np.inf), "NaN or infinite"),
        (np.array([[0.0, 1.0, np.nan]]), "NaN or infinite"),
        (np.ones(5), "shape"),
        (np.ones((5, 2)), "shape"),
        (np.ones((2, 2, 2, 2)), "shape"),
        (np.ones((3, 3, 3), dtype=complex), "dtype"),
        (np.array([[0.0, 1.0, 2.0, -1.0]]), "negative"),
    ],
)
def test_bad_arrays(tmp_path, array, match):
    path = tmp_path / "bad.npy"
    np.save(path, array)
    with pytest.raises(InputError, match=match) as e:
        io.load(path)
    assert_one_line_error(e, path)


def test_bad_point_files(tmp_path):
    cases = {
        "nan.xyz": "0 0 0\n1 nan 2\n",
        "two.xyz": "0 0\n1 2\n",
        "word.xyz": "0 0 zero\n",
        "comments.xyz": "# only a comment\n\n",
        "header_only.csv": "x,y,z\n",
        "zero_w.csv": "x,y,z,w\n1,2,3,0\n",
        "five.csv": "1,2,3,4,5\n",
        "word.csv": "x,y,z\n1,2,three\n",
    }
    for name, text in cases.items():
        path = tmp_path / name
        path.write_text(text)
        with pytest.raises(InputError) as e:
            io.load(path)
        assert_one_line_error(e, path)


def test_mesh_with_nan_vertex_and_spacing_on_a_mesh(tmp_path):
    path = tmp_path / "nan.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 nan 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
    with pytest.raises(InputError) as e:
        io.load(path)
    assert_one_line_error(e, path)
    good = tmp_path / "good.off"
    datasets.sample_mesh().export(good)
    with pytest.raises(InputError, match="spacing"):
        io.load(good, spacing=2.0)
    np.save(tmp_path / "v.npy", np.ones((3, 3, 3)))
    with pytest.raises(InputError, match="mode"):
        io.load(tmp_path / "v.npy", mode="solid")


# ----------------------------------------------------------------------------------------- images


def test_load_image_gray_and_colour(tmp_path):
    import imageio.v3 as iio
    from skimage.color import rgb2gray

    rng = np.random.default_rng(6)
    gray = rng.integers(0, 256, (12, 17), dtype=np.uint8)
    iio.imwrite(tmp_path / "g.png", gray)
    out = io.load_image(tmp_path / "g.png")
    assert out.dtype == np.float64 and out.shape == (12, 17)
    np.testing.assert_array_equal(out, gray)
    rgb = rng.integers(0, 256, (9, 11, 3), dtype=np.uint8)
    iio.imwrite(tmp_path / "c.png", rgb)
    np.testing.assert_allclose(io.load_image(tmp_path / "c.png"), rgb2gray(rgb) * 255.0, atol=1e-9)
    rgba = np.concatenate([rgb, np.full((9, 11, 1), 7, np.uint8)], axis=-1)
    iio.imwrite(tmp_path / "a.png", rgba)
    np.testing.assert_allclose(io.load_image(tmp_path / "a.png"), rgb2gray(rgb) * 255.0, atol=1e-9)
    iio.imwrite(tmp_path / "j.jpg", gray)
    jpg = io.load_image(tmp_path / "j.jpg")
    assert jpg.shape == (12, 17) and np.abs(jpg - gray).mean() < 40
    f32 = rng.random((5, 6)).astype(np.float32)
    tifffile.imwrite(tmp_path / "f.tif", f32)
    np.testing.assert_array_equal(io.load_image(tmp_path / "f.tif"), f32)


def test_load_image_bad_inputs(tmp_path):
    (tmp_path / "g.png").write_bytes(GARBAGE)
    tifffile.imwrite(tmp_path / "stack.tif", np.ones((3, 5, 6), np.float32), photometric="minisblack")
    nan = np.ones((4, 4), np.float32)
    nan[1, 1] = np.nan
    tifffile.imwrite(tmp_path / "nan.tif", nan)
    (tmp_path / "x.gif").write_bytes(GARBAGE)
    for name in ("g.png", "stack.tif", "nan.tif", "x.gif", "missing.png"):
        with pytest.raises(InputError) as e:
            io.load_image(tmp_path / name)
        assert_one_line_error(e, tmp_path / name)


def test_negative_face_indices_are_refused(tmp_path):
    """A PLY face index of -1 must not wrap around to the last vertex (OBJ's relative indices are
    resolved by the OBJ reader and stay allowed)."""
    verts = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, -1)]
    ply = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
           "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
           + "".join(f"{x} {y} {z}\n" for x, y, z in verts) + "".join(f"3 {a} {b} {c}\n" for a, b, c in faces))
    (tmp_path / "neg.ply").write_text(ply)
    with pytest.raises(InputError, match="negative vertex indices"):
        invpose.io.load(tmp_path / "neg.ply")
    obj = "".join(f"v {x} {y} {z}\n" for x, y, z in verts) + "f -4 -2 -3\nf -4 -3 -1\nf -4 -1 -2\nf -3 -2 -1\n"
    (tmp_path / "rel.obj").write_text(obj)
    assert invpose.geometric_moments(invpose.io.load(tmp_path / "rel.obj"), 0)[0, 0, 0] == pytest.approx(1 / 6)
