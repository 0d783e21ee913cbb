"""The hostile-input battery of issue 15, kept as a table: input -> expected outcome.

Each row is ``(id, action, expected)``: ``action(tmp_path)`` does what a new user
might do (load a corrupt file, pass NaN, a bad ramp, a bad camera, a silly
size...), and ``expected`` is the exact inkedu exception class it must raise —
never a raw NumPy/trimesh/GL traceback — or a check of the correct result.
The file formats are every mesh suffix trimesh reads.  Nothing here may reach
the network (sockets are watched), unpickle anything (a pickle that would
write a marker file), or read outside a glTF's folder.
"""

from __future__ import annotations

import base64
import bz2
import io
import json
import math
import pickle
import socket
import tarfile
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest
import trimesh

import inkedu
from inkedu import curvature
from inkedu.camera import Camera, as_camera, look_at, orbit
from inkedu.errors import InkeduError, MeshError, ParameterError
from inkedu.mesh import load_mesh, report
from inkedu.ramp import InkRamp, ToonRamp

SPHERE = trimesh.creation.icosphere(subdivisions=1)  # 42 vertices, 80 faces
TET_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
MARKER = "PWNED"  # what an executed pickle would create


class _Evil:
    """Unpickling this creates the marker file (it must never happen)."""

    def __init__(self, folder):
        self.folder = str(folder)

    def __reduce__(self):
        return (open, (str(Path(self.folder) / MARKER), "w"))


def _ok(faces, vertices=None):
    """Expected: a mesh of this many faces (and vertices)."""
    def check(mesh):
        assert len(mesh.faces) == faces, len(mesh.faces)
        if vertices is not None:
            assert len(mesh.vertices) == vertices, len(mesh.vertices)
        assert np.all(np.isfinite(mesh.vertices))
    check.__name__ = f"ok_{faces}_faces"
    return check


# ---------------------------------------------------------------- file bytes
def _export(ext) -> bytes:
    if ext == "ply_ascii":
        return trimesh.exchange.ply.export_ply(SPHERE, encoding="ascii")
    if ext == "stl_ascii":
        return trimesh.exchange.stl.export_stl_ascii(SPHERE).encode()
    if ext == "gltf":
        return _gltf()
    data = SPHERE.export(file_type=ext)
    return data.encode() if isinstance(data, str) else data


def _gltf(uri_of_first=None) -> bytes:
    """A glTF with every buffer embedded as a data URI (or the first one replaced)."""
    files = trimesh.exchange.gltf.export_gltf(trimesh.Scene(SPHERE))
    doc = json.loads(files["model.gltf"])
    for i, b in enumerate(doc["buffers"]):
        b["uri"] = "data:application/octet-stream;base64," + base64.b64encode(files[b["uri"]]).decode()
        if i == 0 and uri_of_first is not None:
            b["uri"] = uri_of_first
    return json.dumps(doc).encode()


def _first_buffer() -> bytes:
    files = trimesh.exchange.gltf.export_gltf(trimesh.Scene(SPHERE))
    return files[json.loads(files["model.gltf"])["buffers"][0]["uri"]]


SUFFIX = {"ply_ascii": "ply", "stl_ascii": "stl"}
FORMATS = ["obj", "ply", "ply_ascii", "stl", "stl_ascii", "off", "glb", "gltf"]
GOOD = {ext: _export(ext) for ext in FORMATS}


def _file(name, data):
    def action(tmp):
        p = tmp / name
        p.write_bytes(data() if callable(data) else data)
        return load_mesh(p)
    return action


CASES: list[tuple[str, object, object]] = []

# every format: the good file, then broken ones
for ext in FORMATS:
    sfx = SUFFIX.get(ext, ext)
    data = GOOD[ext]
    CASES += [
        (f"file-{ext}-good", _file(f"good.{sfx}", data), _ok(80, 42)),
        (f"file-{ext}-empty", _file(f"empty.{sfx}", b""), MeshError),
        (f"file-{ext}-garbage", _file(f"garbage.{sfx}", np.random.default_rng(1).bytes(700)), MeshError),
        (f"file-{ext}-text", _file(f"text.{sfx}", b"hello, I am not a mesh\n"), MeshError),
        (f"file-{ext}-zeros", _file(f"zeros.{sfx}", b"\0" * 1000), MeshError),
        (f"file-{ext}-half", _file(f"half.{sfx}", data[: len(data) // 2]), MeshError),
        (f"file-{ext}-tenth", _file(f"tenth.{sfx}", data[: len(data) // 10]), MeshError),
    ]
# text formats cut at the very end still hold every face; binary ones are refused
CASES += [
    ("file-obj-cut-last-byte", _file("cut.obj", GOOD["obj"][:-1]), _ok(80, 42)),
    ("file-off-cut-last-byte", _file("cut.off", GOOD["off"][:-1]), _ok(80, 42)),
    ("file-ply-cut-last-byte", _file("cut.ply", GOOD["ply"][:-1]), MeshError),
    ("file-glb-cut-last-byte", _file("cut.glb", GOOD["glb"][:-1]), MeshError),
]

# hostile contents
_PLY_HEAD = ("ply\nformat {fmt} 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\n"
             "property float z\nelement face {nf}\nproperty list uchar int vertex_indices\nend_header\n")
CASES += [
    ("obj-nan-vertex", _file("nan.obj", TET_OBJ.replace("v 1 0 0", "v nan 0 0").encode()), MeshError),
    ("obj-inf-vertex", _file("inf.obj", TET_OBJ.replace("v 1 0 0", "v inf 0 0").encode()), MeshError),
    ("obj-overflowing-number", _file("big.obj", TET_OBJ.replace("v 1 0 0", "v 1e400 0 0").encode()), MeshError),
    ("obj-index-out-of-range", _file("oob.obj", (TET_OBJ + "f 1 2 99\n").encode()), MeshError),
    ("obj-negative-indices", _file("neg.obj", (TET_OBJ + "f -1 -2 -3\n").encode()), _ok(5, 4)),
    ("obj-quads-triangulated", _file("quad.obj", b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"), _ok(2, 4)),
    ("obj-only-lines", _file("lines.obj", b"v 0 0 0\nv 1 0 0\nl 1 2\n"), MeshError),
    ("obj-only-vertices", _file("pts.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n"), MeshError),
    ("obj-all-one-point", _file("point.obj", b"v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n"), MeshError),
    ("ply-claims-a-billion-binary", _file("huge.ply", _PLY_HEAD.format(fmt="binary_little_endian", nv=10**9,
                                                                      nf=10**9).encode() + b"\0" * 64),
     MeshError),
    ("ply-claims-a-billion-ascii", _file("huge_a.ply", _PLY_HEAD.format(fmt="ascii", nv=10**9, nf=1).encode()
                                         + b"0 0 0\n"), MeshError),
    ("ply-index-out-of-range", _file("oob.ply", _PLY_HEAD.format(fmt="ascii", nv=3, nf=1).encode()
                                     + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"), MeshError),
    ("ply-point-cloud", _file("cloud.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                           b"property float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n"
                                           b"0 1 0\n"), MeshError),
    ("stl-claims-a-billion", _file("huge.stl", b"\0" * 80 + (10**9).to_bytes(4, "little") + b"\0" * 100),
     MeshError),
    ("off-claims-a-billion", _file("huge.off", b"OFF\n1000000000 1000000000 0\n0 0 0\n"), MeshError),
    ("off-index-out-of-range", _file("oob.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n"), MeshError),
    ("xyz-point-cloud", _file("pts.xyz", b"0 0 0\n1 0 0\n0 1 0\n"), MeshError),
    ("xyz-garbage", _file("bad.xyz", b"a b c\n"), MeshError),
    ("dxf-garbage", _file("bad.dxf", np.random.default_rng(2).bytes(300)), MeshError),
    ("dxf-lines-only", _file("lines.dxf", b"0\nSECTION\n2\nENTITIES\n0\nLINE\n0\nENDSEC\n0\nEOF\n"), MeshError),
    ("zip-garbage", _file("bad.zip", np.random.default_rng(3).bytes(300)), MeshError),
    ("tar-gz-garbage", _file("bad.tar.gz", np.random.default_rng(4).bytes(300)), MeshError),
    ("bz2-garbage", _file("bad.bz2", np.random.default_rng(5).bytes(300)), MeshError),
    ("bz2-of-a-mesh", _file("tet.obj.bz2", bz2.compress(TET_OBJ.encode())), _ok(4, 4)),
    ("bz2-of-garbage", _file("bad.obj.bz2", bz2.compress(b"\0" * 500)), MeshError),
    ("unknown-suffix", _file("tet.xyzzy", TET_OBJ.encode()), MeshError),
    ("no-suffix", _file("tet", TET_OBJ.encode()), MeshError),
    ("missing-file", lambda tmp: load_mesh(tmp / "nope.obj"), MeshError),
    ("a-folder", lambda tmp: load_mesh(tmp), MeshError),
]


def _zip(members):
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return buf.getvalue()


def _tar_gz(members):
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tf:
        for name, data in members.items():
            info = tarfile.TarInfo(name)
            info.size = len(data)
            tf.addfile(info, io.BytesIO(data))
    return buf.getvalue()


def _pickle_file(name):
    def action(tmp):
        p = tmp / name
        p.write_bytes(pickle.dumps(_Evil(tmp)))
        return load_mesh(p)
    return action


def _pickle_in_zip(tmp):
    p = tmp / "evil.zip"
    p.write_bytes(_zip({"model.pkl": pickle.dumps(_Evil(tmp)), "model.obj.pickle": pickle.dumps(_Evil(tmp))}))
    return load_mesh(p)


def _npy_object_array(tmp):
    p = tmp / "evil.npy"
    np.save(p, np.array([_Evil(tmp)], dtype=object), allow_pickle=True)
    return load_mesh(p)


# pickles: refused, never executed (the marker file is checked after every case)
CASES += [(f"pickle-as-{ext}", _pickle_file(f"evil.{ext}"), MeshError)
          for ext in ("pkl", "pickle", "obj", "ply", "stl", "off", "glb", "gltf", "npz", "json", "dict", "zip")]
CASES += [
    ("pickle-inside-zip", _pickle_in_zip, MeshError),
    ("pickle-object-npy", _npy_object_array, MeshError),
    ("zip-with-a-mesh", _file("tet.zip", _zip({"tet.obj": TET_OBJ})), _ok(4, 4)),
    ("zip-member-escaping-the-folder", _file("trav.zip", _zip({"../escape.obj": TET_OBJ})), _ok(4, 4)),
    ("tar-gz-with-a-mesh", _file("tet.tar.gz", _tar_gz({"tet.obj": TET_OBJ.encode()})), _ok(4, 4)),
]


# glTF buffers: data URIs work; URLs are never fetched, nothing outside the folder is read
def _gltf_case(uri, secret_outside=True):
    def action(tmp):
        sub = tmp / "model"
        sub.mkdir()
        if secret_outside:  # a real buffer, one folder up: reading it would "work"
            (tmp / "secret.bin").write_bytes(_first_buffer())
        u = None if uri is None else uri.replace("{tmp}", str(tmp))
        p = sub / "m.gltf"
        p.write_bytes(_gltf(u))
        return load_mesh(p)
    return action


CASES += [
    ("gltf-data-uris", _gltf_case(None), _ok(80, 42)),
    ("gltf-path-traversal", _gltf_case("../secret.bin"), MeshError),
    ("gltf-deep-traversal", _gltf_case("../../../../../../etc/passwd"), MeshError),
    ("gltf-absolute-path", _gltf_case("{tmp}/secret.bin"), MeshError),
    ("gltf-file-url", _gltf_case("file://{tmp}/secret.bin"), MeshError),
    ("gltf-http-url", _gltf_case("http://127.0.0.1:9/buffer.bin"), MeshError),
    ("gltf-https-url", _gltf_case("https://example.invalid/buffer.bin"), MeshError),
    ("gltf-missing-buffer", _gltf_case("nothere.bin", secret_outside=False), MeshError),
    ("gltf-bad-data-uri", _gltf_case("data:application/octet-stream;base64,@@@@"), MeshError),
]

# ---------------------------------------------------------------- arrays
V, F = SPHERE.vertices, SPHERE.faces


def _arrays(v, f, prepare=True):
    return lambda tmp: load_mesh((v, f), prepare=prepare)


def _with(v, row, value):
    v = np.array(v, dtype=float)
    v[row] = value
    return v


CASES += [
    ("arrays-good", _arrays(V, F), _ok(80, 42)),
    ("arrays-nan", _arrays(_with(V, 3, np.nan), F), MeshError),
    ("arrays-inf", _arrays(_with(V, 3, np.inf), F), MeshError),
    ("arrays-minus-inf", _arrays(_with(V, 0, -np.inf), F), MeshError),
    ("arrays-1e308", _arrays(V * 1e308, F), _ok(80, 42)),
    ("arrays-1e-300", _arrays(V * 1e-300, F), _ok(80, 42)),
    ("arrays-subnormal", _arrays(V * 1e-310, F), _ok(80)),
    ("arrays-negative-zero", _arrays(np.where(V == 0, -0.0, V), F), _ok(80, 42)),
    ("arrays-far-from-origin", _arrays(V + 1e12, F), _ok(80, 42)),
    ("arrays-all-zero", _arrays(np.zeros_like(V), F), MeshError),
    ("arrays-2d-vertices", _arrays(V[:, :2], F), MeshError),
    ("arrays-4d-vertices", _arrays(np.c_[V, V[:, :1]], F), MeshError),
    ("arrays-quads", _arrays(V, np.c_[F, F[:, :1]]), MeshError),
    ("arrays-flat-faces", _arrays(V, F.ravel()), MeshError),
    ("arrays-negative-index", _arrays(V, np.vstack([F, [[0, 1, -1]]])), MeshError),
    ("arrays-index-too-big", _arrays(V, np.vstack([F, [[0, 1, 42]]])), MeshError),
    ("arrays-fractional-index", _arrays(V, F + 0.5), MeshError),
    ("arrays-float-whole-index", _arrays(V, F.astype(float)), _ok(80, 42)),
    ("arrays-nan-index", _arrays(V, np.where(F == 0, np.nan, F)), MeshError),
    ("arrays-string-vertices", _arrays(np.full((3, 3), "a"), [[0, 1, 2]]), MeshError),
    ("arrays-object-vertices", _arrays(np.array([[None] * 3] * 3), [[0, 1, 2]]), MeshError),
    ("arrays-ragged", _arrays([[0, 0, 0], [1, 0]], [[0, 1, 1]]), MeshError),
    ("arrays-no-vertices", _arrays(np.zeros((0, 3)), F), MeshError),
    ("arrays-no-faces", _arrays(V, np.zeros((0, 3), int)), MeshError),
    ("arrays-point-cloud", lambda tmp: load_mesh(trimesh.PointCloud(V)), MeshError),
    ("arrays-a-string", lambda tmp: load_mesh(12345), MeshError),
    ("arrays-empty-scene", lambda tmp: load_mesh(trimesh.Scene()), MeshError),
    ("arrays-prepare-false-nan", _arrays(_with(V, 1, np.nan), F, prepare=False), MeshError),
]


# ---------------------------------------------------------------- curvature
def _curv(v, f):
    return lambda tmp: curvature.compute((v, f), cache=False)


def _curv_ok(scale):
    ref = curvature.compute(SPHERE, cache=False)

    def check(c):
        np.testing.assert_allclose(c.k_max * scale, ref.k_max, rtol=1e-9)
        np.testing.assert_allclose(c.dcurv * scale**2, ref.dcurv, rtol=1e-6, atol=1e-9)
        assert c.feature_size / scale == pytest.approx(ref.feature_size)
    check.__name__ = f"curvature_scales_as_1_over_{scale:g}"
    return check


CASES += [
    ("curv-1e150-correct", _curv(V * 1e150, F), _curv_ok(1e150)),
    ("curv-1e-140-correct", _curv(V * 1e-140, F), _curv_ok(1e-140)),
    ("curv-1e11-correct", _curv(V * 1e11, F), _curv_ok(1e11)),
    ("curv-1e-11-correct", _curv(V * 1e-11, F), _curv_ok(1e-11)),
    ("curv-1e200-refused", _curv(V * 1e200, F), MeshError),
    ("curv-1e-200-refused", _curv(V * 1e-200, F), MeshError),
    ("curv-nan", _curv(_with(V, 0, np.nan), F), MeshError),
    ("curv-bool-faces", _curv(V, F.astype(bool)), MeshError),
    ("curv-index-out-of-range", _curv(V, F + 1), MeshError),
    ("curv-not-a-mesh", lambda tmp: curvature.compute("sphere"), MeshError),
    ("curv-smoothed-negative", lambda tmp: curvature.compute(SPHERE).smoothed(-1), ParameterError),
    ("curv-bad-mode", lambda tmp: curvature.compute(SPHERE).value("curly"), ParameterError),
    ("curv-per-view-negative-smooth", lambda tmp: curvature.compute(SPHERE).per_view((0, 0, 5), smooth=-2),
     ParameterError),
]

# ---------------------------------------------------------------- ramps
def _ramp(kw):
    return lambda tmp: InkRamp(**kw)


CASES += [
    (f"ramp-{name}", _ramp(kw), ParameterError)
    for name, kw in [("stroke>1", {"stroke_width": 1.5}), ("stroke-nan", {"stroke_width": math.nan}),
                     ("softness<0", {"softness": -0.1}), ("filter", {"filter": "cubic"}),
                     ("tones=1", {"tones": 1}), ("tones-bad", {"tones": [0.5, 7]}), ("paper-str", {"paper": "white"}),
                     ("ink>255", {"ink": 300}), ("size-1x1", {"size": (1, 1)}), ("size-huge", {"size": (10**6, 4)}),
                     ("size-str", {"size": "big"}), ("pale>1", {"pale": 2.0})]
]
CASES += [
    ("toon-levels-1", lambda tmp: ToonRamp(1), ParameterError),
    ("toon-levels-bad", lambda tmp: ToonRamp([0.2, 1.5]), ParameterError),
    ("ramp-image-None", lambda tmp: InkRamp.from_image(np.array([[None]])), ParameterError),
    ("ramp-image-bool", lambda tmp: InkRamp.from_image(np.ones((4, 4), bool)), ParameterError),
    ("ramp-image-nan", lambda tmp: InkRamp.from_image(np.full((4, 4), np.nan)), ParameterError),
    ("ramp-image-int-300", lambda tmp: InkRamp.from_image(np.full((4, 4), 300)), ParameterError),
    ("ramp-image-too-tall", lambda tmp: InkRamp.from_image(np.zeros((16385, 1), np.uint8)), ParameterError),
    ("ramp-image-empty", lambda tmp: InkRamp.from_image(np.zeros((0, 3), np.uint8)), ParameterError),
    ("ramp-image-2-channels", lambda tmp: InkRamp.from_image(np.zeros((4, 4, 2))), ParameterError),
    ("ramp-image-missing-file", lambda tmp: InkRamp.from_image(tmp / "nope.png"), ParameterError),
    ("ramp-image-not-a-picture", lambda tmp: (tmp / "x.png").write_text("no") and InkRamp.from_image(tmp / "x.png"),
     ParameterError),
]


def _ramp_file(mode, values, suffix=".png"):
    def action(tmp):
        from PIL import Image

        p = tmp / f"ramp{suffix}"
        Image.fromarray(values).convert(mode).save(p) if mode == "RGBA" else Image.fromarray(values).save(p)
        return InkRamp.from_image(p)
    return action


def _ramp_levels(n):
    def check(r):
        assert len(np.unique(r.image())) == n
    check.__name__ = f"{n}_grey_levels"
    return check


_LIN = np.linspace(0.0, 1.0, 256)[:, None] * np.ones((1, 4))
CASES += [
    ("ramp-png-16-bit", _ramp_file("I;16", np.round(_LIN * 65535).astype(np.uint16)), _ramp_levels(256)),
    ("ramp-tiff-float", _ramp_file("F", _LIN.astype(np.float32), ".tif"), _ramp_levels(256)),
    ("ramp-png-8-bit", _ramp_file("L", np.round(_LIN * 255).astype(np.uint8)), _ramp_levels(256)),
    ("ramp-png-rgba", _ramp_file("RGBA", np.round(_LIN * 255).astype(np.uint8)), _ramp_levels(256)),
    ("ramp-png-too-big", _ramp_file("L", np.zeros((16400, 2), np.uint8)), ParameterError),
]

# ---------------------------------------------------------------- cameras
BOX = np.array([[-1.0, -1, -1], [1, 1, 1]])


def _camera_ok(rel_position):
    def check(cam):
        assert np.all(np.isfinite(cam.pose)) and 0 < cam.znear < cam.zfar
        np.testing.assert_allclose(cam.position / np.abs(cam.position).max(), rel_position, atol=1e-9)
    check.__name__ = "camera_ok"
    return check


CASES += [
    ("orbit-azimuth-inf", lambda tmp: orbit(BOX, azimuth=math.inf), ParameterError),
    ("orbit-elevation-nan", lambda tmp: orbit(BOX, elevation=math.nan), ParameterError),
    ("orbit-azimuth-text", lambda tmp: orbit(BOX, azimuth="north"), ParameterError),
    ("orbit-distance-1e300", lambda tmp: orbit(BOX, distance=1e300), ParameterError),
    ("orbit-distance-zero", lambda tmp: orbit(BOX, distance=0.0), ParameterError),
    ("orbit-distance-nan", lambda tmp: orbit(BOX, distance=math.nan), ParameterError),
    ("orbit-yfov-degrees", lambda tmp: orbit(BOX, yfov=30), ParameterError),
    ("orbit-tiny-mesh", lambda tmp: orbit(BOX * 1e-11), _camera_ok((0, 0, 1))),
    ("orbit-huge-mesh", lambda tmp: orbit(BOX * 1e300), _camera_ok((0, 0, 1))),
    ("orbit-nan-mesh", lambda tmp: orbit(np.array([[0.0, 0, 0], [np.nan, 0, 0]])), MeshError),
    ("orbit-empty-mesh", lambda tmp: orbit(np.zeros((0, 3))), MeshError),
    ("look-at-itself", lambda tmp: look_at((1, 2, 3), (1, 2, 3)), ParameterError),
    ("look-at-nan", lambda tmp: look_at((np.nan, 0, 0), (0, 0, 0)), ParameterError),
    ("camera-bad-clip", lambda tmp: Camera((0, 0, 5), znear=10, zfar=1), ParameterError),
    ("camera-yfov-pi", lambda tmp: Camera((0, 0, 5), yfov=math.pi), ParameterError),
    ("as-camera-bad-shape", lambda tmp: as_camera(np.zeros(5), BOX), ParameterError),
    ("as-camera-nan-pose", lambda tmp: as_camera(np.full((4, 4), np.nan), BOX), ParameterError),
    ("as-camera-at-centre", lambda tmp: as_camera((0.0, 0.0, 0.0), BOX), ParameterError),
    ("as-camera-text", lambda tmp: as_camera("front", BOX), ParameterError),
]


# ---------------------------------------------------------------- the renderer (64 x 64)
@pytest.fixture(scope="module")
def renderer():
    with inkedu.InkRenderer(64, 64) as r:
        yield r


def _picture(tmp_img):
    assert tmp_img.shape[:2] == (64, 64) and tmp_img.dtype == np.uint8
    assert (tmp_img < 128).any() and (tmp_img > 200).any()  # some ink on paper


def _render(mesh, **kw):
    return ("render", mesh, kw)


CASES += [
    ("render-sphere-radial", _render(SPHERE, mode="radial"), _picture),
    ("render-one-triangle", _render((np.eye(3), np.array([[0, 1, 2]])), mode="mean"), "image"),
    ("render-bad-mode", _render(SPHERE, mode="watercolour"), ParameterError),
    ("render-bad-style-key", _render(SPHERE, mode="radial", glow=3), ParameterError),
    ("render-nan-mesh", _render((_with(V, 0, np.nan), F), mode="toon"), MeshError),
    ("render-curvature-1e200", _render((V * 1e200, F), mode="mean"), MeshError),
    ("render-camera-inside-out", _render(SPHERE, mode="radial", camera=np.zeros(3)), ParameterError),
    ("render-a-number", _render(42, mode="toon"), MeshError),
]


@pytest.mark.parametrize("size", [0, -1, 10**6, 1.5, "64"])
def test_bad_renderer_sizes_are_parameter_errors(size):
    with pytest.raises(ParameterError):
        inkedu.InkRenderer(size, 64)


@pytest.mark.parametrize("size", [0, -3, (64, 0), 10**6, "big"])
def test_bad_figure_sizes_are_parameter_errors(size):
    from inkedu import figures

    with pytest.raises(ParameterError):
        figures.still("sphere", "toon", size=size)


# ---------------------------------------------------------------- the runner
@pytest.fixture
def no_network(monkeypatch):
    attempts = []

    def refuse(self, address, *a, **k):
        attempts.append(address)
        raise OSError("the hostile battery forbids network access")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket.socket, "connect_ex", refuse)
    monkeypatch.setattr(socket, "create_connection", lambda *a, **k: refuse(None, a))
    return attempts


def test_the_battery_has_about_a_hundred_and_fifty_cases():
    assert len(CASES) + 10 >= 150
    ids = [c[0] for c in CASES]
    assert len(ids) == len(set(ids))


@pytest.mark.parametrize("case_id, action, expected", CASES, ids=[c[0] for c in CASES])
def test_hostile_input(case_id, action, expected, tmp_path, no_network, request):
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no NumPy warning on the way either
        if isinstance(action, tuple) and action[0] == "render":
            r = request.getfixturevalue("renderer")
            _, mesh, kw = action
            def call(tmp, r=r, mesh=mesh, kw=kw):
                return r.render(mesh, **kw)
        else:
            call = action
        if isinstance(expected, type) and issubclass(expected, BaseException):
            with pytest.raises(expected) as info:
                call(tmp_path)
            assert isinstance(info.value, InkeduError)
            text = str(info.value)
            assert text.strip() and "Traceback" not in text
        else:
            result = call(tmp_path)
            if expected == "image":
                assert result.shape[:2] == (64, 64) and np.all(np.isfinite(result))
            else:
                expected(result)
            if isinstance(result, trimesh.Trimesh):
                report(result)  # the report is always there and sane
    assert not (tmp_path / MARKER).exists(), "a pickle was executed"
    assert not (tmp_path.parent / "escape.obj").exists(), "an archive member was written outside"
    assert no_network == [], f"network access attempted: {no_network}"
