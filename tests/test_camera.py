"""Cameras (inkedu.camera): orbit framing, look_at, the pose convention."""

from __future__ import annotations

import math

import numpy as np
import pytest

import inkedu
from inkedu.camera import Camera, as_camera, bounding_sphere, look_at, orbit
from inkedu.errors import MeshError, ParameterError

BOX = np.array([[-1.0, -2.0, -0.5], [3.0, 2.0, 0.5]])


def _orthonormal(m):
    r = m[:3, :3]
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)


def test_look_at_pose_convention():
    cam = look_at((0, 0, 5), (0, 0, 0))
    _orthonormal(cam.pose)
    np.testing.assert_allclose(cam.pose[:3, 3], (0, 0, 5))
    np.testing.assert_allclose(-cam.pose[:3, 2], (0, 0, -1))  # looks down -z
    np.testing.assert_allclose(cam.pose[:3, 1], (0, 1, 0), atol=1e-12)
    np.testing.assert_allclose(cam.direction, (0, 0, -1))


def test_orbit_azimuth_zero_is_plus_z_and_ninety_is_plus_x():
    c, r = bounding_sphere(BOX)
    cam0 = orbit(BOX)
    d0 = cam0.position - c
    assert d0[2] > 0 and abs(d0[0]) < 1e-9 and abs(d0[1]) < 1e-9
    cam90 = orbit(BOX, azimuth=90)
    d90 = cam90.position - c
    assert d90[0] > 0 and abs(d90[2]) < 1e-9
    up = orbit(BOX, elevation=30).position - c
    assert up[1] > 0
    np.testing.assert_allclose(cam0.target, c)


def test_orbit_frames_the_bounding_sphere_and_clips_it():
    c, r = bounding_sphere(BOX)
    for az, el in [(0, 0), (45, 30), (200, -60), (10, 90), (0, -90)]:
        cam = orbit(BOX, az, el, yfov=math.radians(40))
        _orthonormal(cam.pose)
        d = np.linalg.norm(cam.position - c)
        assert r / d <= math.sin(math.radians(20)) + 1e-12  # fits vertically
        assert cam.znear < d - r and cam.zfar > d + r
        np.testing.assert_allclose(-cam.pose[:3, 2], (c - cam.position) / d, atol=1e-12)


def test_orbit_is_deterministic_and_distance_is_respected():
    a, b = orbit(BOX, 33, 12), orbit(BOX, 33, 12)
    np.testing.assert_array_equal(a.pose, b.pose)
    cam = orbit(BOX, distance=20.0)
    c, _ = bounding_sphere(BOX)
    assert np.linalg.norm(cam.position - c) == pytest.approx(20.0)


def test_orbit_accepts_trimesh_and_arrays(tetra):
    import trimesh

    v, f = tetra
    m = trimesh.Trimesh(v, f, process=False)
    np.testing.assert_allclose(orbit(m).pose, orbit((v, f)).pose)
    np.testing.assert_allclose(orbit(m).pose, orbit(v).pose)


def test_camera_is_frozen_and_validates():
    cam = look_at((1, 2, 3), (0, 0, 0))
    import dataclasses

    with pytest.raises(dataclasses.FrozenInstanceError):
        cam.yfov = 1.0
    with pytest.raises(ParameterError):
        Camera((0, 0, 0), (0, 0, 0))
    with pytest.raises(ParameterError):
        Camera((0, 0, 1), (0, 0, 0), yfov=35.0)  # degrees by mistake
    with pytest.raises(ParameterError):
        Camera((0, 0, 1), (0, 0, 0), znear=2.0, zfar=1.0)
    with pytest.raises(ParameterError):
        look_at((0, 0, np.nan), (0, 0, 0))
    with pytest.raises(MeshError):
        orbit(np.zeros((0, 3)))
    with pytest.raises(ParameterError):
        orbit(BOX, azimuth="north")


def test_as_camera_accepts_camera_pose_and_position():
    cam = orbit(BOX, 20, 10)
    assert as_camera(cam) is cam
    from_pose = as_camera(cam.pose, BOX)
    np.testing.assert_allclose(from_pose.pose, cam.pose, atol=1e-9)
    from_pos = as_camera(cam.position, BOX)
    np.testing.assert_allclose(from_pos.pose, cam.pose, atol=1e-9)
    default = as_camera(None, BOX)
    np.testing.assert_allclose(default.pose, orbit(BOX).pose)
    with pytest.raises(ParameterError):
        as_camera(np.eye(3), BOX)
    with pytest.raises(ParameterError):
        as_camera("front", BOX)


def test_public_names():
    assert inkedu.orbit is orbit and inkedu.look_at is look_at and inkedu.Camera is Camera


# ---- any finite scale, and clear errors for the rest (issue 15) ---------------------

@pytest.mark.parametrize("scale", [1e-300, 1e-30, 1e-11, 1.0, 1e11, 1e30, 1e300])
def test_orbit_frames_a_mesh_the_same_way_at_any_scale(scale):
    import warnings

    ref = orbit(BOX, azimuth=30, elevation=20)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cam = orbit(BOX * scale, azimuth=30, elevation=20)
        pose = cam.pose
    np.testing.assert_allclose(cam.position / scale, ref.position, rtol=1e-12)
    np.testing.assert_allclose(cam.target / scale, ref.target, rtol=1e-12, atol=1e-12)
    assert cam.znear / scale == pytest.approx(ref.znear) and cam.zfar / scale == pytest.approx(ref.zfar)
    np.testing.assert_allclose(pose[:3, :3], ref.pose[:3, :3], atol=1e-12)
    c, r = bounding_sphere(BOX * scale)
    assert r / scale == pytest.approx(bounding_sphere(BOX)[1])


def test_a_tiny_mesh_is_not_floored_to_a_fixed_radius():
    c, r = bounding_sphere(BOX * 1e-11)
    assert r == pytest.approx(1e-11 * math.sqrt(16 + 16 + 1) / 2)


@pytest.mark.parametrize("kwargs", [
    {"azimuth": math.inf}, {"azimuth": -math.inf}, {"elevation": math.nan}, {"azimuth": "east"},
    {"distance": 1e300}, {"distance": 2e6 * math.sqrt(33) / 2}, {"distance": -1.0}, {"distance": math.inf},
    {"yfov": 0.0}, {"yfov": 4.0}, {"margin": -1.0},
])
def test_orbit_refuses_bad_angles_and_distances_without_warnings(kwargs):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a clear error, no RuntimeWarning on the way
        with pytest.raises(ParameterError):
            orbit(BOX, **kwargs)


def test_far_but_sane_distance_still_works():
    cam = orbit(BOX, distance=1e5)
    assert cam.znear < cam.zfar and np.all(np.isfinite(cam.pose))


def test_tiny_cameras_do_not_count_as_coinciding():
    cam = look_at((0, 0, 1e-20), (0, 0, 0))
    assert np.allclose(cam.direction, (0, 0, -1))
    with pytest.raises(ParameterError, match="coincide"):
        look_at((1e20, 0, 0), (1e20, 0, 0))
