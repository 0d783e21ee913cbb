"""Framing: orbit(up=...) for Z-up models, tight stills, turntables that keep the sphere fit."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import inkedu
from inkedu import figures
from inkedu.camera import FRAME_FILL, frame, orbit, up_frame
from inkedu.errors import ParameterError

SIZE = 128


def _extent(depth):
    ys, xs = np.nonzero(depth > 0)
    h, w = depth.shape
    return (xs.max() - xs.min() + 1) / w, (ys.max() - ys.min() + 1) / h, \
        (xs.max() + xs.min()) / 2 / w - 0.5, (ys.max() + ys.min()) / 2 / h - 0.5


def test_up_frames_are_orthonormal_and_y_is_the_old_orbit():
    for up in ("y", "z", "x", "-y", "-z", "-x", (1.0, 2.0, 3.0), (0.0, 0.0, 5.0)):
        u, f, r = up_frame(up)
        M = np.stack([u, f, r])
        np.testing.assert_allclose(M @ M.T, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(np.cross(u, f), r, atol=1e-12)
    for bad in ("w", (0.0, 0.0, 0.0), (1.0, np.nan, 0.0), "up"):
        with pytest.raises(ParameterError):
            up_frame(bad)
    v = np.array([[-1.0, -2, -3], [1, 2, 3]])
    for az, el in ((0, 0), (30, 20), (-120, 60), (0, 90), (45, -90)):
        a, b = orbit(v, az, el), orbit(v, az, el, up="y")
        np.testing.assert_array_equal(a.pose, b.pose)


@pytest.mark.gl
def test_a_z_up_model_stands_upright_with_up_z(r):
    tower = trimesh.creation.box((1.0, 1.0, 4.0))  # tall along z, as scans and CAD parts are
    for az in (0, 60, 150):
        _, lying = r.render(tower, "contour", orbit(tower, az, 10), return_depth=True)
        _, upright = r.render(tower, "contour", orbit(tower, az, 10, up="z"), return_depth=True)
        wl, hl, _, _ = _extent(lying)
        wu, hu, _, _ = _extent(upright)
        assert hu > 2.0 * wu, "with up='z' the tower is upright"
        assert hl < wl or az == 0 or hl < 1.5 * wl  # lying on its side with the default y-up
    # azimuth 0 with up z is the front view, from -y
    assert orbit(tower, 0, 0, up="z").position[1] < 0


@pytest.mark.gl
def test_the_tight_fit_is_much_tighter_than_the_sphere_on_average(r, bundled):
    gains = []
    for name in ("torus", "vase", "rock", "mountain", "ellipsoid"):
        mesh = bundled(name)
        _, a = r.render(mesh, "contour", frame(mesh, 30, 20), return_depth=True)
        _, b = r.render(mesh, "contour", orbit(mesh, 30, 20), return_depth=True)
        gains.append(max(_extent(a)[:2]) - max(_extent(b)[:2]))
    assert min(gains) > 0.03 and np.mean(gains) > 0.15, gains  # about 60 % of the panel before


@pytest.mark.gl
@pytest.mark.parametrize("name", ["torus", "vase", "rock", "mountain", "ellipsoid"])
def test_stills_frame_the_object_tightly(renderers, bundled, name):
    mesh = bundled(name)
    for (w, h), (az, el) in (((128, 128), (30, 20)), ((160, 96), (90, 0)), ((96, 160), (0, 75))):
        rr = renderers(w, h)
        cam = frame(mesh, az, el, aspect=w / h)
        _, depth = rr.render(mesh, "contour", cam, return_depth=True)
        fx, fy, cx, cy = _extent(depth)
        tight = max(fx, fy)
        assert 0.80 <= tight <= FRAME_FILL + 0.03, (name, az, el, fx, fy)
        assert abs(cx) < 0.03 and abs(cy) < 0.03, "centred"
        assert (depth[0] == 0).all() and (depth[-1] == 0).all() and (depth[:, 0] == 0).all()
        # the orbit's bounding-sphere fit (what turntables keep) is looser, and never cuts
        _, d2 = rr.render(mesh, "contour", orbit(mesh, az, el, aspect=w / h), return_depth=True)
        assert max(_extent(d2)[:2]) <= tight + 0.01
        assert (d2[0] == 0).all() and (d2[:, 0] == 0).all() and (d2[:, -1] == 0).all()


def test_figures_use_the_tight_fit_for_stills_and_the_sphere_for_turntables(bundled):
    mesh = bundled("vase")
    tight = figures.camera_for(mesh, (30, 20), aspect=1.5)
    loose = figures.camera_for(mesh, (30, 20), fit="sphere")
    assert np.linalg.norm(tight.position - tight.target) < np.linalg.norm(loose.position - loose.target)
    np.testing.assert_allclose(tight.direction, loose.direction, atol=1e-9)
    given = figures.camera_for(mesh, (30, 20, 9.0))
    assert np.linalg.norm(given.position - given.target) == pytest.approx(9.0)
    with pytest.raises(ParameterError, match="fit"):
        figures.camera_for(mesh, (30, 20), fit="snug")
    with pytest.raises(ParameterError, match="aspect"):
        frame(mesh, 0, 0, aspect=0.0)
    with pytest.raises(ParameterError, match="fill"):
        frame(mesh, 0, 0, fill=1.5)


def test_turntable_keeps_the_distance_for_every_azimuth(monkeypatch):
    seen = []
    real = inkedu.camera.orbit

    def spy(*a, **k):
        cam = real(*a, **k)
        seen.append(cam)
        return cam

    monkeypatch.setattr(inkedu.camera, "orbit", spy)
    frames = figures.turntable_frames("torus", "contour", 4, size=32, progress=False, up="z")
    for _ in frames:
        pass
    dists = [np.linalg.norm(c.position - c.target) for c in seen]
    assert len(seen) == 4 and np.ptp(dists) < 1e-9 * dists[0]
    assert all(c.up.tolist() == [0.0, 0.0, 1.0] for c in seen)


@pytest.mark.gl
def test_cli_up(tmp_path, capsys):
    from inkedu import cli

    out = tmp_path / "z.png"
    assert cli.main(["render", "torus", "--up", "z", "--size", "64", "-o", str(out)]) == 0
    assert out.is_file()
    assert cli.main(["render", "torus", "--up", "0,0,1", "--size", "64", "-o", str(tmp_path / "v.png")]) == 0
    capsys.readouterr()
    assert cli.main(["render", "torus", "--up", "sideways", "-o", str(tmp_path / "x.png")]) == 2
    assert "--up is y, z, x" in capsys.readouterr().err
