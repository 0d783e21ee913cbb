"""Harness for the JupyterLab-in-Chromium tests (``tests/test_browser.py``).

Three pieces, each a context manager that always cleans up, also when the
test fails:

* :func:`jupyterlab_server` starts ``python -m jupyter lab`` (the venv's
  interpreter, so the ``python3`` kernel is the venv's too) on a free
  localhost port with a random token, in its own process group, with a
  temporary root directory and temporary settings/workspaces/config/runtime
  directories; on exit the whole process group (server and kernels) is
  terminated, then killed.
* :func:`chromium` launches Debian's Chromium (``/usr/bin/chromium``) headless
  through Playwright with a fresh user-data directory and the flags this
  closed network needs.
* :class:`LabNotebook` drives one notebook tab: open it, wait until its
  kernel is really connected and idle, run all cells, collect error outputs,
  find widgets by DOM class, fetch and decode the images they show, drag
  things with the mouse, count frames, save screenshots.

Environment knobs (all optional):

``INKEDU_CHROMIUM``            path of the Chromium binary (default ``/usr/bin/chromium``)
``INKEDU_BROWSER_TIMEOUT``     multiplier for every timeout (default 1; the CI box is slow)
``INKEDU_BROWSER_ARTIFACTS``   where screenshots go (default ``artifacts/browser``)
``INKEDU_BROWSER_HEADED``      ``1`` shows the browser (needs a display; debugging only)
``INKEDU_BROWSER_COMMS_OVER_SUBSHELLS``  JupyterLab's ``commsOverSubshells`` (diagnosis only;
                               default: JupyterLab's own, ``perCommTarget``)
"""

from __future__ import annotations

import base64
import contextlib
import ctypes
import io
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CHROMIUM = os.environ.get("INKEDU_CHROMIUM", "/usr/bin/chromium")
ARTIFACTS = Path(os.environ.get("INKEDU_BROWSER_ARTIFACTS", REPO / "artifacts" / "browser"))
TIMEOUT_SCALE = float(os.environ.get("INKEDU_BROWSER_TIMEOUT", "1") or 1)

#: Flags Chromium needs on this closed network (the user-data dir is added per launch).
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
)

INSTALL_HINT = (
    "The browser tests need Debian's Chromium at {path} and Playwright for Python in the venv. "
    "`make test` (what `.ci/run` and the README's test command run) installs both: "
    "`tools/sysdeps.sh browser` (apt-get install chromium) and `pip install -e '.[test]'` (playwright). "
    "Playwright's own browser download (`playwright install`) is not used and not needed."
)

#: JupyterLab user settings written into the temporary settings directory.
LAB_SETTINGS = {
    # No news / update toasts (they would try the network and cover the page).
    "@jupyterlab/apputils-extension/notification": {"checkForUpdates": False, "fetchNews": "false"},
    # Render every cell: windowed notebooks detach off-screen cells (and their widgets).
    "@jupyterlab/notebook-extension/tracker": {"windowingMode": "none"},
    # Never autosave into the (temporary) copies while the test runs; no save dialogs.
    "@jupyterlab/docmanager-extension/plugin": {"autosave": False},
}


def timeout(seconds: float) -> float:
    """A timeout in seconds, scaled by ``INKEDU_BROWSER_TIMEOUT``."""
    return seconds * TIMEOUT_SCALE


class HarnessError(AssertionError):
    """Something in the browser/server harness went wrong (a test failure, not an error)."""


# --------------------------------------------------------------------------- prerequisites


def require_browser_stack() -> None:
    """Fail (not skip) with an install hint when Chromium or Playwright is missing."""
    import pytest

    if not (os.path.isfile(CHROMIUM) and os.access(CHROMIUM, os.X_OK)):
        pytest.fail(INSTALL_HINT.format(path=CHROMIUM) + f" Missing: {CHROMIUM}.", pytrace=False)
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError as exc:  # pragma: no cover - depends on the environment
        pytest.fail(INSTALL_HINT.format(path=CHROMIUM) + f" Missing: playwright ({exc}).", pytrace=False)


# --------------------------------------------------------------------------- JupyterLab server


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _die_with_parent() -> None:  # pragma: no cover - runs in the child
    """preexec_fn: own process group, and SIGTERM when the test process dies (Linux)."""
    os.setpgrp()
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except OSError:
        pass


@dataclass
class LabServer:
    port: int
    token: str
    root: Path
    log_path: Path
    proc: subprocess.Popen
    base_url: str = field(init=False)

    def __post_init__(self) -> None:
        self.base_url = f"http://127.0.0.1:{self.port}"

    def url(self, path: str, **query: str) -> str:
        q = "&".join(["reset"] + [f"{k}={v}" for k, v in query.items()] + [f"token={self.token}"])
        return f"{self.base_url}/{path.lstrip('/')}?{q}"

    def api(self, path: str, timeout_s: float = 5.0):
        req = urllib.request.Request(
            f"{self.base_url}/api/{path.lstrip('/')}",
            headers={"Authorization": f"token {self.token}"},
        )
        with urllib.request.urlopen(req, timeout=timeout_s) as resp:
            return json.loads(resp.read().decode())

    def shutdown_kernels(self) -> None:
        """Stop every kernel of this server (frees the CPU between tests)."""
        with contextlib.suppress(Exception):
            for k in self.api("kernels"):
                req = urllib.request.Request(
                    f"{self.base_url}/api/kernels/{k['id']}", method="DELETE",
                    headers={"Authorization": f"token {self.token}"},
                )
                with contextlib.suppress(Exception):
                    urllib.request.urlopen(req, timeout=10).close()

    def log_tail(self, n: int = 60) -> str:
        try:
            lines = self.log_path.read_text(errors="replace").splitlines()
        except OSError:
            return "(no server log)"
        return "\n".join(lines[-n:])


def lab_settings() -> dict:
    """:data:`LAB_SETTINGS`, plus ``INKEDU_BROWSER_COMMS_OVER_SUBSHELLS`` when set.

    JupyterLab 4.6 sends widget comm messages to kernel subshells by default
    (``perCommTarget``): widget callbacks then run in a subshell *thread*, not in the
    kernel's main thread.  The tests keep that default (users get it); the variable
    (``disabled`` / ``perComm`` / ``perCommTarget``) is for diagnosing thread problems.
    """
    settings = {k: dict(v) for k, v in LAB_SETTINGS.items()}
    mode = os.environ.get("INKEDU_BROWSER_COMMS_OVER_SUBSHELLS")
    if mode:
        settings.setdefault("@jupyterlab/apputils-extension/kernels-settings", {})["commsOverSubshells"] = mode
    return settings


def _write_lab_settings(settings_dir: Path) -> None:
    for plugin, values in lab_settings().items():
        pkg, _, name = plugin.rpartition("/")
        target = settings_dir / pkg / f"{name}.jupyterlab-settings"
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps(values, indent=2))


def _kill_group(proc: subprocess.Popen, grace_s: float = 10.0) -> None:
    """SIGTERM the server's process group (server + kernels), then SIGKILL what is left."""
    try:
        pgid = os.getpgid(proc.pid)
    except ProcessLookupError:
        pgid = None
    if pgid is not None and pgid != os.getpgrp():
        with contextlib.suppress(ProcessLookupError):
            os.killpg(pgid, signal.SIGTERM)
    else:  # pragma: no cover - preexec_fn failed; fall back to the process itself
        with contextlib.suppress(ProcessLookupError):
            proc.terminate()
    try:
        proc.wait(timeout=grace_s)
    except subprocess.TimeoutExpired:
        pass
    # Kernels may outlive the server's own shutdown: kill whatever is left of the group.
    if pgid is not None and pgid != os.getpgrp():
        with contextlib.suppress(ProcessLookupError):
            os.killpg(pgid, signal.SIGKILL)
    with contextlib.suppress(ProcessLookupError):
        proc.kill()
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=5)


@contextlib.contextmanager
def jupyterlab_server(notebooks: dict[str, Path], env: dict[str, str] | None = None,
                      log_dir: Path | None = None, start_timeout_s: float = 120.0):
    """Run JupyterLab on a free port with a token, serving copies of ``notebooks``.

    ``notebooks`` maps a name in the temporary root (e.g. ``"04_curvature_modes.ipynb"``)
    to the source file; copies are served so nothing the browser does touches the repo.
    ``env`` adds variables to the server's (and so the kernels') environment.
    """
    tmp = Path(tempfile.mkdtemp(prefix="inkedu-lab-"))
    root = tmp / "root"
    root.mkdir()
    for name, src in notebooks.items():
        dest = root / name
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dest)
    settings_dir = tmp / "lab-settings"
    workspaces_dir = tmp / "lab-workspaces"
    workspaces_dir.mkdir()
    _write_lab_settings(settings_dir)
    config_dir = tmp / "jupyter-config"
    config_dir.mkdir()
    # news_url=None can only be said in a config file (no news fetch over the closed network).
    (config_dir / "jupyter_server_config.json").write_text(
        json.dumps({"LabApp": {"news_url": None}}, indent=2))
    log_dir = Path(log_dir) if log_dir else tmp
    log_dir.mkdir(parents=True, exist_ok=True)
    log_path = log_dir / "jupyterlab-server.log"

    child_env = dict(os.environ)
    child_env.update(
        {
            "JUPYTERLAB_SETTINGS_DIR": str(settings_dir),
            "JUPYTERLAB_WORKSPACES_DIR": str(workspaces_dir),
            "JUPYTER_CONFIG_DIR": str(config_dir),
            "JUPYTER_RUNTIME_DIR": str(tmp / "jupyter-runtime"),
            "JUPYTER_DATA_DIR": str(tmp / "jupyter-data"),  # user kernelspecs can't shadow the venv's
            "IPYTHONDIR": str(tmp / "ipython"),
            "JUPYTER_PLATFORM_DIRS": "1",
            "PYTHONUNBUFFERED": "1",
            "MPLBACKEND": "Agg",
        }
    )
    child_env.pop("JUPYTER_TOKEN", None)
    # The kernel must be this interpreter: jupyter_client replaces a kernelspec's
    # leading "python" with the server's sys.executable, and the venv's bin goes first.
    child_env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + child_env.get("PATH", "")
    if env:
        child_env.update(env)

    token = secrets.token_hex(24)
    proc = None
    server = None
    try:
        for attempt in range(3):
            port = free_port()
            cmd = [
                sys.executable, "-m", "jupyter", "lab",
                "--no-browser",
                "--ServerApp.ip=127.0.0.1",
                f"--ServerApp.port={port}",
                "--ServerApp.port_retries=0",
                f"--IdentityProvider.token={token}",
                f"--ServerApp.root_dir={root}",
                "--ServerApp.terminals_enabled=False",
                "--LabApp.expose_app_in_browser=True",
                "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
                f"--LabApp.user_settings_dir={settings_dir}",
                f"--LabApp.workspaces_dir={workspaces_dir}",
                # Safety net if this process is killed hard: kernels are culled, then the server stops.
                "--MappingKernelManager.cull_idle_timeout=1800",
                "--MappingKernelManager.cull_interval=120",
                "--ServerApp.shutdown_no_activity_timeout=2400",
            ]
            if os.geteuid() == 0:
                cmd.append("--allow-root")
            log = open(log_path, "wb" if attempt == 0 else "ab")
            log.write(f"\n==== attempt {attempt + 1}: {' '.join(cmd)}\n".encode())
            log.flush()
            proc = subprocess.Popen(
                cmd, cwd=root, env=child_env, stdin=subprocess.DEVNULL,
                stdout=log, stderr=subprocess.STDOUT, preexec_fn=_die_with_parent,
            )
            log.close()
            server = LabServer(port=port, token=token, root=root, log_path=log_path, proc=proc)
            deadline = time.monotonic() + timeout(start_timeout_s)
            while time.monotonic() < deadline and proc.poll() is None:
                try:
                    server.api("status", timeout_s=2)
                    break
                except (urllib.error.URLError, ConnectionError, OSError, ValueError):
                    time.sleep(0.3)
            else:
                if proc.poll() is None:
                    raise HarnessError(
                        f"JupyterLab did not answer /api/status within {timeout(start_timeout_s):.0f} s.\n"
                        f"--- server log ---\n{server.log_tail()}"
                    )
                # Exited early (e.g. the port was taken in between): try another port.
                if attempt == 2:
                    raise HarnessError(f"JupyterLab exited with {proc.returncode}.\n{server.log_tail()}")
                continue
            break
        yield server
    finally:
        if proc is not None:
            _kill_group(proc)
        shutil.rmtree(tmp, ignore_errors=True)


# --------------------------------------------------------------------------- Chromium


@contextlib.contextmanager
def chromium(viewport=(1400, 1100)):
    """Headless Debian Chromium through Playwright, with a fresh user-data dir; always closed."""
    from playwright.sync_api import sync_playwright

    tmp = Path(tempfile.mkdtemp(prefix="inkedu-chromium-"))
    headed = os.environ.get("INKEDU_BROWSER_HEADED") == "1"
    flags = [f for f in CHROMIUM_FLAGS if not (headed and f == "--headless")]
    try:
        with sync_playwright() as pw:
            # Playwright owns --user-data-dir; launch_persistent_context passes a fresh one.
            context = pw.chromium.launch_persistent_context(
                str(tmp / "profile"),
                executable_path=CHROMIUM,
                headless=not headed,
                args=flags,
                viewport={"width": viewport[0], "height": viewport[1]},
                # crash reports and caches go to the temporary dir too, not to ~/.config
                env={**os.environ, "XDG_CONFIG_HOME": str(tmp / "xdg-config"),
                     "XDG_CACHE_HOME": str(tmp / "xdg-cache")},
                timeout=timeout(90) * 1000,
            )
            try:
                context.set_default_timeout(timeout(60) * 1000)
                yield context
            finally:
                with contextlib.suppress(Exception):
                    context.close()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


# --------------------------------------------------------------------------- notebook page

_JS_KERNEL_STATE = """
(path) => {
  const app = window.jupyterapp;
  if (!app) return {stage: 'no-app'};
  const w = app.shell.currentWidget;
  if (!w || !w.sessionContext || !w.context) return {stage: 'no-notebook'};
  if (w.context.path !== path) return {stage: 'other-widget', path: w.context.path};
  if (!w.context.isReady) return {stage: 'context-loading'};
  const sc = w.sessionContext;
  const kernel = sc.session && sc.session.kernel;
  if (!kernel) return {stage: 'no-kernel', ready: sc.isReady};
  return {stage: 'kernel', ready: sc.isReady, connection: kernel.connectionStatus,
          status: kernel.status, name: kernel.name, id: kernel.id,
          cells: w.content.widgets.length};
}
"""

_JS_RUN_STATE = """
() => {
  const w = window.jupyterapp.shell.currentWidget;
  const kernel = w.sessionContext.session && w.sessionContext.session.kernel;
  let code = 0, done = 0, running = 0;
  const errors = [];
  w.content.widgets.forEach((cell, index) => {
    const m = cell.model;
    if (m.type !== 'code') return;
    code += 1;
    if (m.executionCount !== null && m.executionCount !== undefined) done += 1;
    if (m.executionState === 'running' ||
        (cell.promptNode && cell.promptNode.textContent.includes('*'))) running += 1;
    for (let i = 0; i < m.outputs.length; i++) {
      const out = m.outputs.get(i).toJSON();
      if (out.output_type === 'error') {
        errors.push({cell: index, ename: out.ename, evalue: out.evalue,
                     traceback: (out.traceback || []).join('\\n')});
      }
    }
  });
  return {code, done, running, errors, kernel: kernel ? kernel.status : null,
          connection: kernel ? kernel.connectionStatus : null,
          result: window.__inkRunAll === undefined ? null : window.__inkRunAll};
}
"""

_JS_DOM_PROBLEMS = """
() => {
  const out = [];
  // stderr-like outputs anywhere, including inside Output widgets (widget callback errors)
  document.querySelectorAll('.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.stderr"]')
    .forEach(el => out.push({kind: 'stderr', text: el.innerText.slice(0, 4000),
                              inWidget: !!el.closest('.jupyter-widgets-output-area, .widget-output')}));
  // widgets the front end could not render (ipywidgets 8's error view / the mime renderer's text)
  document.querySelectorAll('.jupyter-widgets-error-widget')
    .forEach(el => out.push({kind: 'widget-error', text: (el.parentElement || el).innerText.slice(0, 2000)}));
  document.querySelectorAll('.jp-OutputArea-output').forEach(el => {
    const t = (el.innerText || '').trim();
    if (t.startsWith('Error displaying widget') || t === 'Loading widget...')
      out.push({kind: 'widget-error', text: t.slice(0, 2000)});
  });
  return out;
}
"""

_JS_KERNEL_EXEC = """
async ({code, timeoutMs}) => {
  const w = window.jupyterapp.shell.currentWidget;
  const kernel = w.sessionContext.session && w.sessionContext.session.kernel;
  if (!kernel) return {error: 'no kernel'};
  const fut = kernel.requestExecute({code, silent: false, store_history: false, allow_stdin: false});
  let out = '', error = null;
  fut.onIOPub = (msg) => {
    const t = msg.header.msg_type;
    if (t === 'stream' && msg.content.name === 'stdout') out += msg.content.text;
    else if (t === 'stream') out += msg.content.text;
    else if (t === 'error') error = `${msg.content.ename}: ${msg.content.evalue}\\n` +
                                    (msg.content.traceback || []).join('\\n');
  };
  const timer = new Promise((resolve) => setTimeout(() => resolve('timeout'), timeoutMs));
  const done = await Promise.race([fut.done.then(() => 'done'), timer]);
  if (done === 'timeout') return {error: `no reply within ${timeoutMs} ms`, out};
  return {out, error};
}
"""

_JS_IMG_INFO = """
(img) => ({src: img.currentSrc || img.src, complete: img.complete,
           w: img.naturalWidth, h: img.naturalHeight})
"""

_JS_FETCH_IMG = """
async (img) => {
  const src = img.currentSrc || img.src;
  const resp = await fetch(src);
  const blob = await resp.blob();
  const url = await new Promise((resolve, reject) => {
    const fr = new FileReader();
    fr.onload = () => resolve(fr.result);
    fr.onerror = () => reject(fr.error);
    fr.readAsDataURL(blob);
  });
  return {src, type: blob.type, dataUrl: url};
}
"""

_JS_FRAME_RECORDER = """
(img) => {
  if (window.__inkObs) window.__inkObs.disconnect();
  window.__inkFrames = [];
  const obs = new MutationObserver(muts => {
    for (const m of muts) {
      if (m.attributeName === 'src') window.__inkFrames.push([performance.now(), img.src]);
    }
  });
  obs.observe(img, {attributes: true, attributeFilter: ['src']});
  window.__inkObs = obs;
  return performance.now();
}
"""


@dataclass
class Frame:
    """An image as shown in the browser, decoded to an (h, w, 3) uint8 array."""

    src: str
    mime: str
    data: bytes
    pixels: object  # numpy array

    def save(self, path: Path) -> Path:
        from PIL import Image

        path.parent.mkdir(parents=True, exist_ok=True)
        Image.fromarray(self.pixels).save(path)
        return path


def image_difference(a: Frame, b: Frame) -> dict:
    """How different two frames are: mean abs difference and the fraction of changed pixels."""
    import numpy as np

    if a.pixels.shape != b.pixels.shape:
        return {"mean_abs": float("inf"), "changed": 1.0, "shape": (a.pixels.shape, b.pixels.shape)}
    d = np.abs(a.pixels.astype(np.int16) - b.pixels.astype(np.int16)).max(axis=2)
    # > 24 levels ignores JPEG noise between a lossy interaction frame and a lossless one
    return {"mean_abs": float(d.mean()), "changed": float((d > 24).mean()), "identical": a.data == b.data}


class LabNotebook:
    """One JupyterLab tab showing one notebook of a :class:`LabServer`."""

    def __init__(self, context, server: LabServer, path: str, artifacts: Path):
        self.server = server
        self.path = path
        self.artifacts = Path(artifacts)
        self.artifacts.mkdir(parents=True, exist_ok=True)
        self.page = context.new_page()
        self.console: list[str] = []
        self.page.on("console", lambda m: self.console.append(f"{m.type}: {m.text}"))
        self.page.on("pageerror", lambda e: self.console.append(f"pageerror: {e}"))
        self._shot = 0
        self.log: list[str] = []

    # -- bookkeeping
    def note(self, msg: str) -> None:
        self.log.append(f"{time.strftime('%H:%M:%S')} {msg}")

    def screenshot(self, name: str, locator=None) -> Path:
        self._shot += 1
        path = self.artifacts / f"{self._shot:02d}-{name}.png"
        with contextlib.suppress(Exception):
            (locator or self.page).screenshot(path=str(path))
        return path

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.page.close()

    def diagnostics(self) -> str:
        state = None
        with contextlib.suppress(Exception):
            state = self.page.evaluate(_JS_KERNEL_STATE, self.path)
        tail = "\n".join(self.console[-30:])
        steps = "\n".join(self.log[-30:])
        return (f"notebook {self.path}: kernel state {state}\n--- steps ---\n{steps}\n"
                f"--- browser console (last 30) ---\n{tail}\n"
                f"--- server log (tail) ---\n{self.server.log_tail(40)}")

    def _wait(self, what: str, fn, timeout_s: float, interval_s: float = 0.25):
        deadline = time.monotonic() + timeout(timeout_s)
        last = None
        while time.monotonic() < deadline:
            last = fn()
            if last and last[0]:
                return last[1]
            time.sleep(interval_s)
        raise HarnessError(f"timed out after {timeout(timeout_s):.0f} s waiting for {what}; last: "
                           f"{last[1] if last else None}\n{self.diagnostics()}")

    # -- opening and running
    def open(self, load_timeout_s: float = 180.0) -> None:
        url = self.server.url(f"lab/tree/{self.path}")
        self.note(f"goto {url.split('?')[0]}")
        self.page.goto(url, wait_until="domcontentloaded", timeout=timeout(load_timeout_s) * 1000)
        self.wait_kernel_idle(load_timeout_s)
        self.screenshot("opened")

    def _accept_dialogs(self) -> None:
        # e.g. "Select Kernel" for a notebook without kernelspec metadata: take the default.
        dlg = self.page.locator(".jp-Dialog .jp-mod-accept")
        with contextlib.suppress(Exception):
            if dlg.count() and dlg.first.is_visible():
                self.note("accepting a dialog: " + self.page.locator(".jp-Dialog").first.inner_text()[:200])
                dlg.first.click()

    def wait_kernel_idle(self, timeout_s: float = 180.0, stable_s: float = 1.0) -> dict:
        """Wait until the notebook's own kernel exists, is connected and stays idle ``stable_s``."""
        since = [None]

        def check():
            self._accept_dialogs()
            try:
                st = self.page.evaluate(_JS_KERNEL_STATE, self.path)
            except Exception as exc:  # the page is still navigating (JupyterLab's ?reset redirect)
                if "context was destroyed" not in str(exc) and "navigat" not in str(exc):
                    raise
                since[0] = None
                return (False, {"stage": "navigating"})
            ok = (st.get("stage") == "kernel" and st.get("ready") and st.get("connection") == "connected"
                  and st.get("status") == "idle")
            if not ok:
                since[0] = None
                return (False, st)
            if since[0] is None:
                since[0] = time.monotonic()
            return (time.monotonic() - since[0] >= stable_s, st)

        st = self._wait("the notebook's kernel to be connected and idle", check, timeout_s)
        self.note(f"kernel idle: {st}")
        return st

    def run_all(self, timeout_s: float = 600.0) -> dict:
        """Run all cells via the app's command registry and wait for every code cell to finish.

        Returns the final run state (``errors`` lists error outputs from the notebook model).
        Stops waiting early when a cell errors (the kernel then skips the rest).
        """
        start = time.monotonic()

        def issue():
            self.page.evaluate(
                "() => { window.__inkRunAll = undefined;"
                " window.jupyterapp.commands.execute('notebook:run-all-cells')"
                ".then(r => { window.__inkRunAll = (r === undefined ? true : r); },"
                "      e => { window.__inkRunAll = 'error: ' + e; }); }"
            )

        issue()
        self.note("run-all issued")
        started = False
        restarted = False

        def check():
            nonlocal started, restarted
            st = self.page.evaluate(_JS_RUN_STATE)
            if st["kernel"] == "busy" or st["running"] or st["result"] is not None:
                started = True
            if not started and not restarted and time.monotonic() - start > timeout(45):
                # A run issued before the kernel was really there is dropped silently: reissue once.
                self.note(f"run-all seems dropped ({st}); reissuing")
                restarted = True
                issue()
            if st["errors"]:
                return (True, st)
            finished = (st["result"] is not None and st["done"] == st["code"] and not st["running"]
                        and st["kernel"] == "idle")
            return (finished, st)

        st = self._wait("all cells to run", check, timeout_s, interval_s=0.5)
        if not st["errors"]:
            self.wait_kernel_idle(timeout_s=120)
        st = self.page.evaluate(_JS_RUN_STATE)
        st["seconds"] = time.monotonic() - start
        self.note(f"run-all finished in {st['seconds']:.1f} s: {st['done']}/{st['code']} cells, "
                  f"{len(st['errors'])} errors")
        self.screenshot("ran-all")
        return st

    def kernel_exec(self, code: str, timeout_s: float = 120.0) -> str:
        """Run ``code`` in the notebook's own kernel (same namespace as its cells) and return its stdout.

        Goes through the page's kernel connection (``kernel.requestExecute``), so
        its outputs are not added to the notebook. Raises :class:`HarnessError`
        with the traceback when the code raises.
        """
        res = self.page.evaluate(_JS_KERNEL_EXEC, {"code": code, "timeoutMs": timeout(timeout_s) * 1000})
        if res.get("error"):
            raise HarnessError(f"kernel code failed:\n{code}\n--- error ---\n{res['error']}")
        return res.get("out", "")

    def kernel_json(self, expr: str, timeout_s: float = 120.0):
        """The value of a Python expression in the notebook's kernel, through JSON."""
        out = self.kernel_exec(f"import json as _j; print('\\x1e' + _j.dumps({expr}))", timeout_s)
        return json.loads(out.rsplit("\x1e", 1)[-1])

    def error_outputs(self) -> list[dict]:
        return self.page.evaluate(_JS_RUN_STATE)["errors"]

    def dom_problems(self) -> list[dict]:
        """stderr outputs (also inside Output widgets) and widgets that failed to render."""
        return self.page.evaluate(_JS_DOM_PROBLEMS)

    # -- widgets and images
    def widget(self, css_class: str, timeout_s: float = 120.0):
        """The (first) element carrying ``css_class`` (widgets get it from ``add_class``)."""
        loc = self.page.locator(f".{css_class}").first
        try:
            loc.wait_for(state="attached", timeout=timeout(timeout_s) * 1000)
        except Exception as exc:
            raise HarnessError(f"no element with class {css_class!r} appeared: {exc}\n{self.diagnostics()}") from None
        return loc

    def viewer_image(self, css_class: str, timeout_s: float = 120.0):
        """The ``<img>`` of the viewer widget: the element itself or an ``img`` inside it."""
        host = self.widget(css_class, timeout_s)
        tag = host.evaluate("el => el.tagName.toLowerCase()")
        img = host if tag == "img" else host.locator("img").first
        img.wait_for(state="attached", timeout=timeout(timeout_s) * 1000)
        img.scroll_into_view_if_needed()
        self._wait(
            f"the image in .{css_class} to load",
            lambda: ((lambda i: (i["complete"] and i["w"] > 0 and i["h"] > 0, i))(img.evaluate(_JS_IMG_INFO))),
            timeout_s,
        )
        return img

    def wait_settled(self, img, quiet_s: float = 1.5, timeout_s: float = 120.0) -> dict:
        """Wait until the image's ``src`` has not changed for ``quiet_s`` and it is loaded."""
        state = {"src": None, "since": time.monotonic()}

        def check():
            info = img.evaluate(_JS_IMG_INFO)
            now = time.monotonic()
            if info["src"] != state["src"]:
                state.update(src=info["src"], since=now)
            ok = info["complete"] and info["w"] > 0 and now - state["since"] >= quiet_s
            return (ok, info)

        return self._wait("the image to settle", check, timeout_s, interval_s=0.1)

    def grab(self, img, retries: int = 8) -> Frame:
        """Fetch the bytes the ``<img>`` shows (blob/data URL) and decode them."""
        import numpy as np
        from PIL import Image

        last_exc = None
        for _ in range(retries):
            try:
                res = img.evaluate(_JS_FETCH_IMG)
                head, _, b64 = res["dataUrl"].partition(",")
                data = base64.b64decode(b64)
                pixels = np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))
                return Frame(src=res["src"], mime=res["type"] or head, data=data, pixels=pixels)
            except Exception as exc:  # a blob URL revoked by the next frame: read the new one
                last_exc = exc
                time.sleep(0.2)
        raise HarnessError(f"could not fetch the image shown: {last_exc}\n{self.diagnostics()}")

    def settled_frame(self, img, quiet_s: float = 1.5, timeout_s: float = 120.0,
                      changed_from: Frame | None = None, change_timeout_s: float = 60.0,
                      abort=None) -> Frame:
        """The image once it stops changing; with ``changed_from``, first wait for a new frame
        (up to ``change_timeout_s``: a slow render must not pass for "nothing changed").
        ``abort()`` is polled about once a second meanwhile; when it is true, stop waiting."""
        if changed_from is not None:
            deadline = time.monotonic() + timeout(change_timeout_s)
            next_abort_check = time.monotonic() + 1.0
            while time.monotonic() < deadline and img.evaluate(_JS_IMG_INFO)["src"] == changed_from.src:
                if abort is not None and time.monotonic() >= next_abort_check:
                    if abort():
                        break
                    next_abort_check = time.monotonic() + 1.0
                time.sleep(0.1)
        for _ in range(5):
            info = self.wait_settled(img, quiet_s, timeout_s)
            frame = self.grab(img)
            if frame.src == info["src"]:
                return frame
        return frame

    # -- interaction
    def drag(self, locator, dx: float, dy: float = 0.0, duration_s: float = 0.6,
             start=(0.5, 0.5), step_ms: float = 16.0) -> int:
        """Press, move by (dx, dy) over ``duration_s`` in small steps, release. Returns moves sent."""
        locator.scroll_into_view_if_needed()
        box = locator.bounding_box()
        if not box:
            raise HarnessError(f"element to drag is not visible\n{self.diagnostics()}")
        x0 = box["x"] + box["width"] * start[0]
        y0 = box["y"] + box["height"] * start[1]
        mouse = self.page.mouse
        mouse.move(x0, y0)
        mouse.down()
        t0 = time.monotonic()
        moves = 0
        try:
            while True:
                f = min(1.0, (time.monotonic() - t0) / duration_s)
                mouse.move(x0 + dx * f, y0 + dy * f)
                moves += 1
                if f >= 1.0:
                    break
                time.sleep(step_ms / 1000.0)
        finally:
            mouse.up()
        return moves

    # -- the browser viewer (InkViewer(render="browser")): a WebGL2 canvas with el.inkeduView
    def gl_view(self, css_class: str = "inkedu-viewer", timeout_s: float = 120.0):
        """The host element of a browser-path viewer, once its JavaScript is running (``el.inkeduView``)."""
        host = self.widget(css_class, timeout_s)
        self._wait(f"the WebGL2 view in .{css_class}",
                   lambda: (lambda ok: (bool(ok), ok))(host.evaluate("el => !!el.inkeduView")), timeout_s)
        return host

    @staticmethod
    def is_gl_view(host) -> bool:
        return bool(host.evaluate("el => !!(el.inkeduView || el.querySelector('canvas.inkedu-gl, .inkedu-gl'))"))

    def gl_stats(self, host) -> dict:
        """The view's counters: frames drawn, sequence number drawn, camera, errors (viewer.js ``stats()``)."""
        return host.evaluate("el => el.inkeduView ? el.inkeduView.stats() : null")

    def wait_gl(self, host, what: str, cond, timeout_s: float = 60.0) -> dict:
        """Wait until ``cond(stats)`` holds for the view's stats; returns them."""
        return self._wait(f"the canvas: {what}",
                          lambda: (lambda st: (bool(st) and bool(cond(st)), st))(self.gl_stats(host)), timeout_s,
                          interval_s=0.1)

    def gl_grab(self, host):
        """The canvas as drawn now (the view draws the current state, reads it back): (h, w, 3) uint8."""
        import numpy as np
        from PIL import Image

        url = host.evaluate("el => el.inkeduView.grab()")
        if not url:
            raise HarnessError(f"the canvas has nothing to draw: {self.gl_stats(host)}\n{self.diagnostics()}")
        data = base64.b64decode(url.partition(",")[2])
        return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))

    def gl_orbit_fps(self, host, duration_s: float = 3.0, radius_px: float | None = None) -> dict:
        """Drag around a circle on the canvas for ``duration_s``; count the frames it drew meanwhile."""
        import math

        canvas = host.locator("canvas").first
        canvas.scroll_into_view_if_needed()
        box = canvas.bounding_box()
        cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        r = radius_px or 0.3 * min(box["width"], box["height"])
        mouse = self.page.mouse
        mouse.move(cx + r, cy)
        mouse.down()
        f0 = self.gl_stats(host)["frames"]
        t0 = time.monotonic()
        moves = 0
        try:
            while (t := time.monotonic() - t0) < duration_s:
                a = 2 * math.pi * t / duration_s
                mouse.move(cx + r * math.cos(a), cy + r * math.sin(a))
                moves += 1
                if (pause := 0.016 - (time.monotonic() - t0 - t)) > 0:
                    time.sleep(pause)
            f1 = self.gl_stats(host)["frames"]
            secs = time.monotonic() - t0
        finally:
            mouse.up()
        result = {"duration_s": secs, "frames": f1 - f0, "fps": (f1 - f0) / secs if secs > 0 else 0.0,
                  "pointer_moves": moves, "moves_per_s": moves / secs if secs > 0 else 0.0}
        self.note(f"gl orbit: {result}")
        return result

    def orbit_fps(self, img, duration_s: float = 3.0, radius_px: float | None = None) -> dict:
        """Drag around a circle on ``img`` for ``duration_s``; count frames delivered meanwhile.

        A frame is a change of the image's ``src`` (jupyter_rfb and ipywidgets.Image
        both give every new frame a new blob URL), seen by a MutationObserver.
        """
        import math

        img.scroll_into_view_if_needed()
        box = img.bounding_box()
        cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        r = radius_px or 0.3 * min(box["width"], box["height"])
        t_js0 = img.evaluate(_JS_FRAME_RECORDER)
        mouse = self.page.mouse
        mouse.move(cx + r, cy)
        mouse.down()
        t0 = time.monotonic()
        moves = 0
        try:
            while (t := time.monotonic() - t0) < duration_s:
                a = 2 * math.pi * t / duration_s  # one full turn of the pointer around the centre
                mouse.move(cx + r * math.cos(a), cy + r * math.sin(a))
                moves += 1
                # at most ~60 moves/s, like a real mouse; each move already waits for the page
                if (pause := 0.016 - (time.monotonic() - t0 - t)) > 0:
                    time.sleep(pause)
            t_js1 = self.page.evaluate("() => performance.now()")
        finally:
            mouse.up()
        frames = self.page.evaluate("() => window.__inkFrames.slice()")
        during = [f for f in frames if t_js0 <= f[0] <= t_js1]
        secs = (t_js1 - t_js0) / 1000.0
        result = {
            "duration_s": secs,
            "frames": len(during),
            "fps": len(during) / secs if secs > 0 else 0.0,
            "pointer_moves": moves,
            "moves_per_s": moves / secs if secs > 0 else 0.0,
        }
        if len(during) >= 2:
            span = (during[-1][0] - during[0][0]) / 1000.0
            result["fps_between_first_and_last"] = (len(during) - 1) / span if span > 0 else 0.0
        self.note(f"orbit: {result}")
        return result

    def slider_value(self, slider) -> str:
        readout = slider.locator(".widget-readout").first
        with contextlib.suppress(Exception):
            if readout.count():
                return readout.inner_text().strip()
        return slider.locator(".noUi-handle").first.get_attribute("aria-valuenow") or ""

    def move_slider(self, slider, fraction: float = 0.3) -> tuple[str, str]:
        """Drag an ipywidgets 8 slider's handle by ``fraction`` of its track (back if at the end).

        Falls back to the arrow keys if dragging did not change the value. Returns (before, after).
        """
        slider.scroll_into_view_if_needed()
        handle = slider.locator(".noUi-handle").first
        track = slider.locator(".noUi-target").first
        handle.wait_for(state="visible")
        before = self.slider_value(slider)
        tb = track.bounding_box()
        hb = handle.bounding_box()
        hx = hb["x"] + hb["width"] / 2
        direction = 1.0 if hx < tb["x"] + tb["width"] * (1 - fraction) else -1.0
        self.drag(handle, dx=direction * fraction * tb["width"], duration_s=0.5)
        after = self.slider_value(slider)
        if after == before:
            self.note("slider drag did not change the value; using the arrow keys")
            handle.focus()
            for _ in range(10):
                self.page.keyboard.press("ArrowRight" if direction > 0 else "ArrowLeft")
            after = self.slider_value(slider)
        self.note(f"slider {before} -> {after}")
        return before, after


def write_report(path: Path, data: dict) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2, default=str))
    return path
