"""Cameras for the ink renderer: a frozen :class:`Camera`, :func:`orbit`, :func:`look_at`.

The paper puts the light at the eye, so the camera is the one thing that makes
pass 1 (``L·n = n·v``) and the radial pass (``k_r``, ``D_w k_r``) change from
frame to frame.  A :class:`Camera` is a plain, immutable record (position,
target, up, vertical field of view, clip planes); :attr:`Camera.pose` gives the
4×4 camera-to-world matrix in the OpenGL convention (the camera looks down its
local −z axis, y is up), which is what pyrender expects.

:func:`orbit` frames a mesh deterministically: the camera sits on a sphere
around the centre of the mesh's axis-aligned bounding box, far enough that the
bounding sphere (radius = half the box diagonal) fits the field of view.

Examples
--------
>>> import numpy as np
>>> from inkedu.camera import look_at, orbit
>>> cam = look_at((0, 0, 5), (0, 0, 0))
>>> np.allclose(cam.pose[:3, 3], (0, 0, 5))
True
>>> np.allclose(cam.pose[:3, 2], (0, 0, 1))   # the camera looks down -z
True
>>> verts = np.array([[-1., -1, -1], [1, 1, 1]])
>>> cam = orbit(verts, azimuth=90)           # on +x, looking toward -x
>>> bool(cam.position[0] > 0 and abs(cam.position[2]) < 1e-9)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ._scale import safe_norm
from .errors import MeshError, ParameterError

__all__ = ["DEFAULT_YFOV", "MAX_DISTANCE_RATIO", "Camera", "as_camera", "bounding_sphere", "look_at",
           "orbit", "frame", "up_frame", "clip_planes", "FRAME_FILL"]

#: Default vertical field of view, radians (30 degrees).
DEFAULT_YFOV = math.radians(30.0)
#: :func:`orbit` refuses a ``distance`` more than this many bounding-sphere
#: radii away: the mesh would be far smaller than a pixel, and the depth
#: range no longer resolves it.
MAX_DISTANCE_RATIO = 1e6
#: Positions closer than this fraction of their size count as the same point.
_COINCIDE_RTOL = 1e-12


def _coincide(a, b) -> bool:
    """Whether two points are the same up to rounding, at any scale."""
    d = safe_norm(np.asarray(b, float) - np.asarray(a, float))
    size = max(safe_norm(a), safe_norm(b))
    return not d > _COINCIDE_RTOL * size


def _positive(value, name) -> float:
    """``value`` as a finite float > 0, or a ParameterError naming ``name``."""
    try:
        f = float(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be a positive number, got {value!r}") from exc
    if not (math.isfinite(f) and f > 0.0):
        raise ParameterError(f"{name} must be a positive number, got {value!r}")
    return f


def _vec3(value, name) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be 3 numbers, got {value!r}") from exc
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be 3 finite numbers, got {value!r}")
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Camera:
    """A perspective camera: where it is, what it looks at, how wide it sees.

    Parameters
    ----------
    position : (3,) float
        Eye position in mesh coordinates.
    target : (3,) float
        The point the camera looks at.
    up : (3,) float
        Approximate up direction (re-orthogonalised; need not be unit).
    yfov : float
        Vertical field of view in **radians**, in (0, pi).
    znear, zfar : float
        Clip-plane distances, ``0 < znear < zfar``.

    Attributes
    ----------
    pose : (4, 4) float
        Camera-to-world matrix (OpenGL convention: the camera looks down its
        local −z axis, local +y is up).
    direction : (3,) float
        Unit viewing direction (from position toward target).
    """

    position: np.ndarray
    target: np.ndarray = field(default_factory=lambda: np.zeros(3))
    up: np.ndarray = field(default_factory=lambda: np.array([0.0, 1.0, 0.0]))
    yfov: float = DEFAULT_YFOV
    znear: float = 0.01
    zfar: float = 100.0

    def __post_init__(self):
        pos = _vec3(self.position, "position")
        tgt = _vec3(self.target, "target")
        up = _vec3(self.up, "up")
        object.__setattr__(self, "position", pos)
        object.__setattr__(self, "target", tgt)
        object.__setattr__(self, "up", up)
        if not np.all(np.isfinite(tgt - pos)):
            raise ParameterError("camera position and target are too far apart for float arithmetic")
        if _coincide(pos, tgt):
            raise ParameterError("camera position and target coincide; move the camera away")
        yfov = float(self.yfov)
        if not (0.0 < yfov < math.pi):
            raise ParameterError(
                f"yfov is in radians and must lie in (0, pi); got {self.yfov!r} "
                "(did you pass degrees? use math.radians)"
            )
        object.__setattr__(self, "yfov", yfov)
        zn, zf = float(self.znear), float(self.zfar)
        if not (np.isfinite(zn) and np.isfinite(zf) and 0.0 < zn < zf):
            raise ParameterError(f"need 0 < znear < zfar, got znear={zn}, zfar={zf}")
        object.__setattr__(self, "znear", zn)
        object.__setattr__(self, "zfar", zf)

    @property
    def direction(self) -> np.ndarray:
        d = self.target - self.position
        return d / safe_norm(d)

    @property
    def pose(self) -> np.ndarray:
        z = -self.direction  # camera looks down -z
        up = self.up
        x = np.cross(up, z)
        if np.linalg.norm(x) < 1e-9 * max(np.linalg.norm(up), 1e-300):
            # up is parallel to the viewing direction: pick any perpendicular
            alt = np.array([0.0, 0.0, -1.0]) if abs(z[1]) > 0.9 else np.array([0.0, 1.0, 0.0])
            x = np.cross(alt, z)
        x = x / np.linalg.norm(x)
        y = np.cross(z, x)
        m = np.eye(4)
        m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, z, self.position
        return m

    def __repr__(self):
        p = ", ".join(f"{v:.4g}" for v in self.position)
        t = ", ".join(f"{v:.4g}" for v in self.target)
        return (f"Camera(position=({p}), target=({t}), yfov={math.degrees(self.yfov):.1f} deg, "
                f"znear={self.znear:.3g}, zfar={self.zfar:.3g})")


def _vertices_of(mesh) -> np.ndarray:
    if hasattr(mesh, "vertices"):
        v = np.asarray(mesh.vertices, dtype=float)
    elif isinstance(mesh, tuple) and len(mesh) == 2:
        v = np.asarray(mesh[0], dtype=float)
    else:
        v = np.asarray(mesh, dtype=float)
    if v.ndim != 2 or v.shape[1] != 3 or len(v) == 0:
        raise MeshError("cannot frame the camera: the mesh has no (n, 3) vertices")
    if not np.all(np.isfinite(v)):
        raise MeshError("cannot frame the camera: the mesh has NaN or infinite vertices")
    return v


def bounding_sphere(mesh) -> tuple[np.ndarray, float]:
    """Centre and radius of the sphere around the axis-aligned bounding box.

    Deterministic and cheap (not the minimal sphere): centre = box centre,
    radius = half the box diagonal.  Scale-free: computed without overflow
    for any finite coordinates, and only a mesh whose vertices all coincide
    gets a stand-in radius (``1e-9`` of its distance from the origin, or
    ``1e-9`` at the origin).

    Parameters
    ----------
    mesh : trimesh.Trimesh, (V, F) tuple or (n, 3) array

    Returns
    -------
    center : (3,) float
    radius : float
    """
    v = _vertices_of(mesh)
    lo, hi = v.min(axis=0), v.max(axis=0)
    center = 0.5 * lo + 0.5 * hi  # no overflow for coordinates near the float limit
    radius = safe_norm(0.5 * hi - 0.5 * lo)
    if not radius > 0.0:  # a single point: a stand-in size relative to where it is
        radius = 1e-9 * max(safe_norm(center), 1.0)
    return center, radius


def clip_planes(position, center, radius):
    """``(znear, zfar)`` for an eye at ``position`` that see the whole sphere (center, radius)."""
    d = safe_norm(np.asarray(position) - center)
    zfar = d + 2.0 * radius
    znear = max(d - 1.5 * radius, zfar * 1e-4)
    return znear, zfar


def look_at(eye, target, up=(0.0, 1.0, 0.0), yfov: float = DEFAULT_YFOV,
            znear: float | None = None, zfar: float | None = None) -> Camera:
    """A camera at ``eye`` looking at ``target``.

    Parameters
    ----------
    eye, target : (3,) float
    up : (3,) float, default (0, 1, 0)
    yfov : float
        Vertical field of view in radians.
    znear, zfar : float, optional
        Clip planes; default: ``znear = distance / 1000``, ``zfar = distance * 10``.

    Returns
    -------
    Camera
    """
    eye = _vec3(eye, "eye")
    target = _vec3(target, "target")
    d = safe_norm(target - eye)
    if _coincide(eye, target):
        raise ParameterError("look_at: eye and target coincide")
    if znear is None:
        znear = d * 1e-3
    if zfar is None:
        zfar = d * 10.0
    return Camera(eye, target, up, yfov, znear, zfar)


def up_frame(up="y") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The orbit's axes for an up direction: ``(up, front, right)``, orthonormal.

    Parameters
    ----------
    up : {"y", "z", "x", "-y", "-z", "-x"} or (3,) float
        The model's up axis.  ``"y"`` (the default, glTF/OBJ convention):
        azimuth 0 looks from +z; ``"z"`` (scans, CAD, Blender): azimuth 0
        looks from −y (the front view); a vector: from the +z axis made
        perpendicular to it (or +x where that fails).

    Returns
    -------
    up, front, right : (3,) float
        Azimuth 0 puts the camera on ``front``, 90 on ``right``
        (``right = up × front``).

    Examples
    --------
    >>> [a.tolist() for a in up_frame("z")]
    [[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]]
    """
    named = {"y": ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)), "-y": ((0.0, -1.0, 0.0), (0.0, 0.0, -1.0)),
             "z": ((0.0, 0.0, 1.0), (0.0, -1.0, 0.0)), "-z": ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
             "x": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)), "-x": ((-1.0, 0.0, 0.0), (0.0, 0.0, -1.0))}
    if isinstance(up, str):
        key = up.strip().lower().lstrip("+")
        if key not in named:
            raise ParameterError(f"up must be one of {', '.join(named)} or 3 numbers, got {up!r}")
        u, f = (np.array(a) for a in named[key])
    else:
        u = _vec3(up, "up")
        n = safe_norm(u)
        if not n > 0.0:
            raise ParameterError("up must not be the zero vector")
        u = u / n
        f = None
        for axis in ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0)):
            cand = np.array(axis) - np.dot(axis, u) * u
            if safe_norm(cand) > 1e-6:
                f = cand / safe_norm(cand)
                break
    r = np.cross(u, f) + 0.0  # + 0.0: no negative zeros
    return u, f, r


def orbit(mesh, azimuth: float = 0.0, elevation: float = 0.0, distance: float | None = None,
          yfov: float = DEFAULT_YFOV, margin: float = 1.05, up="y", aspect: float = 1.0) -> Camera:
    """A camera on a sphere around ``mesh``, looking at its centre.

    Parameters
    ----------
    mesh : trimesh.Trimesh, (V, F) tuple or (n, 3) vertex array
        What to frame (its bounding sphere, see :func:`bounding_sphere`).
    azimuth : float
        Degrees about the up axis; with ``up="y"`` 0 puts the camera on +z
        looking toward −z, 90 on +x (see :func:`up_frame` for other axes).
    elevation : float
        Degrees above the plane perpendicular to ``up`` (90 looks straight down).
    distance : float, optional
        Distance from the centre. Default: the bounding sphere just fits the
        field of view (the vertical one; the horizontal one of a panel taller
        than wide, see ``aspect``), times ``margin``.
    yfov : float
        Vertical field of view in radians.
    margin : float
        Extra room around the bounding sphere when ``distance`` is None.
    up : str or (3,) float
        The model's up axis: ``"y"`` (default), ``"z"`` (scans and CAD models
        are often Z-up), ``"x"``, a negative axis, or a vector
        (:func:`up_frame`).  The image's vertical follows it.
    aspect : float
        Width / height of the panel; below 1 the sphere must fit the narrower
        horizontal field of view.

    Returns
    -------
    Camera
        With clip planes that enclose the bounding sphere.

    Examples
    --------
    >>> import numpy as np
    >>> cam = orbit(np.array([[-1., -1, -1], [1, 1, 1]]))
    >>> bool(cam.position[2] > 0)
    True
    >>> cam = orbit(np.array([[-1., -1, -1], [1, 1, 1]]), up="z")   # Z-up: the front view is from -y
    >>> bool(cam.position[1] < 0) and cam.up.tolist() == [0.0, 0.0, 1.0]
    True
    """
    center, radius = bounding_sphere(mesh)
    try:
        az_deg, el_deg = float(azimuth), float(elevation)
    except (TypeError, ValueError) as exc:
        raise ParameterError("azimuth and elevation are numbers of degrees") from exc
    if not (math.isfinite(az_deg) and math.isfinite(el_deg)):
        raise ParameterError(f"azimuth and elevation must be finite degrees, got {azimuth!r}, {elevation!r}")
    az, el = math.radians(az_deg), math.radians(el_deg)
    try:
        yfov_f = float(yfov)
        margin_f = float(margin)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"yfov and margin are numbers, got {yfov!r}, {margin!r}") from exc
    if not (0.0 < yfov_f < math.pi):
        raise ParameterError(f"yfov is in radians, in (0, pi); got {yfov!r}")
    if distance is None:
        margin_f = _positive(margin, "margin")
        aspect_f = _positive(aspect, "aspect (width / height)")
        half = 0.5 * yfov_f if aspect_f >= 1.0 else math.atan(aspect_f * math.tan(0.5 * yfov_f))
        distance = margin_f * radius / math.sin(half)
    distance = _positive(distance, "distance")
    if distance > MAX_DISTANCE_RATIO * radius:
        raise ParameterError(
            f"distance {distance:.3g} is {distance / radius:.3g} times the mesh's radius "
            f"({radius:.3g}): the mesh would be far smaller than a pixel. Give a distance "
            f"below {MAX_DISTANCE_RATIO:g} radii, or leave it out to frame the whole mesh")
    u, f, r = up_frame(up)
    ce, se, ca, sa = math.cos(el), math.sin(el), math.cos(az), math.sin(az)
    direction = (ce * sa) * r + se * u + (ce * ca) * f
    position = center + distance * direction
    cam_up = u
    if abs(float(np.dot(direction, u))) > 0.999:  # looking straight down/up: the front is up
        cam_up = -(sa * r + ca * f) * np.sign(float(np.dot(direction, u)))
    znear, zfar = clip_planes(position, center, radius)
    return Camera(position, center, cam_up, yfov_f, znear, zfar)


#: How much of the panel a still's object spans in its tighter direction (:func:`frame`).
FRAME_FILL = 0.86


def frame(mesh, azimuth: float = 0.0, elevation: float = 0.0, *, aspect: float = 1.0,
          fill: float = FRAME_FILL, yfov: float = DEFAULT_YFOV, up="y") -> Camera:
    """A camera from the :func:`orbit` direction that frames the mesh tightly.

    :func:`orbit` fits the bounding sphere, so the object fills about 60 % of
    the panel (and every azimuth of a turntable fits).  For a still, the
    camera is moved along the same viewing direction and sideways until the
    mesh's projection is centred and spans ``fill`` of the panel in its
    tighter direction (the other direction fits within ``fill``).

    Parameters
    ----------
    mesh : trimesh.Trimesh, (V, F) tuple or (n, 3) vertex array
    azimuth, elevation : float
        Degrees, as for :func:`orbit`.
    aspect : float
        Panel width / height.
    fill : float in (0, 1)
        Fraction of the panel the projection spans in its tighter direction.
    yfov : float
        Vertical field of view, radians.
    up : str or (3,) float
        As for :func:`orbit`.

    Returns
    -------
    Camera

    Examples
    --------
    >>> import numpy as np, trimesh
    >>> box = trimesh.creation.box((4.0, 1.0, 1.0))
    >>> cam = frame(box, 90, 0, aspect=1.0)           # a long box seen end-on
    >>> wide = orbit(box, 90, 0)
    >>> bool(np.linalg.norm(cam.position - cam.target) < np.linalg.norm(wide.position - wide.target))
    True
    """
    aspect = _positive(aspect, "aspect (width / height)")
    try:
        fill_f = float(fill)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"fill is a fraction of the panel in (0, 1), got {fill!r}") from exc
    if not (0.0 < fill_f < 1.0):
        raise ParameterError(f"fill is a fraction of the panel in (0, 1), got {fill!r}")
    fill = fill_f
    base = orbit(mesh, azimuth, elevation, yfov=yfov, up=up, aspect=aspect)
    center, radius = bounding_sphere(mesh)
    v = _vertices_of(mesh)
    if len(v) > 400_000:  # a fixed stride: the silhouette's extremes move by far less than a pixel
        v = v[:: -(-len(v) // 400_000)]
    pose = base.pose
    right, cup, back = pose[:3, 0], pose[:3, 1], pose[:3, 2]
    ty = math.tan(0.5 * base.yfov)
    tx = ty * aspect
    # coordinates relative to the centre, in units of the radius (scale-free)
    q = (v - center) / radius
    x, y, z = q @ right, q @ cup, q @ back  # z toward the camera
    off = np.zeros(2)  # sideways offset of the camera (radius units)
    dist = float(np.linalg.norm(base.position - center)) / radius
    for _ in range(6):
        xs, ys = x - off[0], y - off[1]
        # smallest distance that keeps every point inside +-fill (depth = dist - z)
        need = np.maximum(np.abs(xs) / (fill * tx), np.abs(ys) / (fill * ty)) + z
        dist = max(float(need.max()), float(z.max()) + 1e-3)
        depth = dist - z
        nx, ny = xs / (depth * tx), ys / (depth * ty)
        cx, cy = 0.5 * (nx.max() + nx.min()), 0.5 * (ny.max() + ny.min())
        if abs(cx) < 1e-4 and abs(cy) < 1e-4:
            break
        zc = dist - float(np.median(z))
        off += (cx * zc * tx, cy * zc * ty)
    target = center + radius * (off[0] * right + off[1] * cup)
    position = target + radius * dist * back
    znear, zfar = clip_planes(position, center, radius)
    return Camera(position, target, base.up, base.yfov, znear, zfar)


def as_camera(camera, mesh=None) -> Camera:
    """Turn what ``InkRenderer.render(camera=...)`` accepts into a :class:`Camera`.

    Parameters
    ----------
    camera : Camera, (4, 4) pose, (3,) position or None
        None → ``orbit(mesh)``; a pose keeps its orientation (clip planes from
        the mesh); a position looks at the mesh's centre.
    mesh : optional
        Needed for None, a pose or a position.
    """
    if isinstance(camera, Camera):
        return camera
    if camera is None:
        if mesh is None:
            raise ParameterError("no camera given and no mesh to frame")
        return orbit(mesh)
    try:
        arr = np.asarray(camera, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(
            f"camera must be an inkedu Camera, a (4, 4) pose or a (3,) position; got {camera!r}"
        ) from exc
    if arr.shape == (4, 4):
        if not np.all(np.isfinite(arr)):
            raise ParameterError("camera pose has NaN or infinite entries")
        pos = arr[:3, 3]
        fwd = -arr[:3, 2]
        if not safe_norm(fwd) > 0.0:
            raise ParameterError("camera pose has a zero z axis")
        fwd = fwd / safe_norm(fwd)
        up = arr[:3, 1]
        if mesh is not None:
            center, radius = bounding_sphere(mesh)
            dist = max(float(np.dot(center - pos, fwd)), radius * 1e-3)
            znear, zfar = clip_planes(pos, center, radius)
        else:
            dist, znear, zfar = 1.0, 0.01, 100.0
        return Camera(pos, pos + dist * fwd, up, DEFAULT_YFOV, znear, zfar)
    if arr.shape == (3,):
        if mesh is None:
            return look_at(arr, (0.0, 0.0, 0.0))
        center, radius = bounding_sphere(mesh)
        if not safe_norm(arr - center) > 1e-9 * radius:
            raise ParameterError("camera position is at the mesh's centre")
        znear, zfar = clip_planes(arr, center, radius)
        d = arr - center
        up = (0.0, 1.0, 0.0) if abs(d[1]) < 0.999 * safe_norm(d) else (0.0, 0.0, -1.0)
        return Camera(arr, center, up, DEFAULT_YFOV, znear, zfar)
    raise ParameterError(
        f"camera must be an inkedu Camera, a (4, 4) pose or a (3,) position; got shape {arr.shape}"
    )
