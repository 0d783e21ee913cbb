"""Mesh loading: cleaning, orientation, and every bad input (inkedu.mesh)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import inkedu
from inkedu.errors import InkeduError, MeshError
from inkedu.mesh import load_mesh, report


def test_seams_are_merged_on_a_real_obj(shared):
    path = shared / "meshes" / "spot_remesh_23k.obj"
    assert len(trimesh.load(path).vertices) == 65107  # plain trimesh keeps UV seams
    mesh = load_mesh(path)
    assert len(mesh.vertices) == 11533
    assert len(mesh.faces) == 23062
    rep = report(mesh)
    assert rep.watertight and rep.boundary_edges == 0
    assert rep.merged_vertices == rep.input_vertices - 11533
    assert mesh.volume > 0


def test_prepare_false_keeps_vertices_and_faces_exactly(shared):
    data = np.load(shared / "oracle" / "spot_tri_5k.npz")
    mesh = load_mesh((data["positions"], data["faces"]), prepare=False)
    np.testing.assert_array_equal(mesh.vertices, data["positions"].astype(np.float64))
    np.testing.assert_array_equal(mesh.faces, data["faces"])
    assert not report(mesh).prepared


def test_inverted_closed_mesh_is_turned_outward():
    sphere = trimesh.creation.icosphere(subdivisions=3)
    inside_out = (sphere.vertices, sphere.faces[:, ::-1])
    assert trimesh.Trimesh(*inside_out, process=False).volume < 0
    mesh = load_mesh(inside_out)
    assert mesh.volume > 0
    assert report(mesh).inverted
    # outward: face normals point away from the centre
    assert np.all(np.einsum("ij,ij->i", mesh.face_normals, mesh.triangles_center) > 0)


def test_inconsistent_winding_is_made_consistent():
    sphere = trimesh.creation.icosphere(subdivisions=2)
    faces = sphere.faces.copy()
    faces[::7] = faces[::7, ::-1]
    mesh = load_mesh((sphere.vertices, faces))
    assert mesh.is_winding_consistent
    assert mesh.volume > 0
    assert report(mesh).flipped_faces > 0


def test_unreferenced_vertices_are_dropped_and_duplicates_merged(tetra):
    v, f = tetra
    v2 = np.vstack([v, v[:1], [[5.0, 5.0, 5.0]]])  # a duplicate of vertex 0 and a stray vertex
    f2 = f.copy()
    f2[0, 0] = 4  # use the duplicate in one face
    mesh = load_mesh((v2, f2))
    rep = report(mesh)
    assert len(mesh.vertices) == 4
    assert rep.merged_vertices == 1 and rep.dropped_unreferenced == 1
    assert rep.watertight


def test_open_and_nonmanifold_and_degenerate_meshes_are_reported_not_refused(tetra):
    v, f = tetra
    open_mesh = load_mesh((v, f[:3]))
    assert report(open_mesh).boundary_edges == 3
    assert not report(open_mesh).watertight
    # a fin: a third face on edge (0, 1) makes it non-manifold
    v3 = np.vstack([v, [[0.5, -1.0, 0.0]]])
    f3 = np.vstack([f, [[0, 1, 4]]])
    rep = report(load_mesh((v3, f3)))
    assert rep.nonmanifold_edges == 1
    # a zero-area face is kept and counted
    v4 = np.vstack([v, [[0.5, 0.0, 0.0]]])
    f4 = np.vstack([f, [[0, 1, 4]]])
    rep = report(load_mesh((v4, f4), prepare=False))
    assert rep.degenerate_faces == 1
    text = str(rep)
    assert "degenerate faces: 1" in text and "zero area" in text


def test_duplicate_faces_are_reported(tetra):
    v, f = tetra
    rep = report(load_mesh((v, np.vstack([f, f[:1]])), prepare=False))
    assert rep.duplicate_faces == 1


def test_report_prints_in_plain_words(shared):
    text = str(report(load_mesh(shared / "meshes" / "spot_remesh_23k.obj")))
    assert "11,533 vertices" in text and "merged coincident vertices" in text


def test_trimesh_input_and_scene_input():
    box = trimesh.creation.box()
    assert len(load_mesh(box).faces) == 12
    scene = trimesh.Scene([trimesh.creation.box(), trimesh.creation.icosphere(1)])
    assert len(load_mesh(scene).faces) == 12 + 80


def test_formats_trimesh_reads(tmp_path):
    sphere = trimesh.creation.icosphere(subdivisions=2)
    for ext in ("ply", "stl", "off", "obj", "glb"):
        p = tmp_path / f"s.{ext}"
        sphere.export(p)
        mesh = load_mesh(p)
        assert len(mesh.faces) == 320, ext
        assert len(mesh.vertices) == 162, ext  # STL's split corners merged again


# ---- bad input: each gives a MeshError that says what is wrong ----------------------

def test_missing_file(tmp_path):
    with pytest.raises(MeshError, match="not found"):
        load_mesh(tmp_path / "nope.obj")


def test_folder_and_empty_file(tmp_path):
    with pytest.raises(MeshError, match="folder"):
        load_mesh(tmp_path)
    p = tmp_path / "empty.obj"
    p.write_text("")
    with pytest.raises(MeshError, match="empty file"):
        load_mesh(p)


def test_unreadable_file(tmp_path):
    p = tmp_path / "garbage.stl"
    p.write_bytes(b"\x00\x01 this is not a mesh at all" * 3)
    with pytest.raises(MeshError, match="could not read|no triangles"):
        load_mesh(p)
    q = tmp_path / "notes.xyz123"
    q.write_text("hello")
    with pytest.raises(MeshError, match="could not read"):
        load_mesh(q)


def test_text_file_with_mesh_extension(tmp_path):
    p = tmp_path / "letter.obj"
    p.write_text("Dear student,\nthis is a letter, not a mesh.\n")
    with pytest.raises(MeshError, match="no triangles|point cloud|could not read"):
        load_mesh(p)


def test_point_cloud_file(tmp_path):
    p = tmp_path / "cloud.ply"
    trimesh.PointCloud(np.random.default_rng(0).random((50, 3))).export(p)
    with pytest.raises(MeshError, match="point cloud"):
        load_mesh(p)
    with pytest.raises(MeshError, match="point cloud|no faces"):
        load_mesh(trimesh.PointCloud(np.random.default_rng(0).random((5, 3))))


def test_empty_arrays():
    with pytest.raises(MeshError, match="no vertices"):
        load_mesh((np.zeros((0, 3)), np.zeros((0, 3), int)))
    with pytest.raises(MeshError, match="no faces"):
        load_mesh((np.zeros((4, 3)), np.zeros((0, 3), int)))


def test_nan_and_inf_coordinates(tetra):
    v, f = tetra
    for bad in (np.nan, np.inf, -np.inf):
        v2 = v.copy()
        v2[2, 1] = bad
        with pytest.raises(MeshError, match="NaN or infinite coordinates.*index 2"):
            load_mesh((v2, f))


def test_bad_shapes_and_indices(tetra):
    v, f = tetra
    with pytest.raises(MeshError, match=r"shape \(n, 3\)"):
        load_mesh((v[:, :2], f))
    with pytest.raises(MeshError, match=r"\(m, 3\)"):
        load_mesh((v, np.array([[0, 1, 2, 3]])))
    with pytest.raises(MeshError, match="indices must lie"):
        load_mesh((v, f + 1))
    with pytest.raises(MeshError, match="whole-number"):
        load_mesh((v, f + 0.5))
    with pytest.raises(MeshError, match="cannot make a mesh"):
        load_mesh(42)


def test_no_faces_left_after_cleaning():
    # every face collapses onto one point once coincident vertices merge
    v = np.zeros((6, 3))
    f = np.array([[0, 1, 2], [3, 4, 5]])
    with pytest.raises(MeshError, match="no faces are left"):
        load_mesh((v, f))


def test_errors_are_one_family():
    assert issubclass(MeshError, InkeduError) and issubclass(MeshError, ValueError)
    assert inkedu.MeshError is MeshError


def test_triangle_soup_with_random_winding_is_welded_and_oriented():
    rock = inkedu.data.load("rock")
    faces = rock.faces.copy()
    flip = np.random.default_rng(0).random(len(faces)) < 0.3
    faces[flip] = faces[flip][:, ::-1]
    soup_v = rock.vertices[faces].reshape(-1, 3)  # three separate corners per face, like STL
    soup_f = np.arange(len(soup_v)).reshape(-1, 3)
    mesh = load_mesh((soup_v, soup_f))
    rep = report(mesh)
    assert len(mesh.vertices) == len(rock.vertices)
    assert rep.flipped_faces == int(flip.sum())
    assert mesh.is_winding_consistent and rep.watertight
    assert mesh.volume == pytest.approx(rock.volume)


def test_each_closed_part_is_made_outward_on_its_own():
    a = trimesh.creation.icosphere(subdivisions=2)
    b = trimesh.creation.icosphere(subdivisions=2)
    b.apply_translation([5, 0, 0])
    v = np.vstack([a.vertices, b.vertices])
    f = np.vstack([a.faces, b.faces[:, ::-1] + len(a.vertices)])  # second ball inside out
    mesh = load_mesh((v, f))
    rep = report(mesh)
    assert rep.inverted and rep.bodies == 2
    centres = mesh.triangles_center - np.where(mesh.triangles_center[:, :1] > 2.5, [5, 0, 0], [0, 0, 0])
    assert np.all(np.einsum("ij,ij->i", mesh.face_normals, centres) > 0)


def test_open_surface_keeps_the_majority_winding():
    mountain = inkedu.data.load("mountain")
    faces = mountain.faces.copy()
    faces[:100] = faces[:100, ::-1]  # a few faces wound the wrong way
    mesh = load_mesh((mountain.vertices, faces))
    assert report(mesh).flipped_faces == 100
    np.testing.assert_array_equal(mesh.faces, mountain.faces)


# ---- scale: the same mesh loads the same way at any size (issue 15) ----------------

SCALES = [1e-300, 1e-150, 1e-30, 1e-20, 1e-11, 1e-9, 1e-3, 1.0, 1e3, 1e11, 1e20, 1e30, 1e154, 1e200, 1e300]


@pytest.mark.parametrize("scale", SCALES)
def test_an_icosphere_keeps_its_vertices_and_topology_at_any_scale(scale):
    import warnings

    s = trimesh.creation.icosphere(subdivisions=3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow/underflow RuntimeWarning either
        mesh = load_mesh((s.vertices * scale, s.faces))
    rep = report(mesh)
    assert len(mesh.vertices) == 642 and len(mesh.faces) == 1280
    np.testing.assert_array_equal(mesh.faces, s.faces)  # same topology, same winding
    assert rep.merged_vertices == 0 and rep.collapsed_faces == 0
    assert rep.watertight and rep.degenerate_faces == 0 and not rep.inverted


@pytest.mark.parametrize("scale", [1e-30, 1e-9, 1.0, 1e11, 1e30, 1e200])
def test_merging_is_relative_to_the_mesh_size(scale, tetra):
    v, f = tetra
    near = v[0] + 1e-10  # 1e-10 of the size: a seam duplicate, merged
    far = v[0] + 1e-5    # 1e-5 of the size: a distinct vertex, kept
    v2 = np.vstack([v, near, far]) * scale
    f2 = np.vstack([f, [[4, 1, 2], [5, 2, 1]]])
    rep = report(load_mesh((v2, f2)))
    assert rep.merged_vertices == 1
    assert rep.n_vertices == 5


@pytest.mark.parametrize("scale", [1e-200, 1e160, 1e300])
def test_inside_out_meshes_are_turned_outward_at_extreme_scales(scale):
    s = trimesh.creation.icosphere(subdivisions=2)
    mesh = load_mesh((s.vertices * scale, s.faces[:, ::-1]))
    assert report(mesh).inverted
    np.testing.assert_array_equal(mesh.faces, s.faces)


def test_coordinates_near_the_float_limit_load(tetra):
    v, f = tetra
    mesh = load_mesh(((v - 0.5) * 1.7e308 * 2, f))  # the box spans 3.4e308: more than the largest float
    assert report(mesh).watertight and not report(mesh).inverted


def test_load_mesh_shows_a_progress_bar_only_when_asked(capsys):
    s = trimesh.creation.icosphere(subdivisions=2)
    load_mesh(s, progress=True)
    assert "inkedu load" in capsys.readouterr().err
    load_mesh(s, progress=False)
    load_mesh(s)  # small: no bar by default
    assert capsys.readouterr().err == ""


def test_report_of_a_messy_mesh_matches_trimesh(tetra):
    # counts from the one-sort edge table agree with trimesh's own analysis
    rock = inkedu.data.load("rock")
    rng = np.random.default_rng(1)
    f = rock.faces.copy()
    f = np.vstack([f[rng.random(len(f)) > 0.02], f[:50]])  # holes and 50 duplicate faces
    rep = report(load_mesh((rock.vertices, f), prepare=False))
    tm = trimesh.Trimesh(rock.vertices, f, process=False)
    edges = np.sort(tm.edges, axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert rep.boundary_edges == int((counts == 1).sum())
    assert rep.nonmanifold_edges == int((counts > 2).sum())
    assert rep.duplicate_faces == 50
    assert rep.bodies == len(trimesh.graph.connected_components(tm.face_adjacency, nodes=np.arange(len(f)),
                                                                min_len=1))
