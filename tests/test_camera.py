"""Cameras (inkedu.camera): orbit framing, look_at, the pose convention."""

from __future__ import annotations

import dataclasses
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
