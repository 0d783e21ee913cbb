"""The ``inkedu`` command line: stills, comparison figures, turntables, benchmark.

::

    inkedu render MESH --mode radial --size 1024 --azimuth 30 --elevation 20 -o out.png
    inkedu render MESH --style paper --set stroke_width=0.3 -o paper.png
    inkedu compare MESH [MESH ...] --modes radial,mean,max -o fig.pdf
    inkedu breakdown MESH --mode radial -o passes.png
    inkedu ramps MESH --mode mean -o ramps.png
    inkedu turntable MESH --mode mean --frames 72 -o spin.gif      (or .mp4)
    inkedu bench [--meshes torus,rock_150k] [--modes radial,mean]
    inkedu batch models/ extra/*.obj -o drawings --modes radial,mean --views 8
    inkedu demo [-o out/demo_compare.png]
    inkedu doctor [--json]
    inkedu tutorials [DIR] [--force]       (the notebooks, default ./inkedu-tutorials)

``MESH`` is a mesh file (anything trimesh reads: OBJ, PLY, STL, OFF, GLB...)
or the name of a bundled mesh (``inkedu.data.names()``); an existing file
wins over a bundled name.  Every command has ``--help``.

Conventions:

* on success the path of the file written is printed on stdout (one line),
  so ``open "$(inkedu render torus -o t.png)"`` works;
* an existing output file is kept unless ``--force`` is given; missing
  output folders are created;
* errors print one line, ``inkedu: error: ...``, on stderr, and exit with
  status 2 for bad usage (unknown mode, bad option value, unsupported
  suffix) or 1 for a failure at run time (unreadable mesh, no OpenGL,
  existing or unwritable output);  ``--debug`` shows the full traceback;
* long work (turntables, many panels, loading, curvature and smoothing of
  big meshes) shows a progress bar on stderr; ``--quiet`` hides all of them;
* outputs are written atomically (a temporary file beside the target,
  then renamed): Ctrl-C (exit 130) or SIGTERM (exit 143) leaves either the
  old file or the new one, never a partial file.

Examples
--------
>>> from inkedu.cli import main
>>> main(["render", "torus", "--mode", "mean", "-o", "torus.png"])  # doctest: +SKIP
torus.png
0
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import signal
import sys
from pathlib import Path

from . import _progress as _bars
from . import modes as _modes
from .errors import InkeduError, ParameterError

__all__ = ["main", "build_parser"]


#: Default output of ``inkedu demo`` (used by ``make demo``).
DEMO_OUTPUT = Path("out") / "demo_compare.png"
DEMO_MESH = "vase"
#: The hero figure of ``inkedu demo`` (beside its output): these meshes in these styles.
DEMO_HERO_MESHES = ("mountain", "rock", "vase")
DEMO_HERO_STYLES = ("paper", "line", "wash")

EXIT_OK, EXIT_RUNTIME, EXIT_USAGE, EXIT_INTERRUPTED, EXIT_TERMINATED = 0, 1, 2, 130, 143


class _Terminated(BaseException):
    """Raised by the SIGTERM handler of :func:`main`: unwinds through every ``finally``."""


def _on_sigterm(signum, frame):
    raise _Terminated()


@contextlib.contextmanager
def _sigterm_unwinds():
    """While the block runs, SIGTERM raises :class:`_Terminated` (main thread only).

    Python's default for SIGTERM is to die on the spot, which would leave the
    temporary file of a save behind; raising instead runs the ``finally``
    blocks (and :mod:`inkedu.io`'s clean-up) before ``main`` returns 143.
    """
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except (ValueError, OSError, AttributeError):  # not the main thread / no SIGTERM here
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


class CLIError(InkeduError):
    """A run-time failure the CLI reports in one line (exit status 1)."""


class _Parser(argparse.ArgumentParser):
    """argparse, but errors are one line: ``inkedu: error: ...`` and exit 2."""

    def error(self, message):  # noqa: D401 - argparse API
        hint = f" (see '{self.prog} --help')"
        self.exit(EXIT_USAGE, f"inkedu: error: {_one_line(message)}{hint}\n")


def _one_line(text) -> str:
    return " ".join(str(text).split())


# --------------------------------------------------------------------------
# argument types
# --------------------------------------------------------------------------
def _size(text: str):
    t = text.lower().replace("×", "x")
    try:
        if "x" in t:
            w, h = (int(s) for s in t.split("x", 1))
        else:
            w = h = int(t)
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must be N or WxH pixels, got {text!r}") from None
    if not (1 <= w <= 8192 and 1 <= h <= 8192):
        raise argparse.ArgumentTypeError(f"size must be between 1 and 8192 pixels, got {text!r}")
    return w if w == h else (w, h)


def _int_in(lo, hi, what):
    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be a whole number, got {text!r}") from None
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"{what} must be between {lo} and {hi}, got {v}")
        return v

    return parse


def _float(what, positive=False):
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be a number, got {text!r}") from None
        if v != v or v in (float("inf"), float("-inf")):
            raise argparse.ArgumentTypeError(f"{what} must be finite, got {text!r}")
        if positive and v <= 0:
            raise argparse.ArgumentTypeError(f"{what} must be positive, got {text!r}")
        return v

    return parse


def _fraction(what):
    def parse(text):
        v = _float(what)(text)
        if not 0.0 <= v <= 1.0:
            raise argparse.ArgumentTypeError(f"{what} must lie in [0, 1], got {text!r}")
        return v

    return parse


def _mode(text: str) -> str:
    t = text.strip().lower()
    if t not in _modes.NAMES:
        raise argparse.ArgumentTypeError(f"unknown mode {text!r}; choose from {', '.join(_modes.NAMES)}")
    return t


def _mode_list(text: str) -> list[str]:
    items = [s.strip().lower() for s in text.split(",") if s.strip()]
    if not items:
        raise argparse.ArgumentTypeError("give at least one mode, e.g. radial,mean,max")
    if items == ["all"]:
        return list(_modes.NAMES)
    bad = [s for s in items if s not in _modes.NAMES]
    if bad:
        raise argparse.ArgumentTypeError(
            f"unknown mode {bad[0]!r}; choose from {', '.join(_modes.NAMES)} (or 'all')")
    return items


def _style_list(text: str) -> list[str]:
    items = [s.strip() for s in text.split(",") if s.strip()]
    if not items:
        raise argparse.ArgumentTypeError("give at least one style, e.g. paper,line,wash")
    for s in items:
        _style_name(s)
    return items


def _name_list(text: str) -> list[str]:
    items = [s.strip() for s in text.split(",") if s.strip()]
    if not items:
        raise argparse.ArgumentTypeError("give at least one mesh")
    return items


def _up(text: str):
    """``--up``: an axis name (y, z, x, -y, -z, -x) or X,Y,Z."""
    from .camera import up_frame

    t = text.strip().lower()
    value = t if not any(c.isdigit() for c in t) else tuple(p for p in t.replace(";", ",").split(","))
    try:
        if isinstance(value, tuple):
            value = tuple(float(p) for p in value)
        up_frame(value)
    except (ValueError, ParameterError):
        raise argparse.ArgumentTypeError(
            f"--up is y, z, x (or -y, -z, -x) or three numbers X,Y,Z; got {text!r}") from None
    return value


def _view(text: str):
    parts = [p for p in text.replace(";", ",").split(",") if p.strip()]
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        vals = []
    if len(vals) not in (2, 3) or any(v != v for v in vals) or (len(vals) == 3 and vals[2] <= 0):
        raise argparse.ArgumentTypeError(
            f"a view is AZIMUTH,ELEVATION[,DISTANCE] in degrees, e.g. 30,20; got {text!r}")
    return tuple(vals)


def _set_item(text: str):
    """``--set KEY=VALUE``: a style field and its value, typed by the field (InkStyle.parse_value)."""
    from .style import InkStyle

    key, sep, value = text.partition("=")
    key = key.strip().replace("-", "_")
    if not sep or not key.isidentifier():
        raise argparse.ArgumentTypeError(f"a style setting is FIELD=VALUE, e.g. gain=2.5; got {text!r}")
    try:
        return key, InkStyle.parse_value(key, value)
    except ParameterError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _style_name(text: str):
    """``--style NAME``: a preset name or a style file written by InkStyle.save."""
    from .style import InkStyle

    if "=" in text:
        raise argparse.ArgumentTypeError(
            f"--style takes a preset name ({', '.join(InkStyle.presets())}) or a style file; "
            f"to change one field use --set {text}")
    if text in InkStyle.presets():
        return text
    if text.lower().endswith(".json"):
        return Path(text)
    try:
        InkStyle.preset(text)
    except ParameterError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


# --------------------------------------------------------------------------
# the parser
# --------------------------------------------------------------------------
_EPILOG = ("MESH is a mesh file (OBJ, PLY, STL, OFF, GLB, ...) or a bundled mesh name "
           "(sphere, torus, ellipsoid, vase, rock, mountain, rock_150k). "
           "Exit status: 0 ok, 1 run-time error, 2 usage error.")


def _common(p, *, sub: bool):
    d = argparse.SUPPRESS if sub else False
    p.add_argument("--debug", action="store_true", default=d,
                   help="show the full traceback when something fails")
    p.add_argument("-q", "--quiet", action="store_true", default=d, help="no progress bars")


def _output(p, default=None, what="output file"):
    p.add_argument("-o", "--output", type=Path, default=default, required=default is None,
                   metavar="PATH", help=what)
    p.add_argument("-f", "--force", action="store_true", help="overwrite an existing output file")


def _look(p, *, modes_default="radial", single_mode=True, size_default=512):
    if single_mode:
        p.add_argument("-m", "--mode", type=_mode, default=modes_default, metavar="MODE",
                       help=f"one of {', '.join(_modes.NAMES)} (default: {modes_default})")
    p.add_argument("-s", "--size", type=_size, default=size_default, metavar="N|WxH",
                   help=f"image (panel) size in pixels (default: {size_default})")
    st = p.add_argument_group("style (see InkStyle: every field has a default, a range and an origin)")
    st.add_argument("--style", type=_style_name, default=None, metavar="NAME",
                    help="a preset (paper, line, wash, ...) or a style file saved by InkStyle.save "
                         "(default: line)")
    st.add_argument("--set", dest="set", type=_set_item, action="append", default=[],
                    metavar="FIELD=VALUE", help="change one style field (repeatable), e.g. --set gain=2")
    g = p.add_argument_group("ink ramp (shortcuts for style fields)")
    g.add_argument("--filter", choices=("linear", "nearest"), default=None,
                   help="texture filter: linear = soft strokes (GL_LINEAR), nearest = hard bands")
    g.add_argument("--stroke-width", type=_fraction("--stroke-width"), default=None, metavar="W",
                   help="width of the black band of the ramp, in [0, 1]")
    g.add_argument("--softness", type=_fraction("--softness"), default=None, metavar="S",
                   help="width of the ink-to-paper transition, in [0, 1]")
    g.add_argument("--ramp-image", type=Path, default=None, metavar="PATH",
                   help="use a greyscale image as the ink ramp texture")
    q = p.add_argument_group("quality and style")
    q.add_argument("--supersample", type=_int_in(1, 8, "--supersample"), default=1, metavar="K",
                   help="render K times larger and average down (default: 1)")
    q.add_argument("--no-antialias", dest="antialias", action="store_false",
                   help="turn multisampling off")


def _orbit_args(p, *, azimuth=True):
    if azimuth:
        p.add_argument("--azimuth", type=_float("--azimuth"), default=30.0, metavar="DEG",
                       help="camera azimuth about the vertical axis, degrees (default: 30)")
    p.add_argument("--elevation", type=_float("--elevation"), default=20.0, metavar="DEG",
                   help="camera elevation, degrees (default: 20)")
    p.add_argument("--distance", type=_float("--distance", positive=True), default=None,
                   metavar="D", help="camera distance (default: frame the whole mesh)")
    _up_arg(p)


def _up_arg(p):
    p.add_argument("--up", type=_up, default="y", metavar="AXIS",
                   help="the model's up axis: y (default), z (most scans and CAD models), x, "
                        "-y, -z, -x, or X,Y,Z")


def build_parser() -> argparse.ArgumentParser:
    """The ``inkedu`` argument parser (subcommands render, compare, ...)."""
    from . import __version__

    parser = _Parser(
        prog="inkedu",
        description="Ink-wash (shuimo) rendering of 3D meshes by two-pass 2D texture mapping.",
        epilog=_EPILOG,
    )
    parser.add_argument("--version", action="version", version=f"inkedu {__version__}")
    _common(parser, sub=False)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("render", help="render one still image", epilog=_EPILOG,
                       description="Render one antialiased still of MESH in one mode.")
    p.add_argument("mesh", metavar="MESH", help="mesh file or bundled mesh name")
    _look(p, size_default=1024)
    _orbit_args(p)
    p.add_argument("--passes", choices=("both", "pass1", "pass2"), default=None,
                   help="draw only pass 1 (silhouettes), only pass 2 (features), or both")
    _output(p, what="image file: .png, .jpg, .tif, .bmp or .webp")
    _common(p, sub=True)

    p = sub.add_parser("compare", help="a figure of meshes x modes, side by side", epilog=_EPILOG,
                       description="A paper-style comparison figure: rows = meshes (or views), "
                                   "columns = modes, captioned with mode, filter and frame time.")
    p.add_argument("mesh", metavar="MESH", nargs="+", help="mesh files or bundled names")
    p.add_argument("--modes", type=_mode_list, default=list(_modes.CURVATURE_NAMES),
                   metavar="M1,M2,...", help="columns, comma separated, or 'all' "
                                             f"(default: {','.join(_modes.CURVATURE_NAMES)})")
    _look(p, single_mode=False, size_default=384)
    p.add_argument("--view", type=_view, action="append", default=None, metavar="AZ,EL[,D]",
                   help="a camera view, repeatable: one row per view (default: 30,20)")
    p.add_argument("--styles", type=_style_list, default=None, metavar="S1,S2,...",
                   help="columns of styles (presets, e.g. paper,line,wash) for each mode, instead of --style")
    _up_arg(p)
    p.add_argument("--title", default=None, help="a title line above the grid")
    p.add_argument("--dpi", type=_float("--dpi", positive=True), default=None,
                   help="dots per inch (default: 100, one image pixel per figure pixel)")
    _output(p, what="figure file: .png, .pdf or .svg")
    _common(p, sub=True)

    p = sub.add_parser("breakdown", help="pass 1, pass 2 and the combined image", epilog=_EPILOG,
                       description="Show the two passes of one mode and their product.")
    p.add_argument("mesh", metavar="MESH", help="mesh file or bundled mesh name")
    _look(p, size_default=384)
    _orbit_args(p)
    p.add_argument("--dpi", type=_float("--dpi", positive=True), default=None, help="dots per inch")
    _output(p, what="figure file: .png, .pdf or .svg")
    _common(p, sub=True)

    p = sub.add_parser("ramps", help="a gallery of ink ramps and the images they give",
                       epilog=_EPILOG, description="Ink ramps (textures) beside the images they give.")
    p.add_argument("mesh", metavar="MESH", nargs="?", default="vase",
                   help="mesh file or bundled mesh name (default: vase)")
    p.add_argument("-m", "--mode", type=_mode, default="mean", metavar="MODE",
                   help="mode every ramp is rendered with (default: mean)")
    p.add_argument("-s", "--size", type=_size, default=256, metavar="N|WxH", help="panel size")
    _orbit_args(p)
    p.add_argument("--supersample", type=_int_in(1, 8, "--supersample"), default=1, metavar="K")
    p.add_argument("--no-antialias", dest="antialias", action="store_false")
    p.add_argument("--dpi", type=_float("--dpi", positive=True), default=None, help="dots per inch")
    _output(p, what="figure file: .png, .pdf or .svg")
    _common(p, sub=True)

    p = sub.add_parser("turntable", help="an animation of a full turn (GIF or MP4)", epilog=_EPILOG,
                       description="Orbit the camera once around MESH and write an animation. "
                                   "MP4 needs the imageio-ffmpeg package.")
    p.add_argument("mesh", metavar="MESH", help="mesh file or bundled mesh name")
    _look(p, modes_default="mean", size_default=512)
    p.add_argument("--frames", type=_int_in(1, 10000, "--frames"), default=72, metavar="N",
                   help="frames for one full turn (default: 72)")
    p.add_argument("--fps", type=_float("--fps", positive=True), default=24.0,
                   help="frames per second (default: 24)")
    _orbit_args(p, azimuth=False)
    p.add_argument("--start-azimuth", type=_float("--start-azimuth"), default=0.0, metavar="DEG",
                   help="azimuth of the first frame (default: 0)")
    _output(p, what="animation file: .gif or .mp4")
    _common(p, sub=True)

    p = sub.add_parser("bench", help="print the renderer's frames-per-second table", epilog=_EPILOG,
                       description="Time the renderer on this machine for meshes x modes "
                                   "(camera orbiting, read-back included).")
    p.add_argument("--meshes", type=_name_list, default=None, metavar="A,B,...",
                   help="mesh files or bundled names (default: torus,rock,rock_150k)")
    p.add_argument("--modes", type=_mode_list, default=None, metavar="M1,M2,...",
                   help="modes, comma separated, or 'all' (default: all)")
    p.add_argument("-s", "--size", type=_size, default=512, metavar="N|WxH", help="viewport size")
    p.add_argument("--frames", type=_int_in(1, 100000, "--frames"), default=30, metavar="N",
                   help="timed frames per row (default: 30)")
    p.add_argument("--json", action="store_true", help="print the rows as JSON instead of a table")
    _common(p, sub=True)

    _batch_parser(sub)

    p = sub.add_parser("demo", help="the main demo: a bundled mesh in every mode", epilog=_EPILOG,
                       description=f"Render a bundled mesh ({DEMO_MESH}) in every mode into one "
                                   f"comparison figure (default {DEMO_OUTPUT}), and the hero figure "
                                   f"({', '.join(DEMO_HERO_MESHES)} in the {', '.join(DEMO_HERO_STYLES)} styles) "
                                   "beside it as <name>_styles.png; print both paths.")
    p.add_argument("--mesh", default=DEMO_MESH, help=f"mesh file or bundled name (default: {DEMO_MESH})")
    p.add_argument("-s", "--size", type=_size, default=320, metavar="N|WxH", help="panel size")
    _output(p, default=DEMO_OUTPUT, what=f"figure file (default: {DEMO_OUTPUT})")
    _common(p, sub=True)

    p = sub.add_parser("doctor", help="what inkedu finds here: platform, OpenGL backends, viewer",
                       description="Report the platform, Python, the OpenGL backends found (and why "
                                   "others failed), the GL renderer and version, a test render and "
                                   "whether the browser viewer can be used; paste it when asking "
                                   "for help. Exit status 0 when a backend works, 1 otherwise.")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    _common(p, sub=True)
    _add_tutorials(sub)
    return parser


def _batch_parser(sub):
    """``inkedu batch``: many meshes x views x modes x styles on dask (see inkedu.batch)."""
    p = sub.add_parser(
        "batch", help="render a collection of meshes on all cores or a dask cluster", epilog=_EPILOG,
        description="Render every mesh x style x mode x view to OUTDIR/<mesh>/<style>_<mode>_az<A>_el<E>.png "
                    "with a manifest (one row per image). A rerun skips what the manifest has and "
                    "redoes what failed. Exit status: 0 all images ok, 1 some failed, 2 usage error.")
    p.add_argument("inputs", metavar="INPUT", nargs="+",
                   help="mesh files, folders (searched recursively), globs or bundled mesh names")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="OUTDIR", help="output folder")
    p.add_argument("--modes", type=_mode_list, default=["radial"], metavar="M1,M2,...",
                   help="modes, comma separated, or 'all' (default: radial)")
    p.add_argument("--styles", type=_name_list, default=["line"], metavar="S1,S2,...",
                   help="styles, comma separated (default: line)")
    v = p.add_mutually_exclusive_group()
    v.add_argument("--views", type=_int_in(1, 3600, "--views"), default=None, metavar="N",
                   help="N azimuths evenly spaced from 30 degrees, at elevation 20")
    v.add_argument("--view", type=_view, action="append", default=None, metavar="AZ,EL[,D]",
                   help="a camera view, repeatable (default: 30,20)")
    p.add_argument("-s", "--size", type=_size, default=512, metavar="N|WxH",
                   help="image size in pixels (default: 512)")
    w = p.add_mutually_exclusive_group()
    w.add_argument("--workers", type=_int_in(1, 4096, "--workers"), default=None, metavar="N",
                   help="worker processes of the local cluster (default: one per core)")
    w.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="use the running dask cluster at ADDRESS (tcp://host:port)")
    _up_arg(p)
    p.add_argument("--manifest", choices=("auto", "csv", "parquet"), default="auto",
                   help="manifest format (default: parquet when pyarrow is installed, else csv)")
    p.add_argument("-f", "--force", action="store_true",
                   help="render every image again, even those the manifest has")
    _common(p, sub=True)


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------
def _check_output(path: Path, suffixes, force: bool, what: str) -> Path:
    """Refuse a bad suffix, an existing file (without --force) or an unwritable folder.

    Has no side effect; :func:`_prepare_output` creates missing folders.
    """
    from .figures import format_for

    path = Path(path).expanduser()
    format_for(path, suffixes, what)
    suffix = path.suffix.lower()
    if path.is_dir():
        raise CLIError(f"{path} is a folder; give a file name such as {path / ('out' + suffix)}")
    if path.exists() and not force:
        raise CLIError(f"{path} exists; use --force to overwrite it")
    if path.exists() and not os.access(path, os.W_OK):
        raise CLIError(f"cannot overwrite {path}: permission denied")
    parent = path.parent if str(path.parent) else Path(".")
    probe = parent
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise CLIError(f"cannot write {path}: {probe} is a file, not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise CLIError(f"cannot write {path}: the folder {probe} is not writable")
    return path


def _prepare_output(path: Path) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CLIError(f"cannot create the folder {path.parent}: {exc.strerror or exc}") from None


def _style(args):
    """The InkStyle the options describe: --style, then the shortcuts, then --set (last wins)."""
    from .style import InkStyle

    name = getattr(args, "style", None)
    if isinstance(name, Path):
        style = InkStyle.load(name)
    else:
        style = InkStyle.coerce(name)
    changes = {}
    for opt in ("filter", "stroke_width", "softness", "passes"):
        value = getattr(args, opt, None)
        if value is not None:
            changes[opt] = value
    changes.update(dict(getattr(args, "set", None) or []))
    ramp_image = getattr(args, "ramp_image", None)
    if ramp_image is not None:
        from .ramp import InkRamp

        if not Path(ramp_image).is_file():
            raise CLIError(f"ramp image not found: {ramp_image}")
        changes["ramp1"] = InkRamp.from_image(ramp_image, filter=getattr(args, "filter", None) or "linear")
    return style.replace(**changes)


def _progress(args):
    return False if args.quiet else None


def _done(path: Path) -> int:
    """Print the path written (the file is complete by now), whatever stdout can encode."""
    text = os.fspath(path)
    enc = getattr(sys.stdout, "encoding", None) or "utf-8"
    try:
        text.encode(enc)
    except (UnicodeEncodeError, LookupError):  # e.g. PYTHONIOENCODING=ascii, a non-ASCII name
        text = text.encode(enc if enc else "ascii", errors="backslashreplace").decode(enc, errors="replace")
    except UnicodeError:  # pragma: no cover - exotic codecs
        text = ascii(text)[1:-1]
    try:
        print(text)
    except UnicodeError:  # pragma: no cover - a stream that still refuses
        print(ascii(text)[1:-1])
    return EXIT_OK


# --------------------------------------------------------------------------
# commands
# --------------------------------------------------------------------------
def _cmd_render(args) -> int:
    from . import figures

    out = _check_output(args.output, figures.IMAGE_FORMATS, args.force, "an image")
    style = _style(args)
    mesh, _ = figures.resolve_mesh(args.mesh)
    img, _ms = figures.still(mesh, args.mode, (args.azimuth, args.elevation, args.distance)
                             if args.distance else (args.azimuth, args.elevation),
                             size=args.size, style=style, supersample=args.supersample,
                             antialias=args.antialias, warmup=False, up=args.up)
    _prepare_output(out)
    figures.save_image(img, out)
    return _done(out)


def _save_figure(fig, out, dpi):
    from . import figures

    _prepare_output(out)
    figures.save(fig, out, dpi=dpi)
    return _done(out)


def _cmd_compare(args) -> int:
    from . import figures

    out = _check_output(args.output, figures.FIGURE_FORMATS, args.force, "a figure")
    fig = figures.compare(args.mesh, modes=args.modes, views=args.view, style=_style(args), size=args.size,
                          supersample=args.supersample, antialias=args.antialias, title=args.title,
                          progress=_progress(args), up=args.up, styles=args.styles)
    return _save_figure(fig, out, args.dpi)


def _cmd_breakdown(args) -> int:
    from . import figures

    out = _check_output(args.output, figures.FIGURE_FORMATS, args.force, "a figure")
    if not _modes.get(args.mode).needs_curvature:
        raise ParameterError(f"mode {args.mode} has a single pass; use one of {', '.join(_modes.CURVATURE_NAMES)}")
    view = (args.azimuth, args.elevation) + ((args.distance,) if args.distance else ())
    fig = figures.breakdown(args.mesh, args.mode, view, _style(args), args.size,
                            supersample=args.supersample, antialias=args.antialias, up=args.up)
    return _save_figure(fig, out, args.dpi)


def _cmd_ramps(args) -> int:
    from . import figures

    out = _check_output(args.output, figures.FIGURE_FORMATS, args.force, "a figure")
    view = (args.azimuth, args.elevation) + ((args.distance,) if args.distance else ())
    fig = figures.ramp_gallery(args.mesh, None, args.mode, view, args.size,
                               supersample=args.supersample, antialias=args.antialias,
                               progress=_progress(args), up=args.up)
    return _save_figure(fig, out, args.dpi)


def _cmd_turntable(args) -> int:
    from . import figures

    out = _check_output(args.output, figures.ANIMATION_FORMATS, args.force, "an animation")
    figures.animation_format(out)  # mp4 without imageio-ffmpeg: say so before rendering
    style = _style(args)
    mesh, _ = figures.resolve_mesh(args.mesh)
    frames = figures.turntable_frames(mesh, args.mode, args.frames, size=args.size,
                                      elevation=args.elevation, start_azimuth=args.start_azimuth,
                                      distance=args.distance, style=style, supersample=args.supersample,
                                      antialias=args.antialias, progress=not args.quiet, up=args.up)
    _prepare_output(out)
    try:  # atomic: a temporary file beside ``out``, removed on any failure or signal
        figures.write_animation(out, frames, args.fps)
    finally:
        frames.close()
    return _done(out)


def _cmd_bench(args) -> int:
    from . import benchmark

    meshes = args.meshes or list(benchmark.DEFAULT_MESHES)
    rows = benchmark.fps_table(meshes=meshes, modes=args.modes, size=args.size, frames=args.frames,
                               progress=not args.quiet)
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        benchmark.print_table(rows)
    return EXIT_OK


def _cmd_batch(args) -> int:
    from . import batch

    result = batch.render_collection(
        args.inputs, args.output, modes=args.modes, styles=args.styles,
        views=args.views if args.views is not None else args.view, size=args.size, up=args.up,
        workers=args.workers, scheduler=args.scheduler, force=args.force,
        progress=_progress(args), manifest=args.manifest)
    for line in result.summary().splitlines():
        print(f"inkedu batch: {line}", file=sys.stderr)
    print(os.fspath(result.manifest))
    return EXIT_RUNTIME if result.failed else EXIT_OK


def _cmd_demo(args) -> int:
    from . import figures

    out = _check_output(args.output, figures.FIGURE_FORMATS, args.force, "a figure")
    hero = _check_output(out.with_name(f"{out.stem.removesuffix('_compare')}_styles{out.suffix}"),
                         figures.FIGURE_FORMATS, args.force, "a figure")
    fig = figures.compare(args.mesh, modes=list(_modes.NAMES), size=args.size,
                          title=f"inkedu · {Path(str(args.mesh)).stem} in every mode",
                          progress=_progress(args))
    _save_figure(fig, out, None)
    fig = figures.compare(list(DEMO_HERO_MESHES), modes=["radial"], styles=list(DEMO_HERO_STYLES),
                          size=args.size, title="inkedu · the paper's method, pen and ink, ink wash",
                          progress=_progress(args))
    return _save_figure(fig, hero, None)


def _cmd_doctor(args) -> int:
    from . import doctor

    return doctor.run(as_json=args.json)
# ---- inkedu tutorials: copy the notebook series (self-contained; the work is inkedu.teaching.copy_tutorials)
def _add_tutorials(sub):
    from .teaching import DEFAULT_TUTORIALS_DIR

    p = sub.add_parser("tutorials", help="copy the tutorial notebooks into a folder", epilog=_EPILOG,
                       description="Copy the tutorial series (notebooks, their .py sources, README) into DIR "
                                   f"(default ./{DEFAULT_TUTORIALS_DIR}) and print the folder; open it with "
                                   "'jupyter lab DIR'. Files already there are kept unless --force is given.")
    p.add_argument("dir", metavar="DIR", nargs="?", default=None,
                   help=f"destination folder (default: ./{DEFAULT_TUTORIALS_DIR})")
    p.add_argument("-f", "--force", action="store_true", help="overwrite notebooks already in DIR")
    _common(p, sub=True)


def _cmd_tutorials(args) -> int:
    from .teaching import DEFAULT_TUTORIALS_DIR, copy_tutorials

    written = copy_tutorials(args.dir, force=args.force)
    print(Path(args.dir or DEFAULT_TUTORIALS_DIR))
    if not getattr(args, "quiet", False):
        print(f"inkedu: copied {len(written)} files; open them with: jupyter lab "
              f"{args.dir or DEFAULT_TUTORIALS_DIR}", file=sys.stderr)
    return EXIT_OK


_COMMANDS = {
    "render": _cmd_render, "compare": _cmd_compare, "breakdown": _cmd_breakdown,
    "ramps": _cmd_ramps, "turntable": _cmd_turntable, "bench": _cmd_bench, "batch": _cmd_batch,
    "demo": _cmd_demo, "doctor": _cmd_doctor, "tutorials": _cmd_tutorials,
}


def _error(message, code) -> int:
    print(f"inkedu: error: {_one_line(message)}", file=sys.stderr)
    return code


def main(argv=None) -> int:
    """Run the ``inkedu`` command line.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 success, 1 run-time error, 2 usage error, 130
        interrupted (Ctrl-C), 143 terminated (SIGTERM). Errors are printed as
        one line on stderr.

    Notes
    -----
    While a command runs, SIGTERM is turned into a clean exit (status 143)
    that runs every clean-up: an output being written is either complete
    or absent, never a partial file (see :mod:`inkedu.io`).  With
    ``--quiet`` no progress bar is drawn, including those of steps the
    command does not call directly (curvature computed by the renderer).
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, usage errors
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    if not args.command:
        return _error("choose a command: " + ", ".join(_COMMANDS) + " (see 'inkedu --help')", EXIT_USAGE)
    debug = bool(getattr(args, "debug", False))
    quiet = bool(getattr(args, "quiet", False))
    try:
        with _sigterm_unwinds(), (_bars.silenced() if quiet else contextlib.nullcontext()):
            return _COMMANDS[args.command](args)
    except KeyboardInterrupt:
        if debug:
            raise
        print("inkedu: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except _Terminated:
        if debug:
            raise
        print("inkedu: terminated (SIGTERM); no partial output left", file=sys.stderr)
        return EXIT_TERMINATED
    except ParameterError as exc:
        if debug:
            raise
        return _error(exc, EXIT_USAGE)
    except InkeduError as exc:
        if debug:
            raise
        return _error(exc, EXIT_RUNTIME)
    except OSError as exc:
        if debug:
            raise
        what = exc.strerror or str(exc)
        where = f": {exc.filename}" if getattr(exc, "filename", None) else ""
        return _error(f"{what}{where}", EXIT_RUNTIME)
    except MemoryError:
        if debug:
            raise
        return _error("out of memory; try a smaller --size or fewer frames", EXIT_RUNTIME)
    except Exception as exc:  # noqa: BLE001 - the promise: no traceback without --debug
        if debug:
            raise
        return _error(f"internal error ({type(exc).__name__}: {exc}); rerun with --debug "
                      "for the traceback and report it", EXIT_RUNTIME)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
