"""Headless Chromium screenshots of the static meshcat pages, and the pixel checks on them.

Chromium runs with a fresh ``--user-data-dir`` (a temporary directory removed afterwards),
no first-run, sync, component updates or background networking. WebGL has no GPU under
headless, so the page is rendered by SwiftShader (``--use-angle=swiftshader
--enable-unsafe-swiftshader``, the software GL that ships with Chromium);
``--virtual-time-budget`` lets the page run its scripts and draw before the screenshot, and
``--run-all-compositor-stages-before-draw`` makes each frame wait for all of its stages (a
capture with virtual time paused could otherwise wait forever for a frame of a page that is
still animating, under load). The address bar's popup WebUI, which Chromium preloads even
headless, is disabled (``--disable-features=WebUIOmniboxPopup,WebUIOmniboxAimPopup``: a
renderer that cost ~1 CPU-s per launch).
With ``block_network`` every host name resolves to nothing and every connection goes to a
dead proxy, so a page that needs the network cannot render.

The Debian packages are ``chromium`` and ``chromium-driver`` (``apt-get install -y chromium
chromium-driver``); set ``TAWEX_CHROMIUM`` to use another binary.
"""

from __future__ import annotations

import base64
import itertools
import json
import math
import os
import select
import shutil
import signal
import subprocess
import tempfile
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..exceptions import DependencyError, TawexError, TawexWarning
from ..fileio import atomic_path

__all__ = [
    "CHROMIUM_CANDIDATES",
    "BrowserSession",
    "PageDump",
    "Screenshot",
    "chromium_command",
    "colour_mask",
    "difference_share",
    "dump_dom",
    "find_chromium",
    "load_rgb",
    "screenshot",
]

CHROMIUM_CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
"""Executable names looked up on ``PATH`` (after ``$TAWEX_CHROMIUM``)."""

INSTALL_HINT = "apt-get update && apt-get install -y chromium chromium-driver"


def find_chromium() -> str | None:
    """Path of a Chromium executable, or ``None`` when there is none."""
    env = os.environ.get("TAWEX_CHROMIUM")
    if env:
        return env if Path(env).is_file() else shutil.which(env)
    for name in CHROMIUM_CANDIDATES:
        exe = shutil.which(name)
        if exe:
            return exe
    return None


def chromium_command(exe: str, url: str, png: Path | None, user_data_dir: Path,
                     width: int = 1600, height: int = 900, budget_ms: int = 4000,
                     block_network: bool = True) -> list[str]:
    """The Chromium command line that screenshots ``url`` into ``png`` (``None``: print the
    DOM after the page ran instead, with the console logged on stderr)."""
    action = [f"--screenshot={png}"] if png is not None else [
        "--dump-dom", "--enable-logging=stderr", "--v=0"]
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--disable-quic", "--disable-extensions", "--disable-default-apps",
           "--hide-scrollbars", "--mute-audio",
           "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           # no preloaded address-bar popup (its WebUI renderer cost ~1 CPU-s per launch and
           # ~0.08 CPU-s per second after, for nothing a headless page shows)
           "--disable-features=WebUIOmniboxPopup,WebUIOmniboxAimPopup",
           # a frame is drawn only once every stage of it is done: with virtual time paused
           # for a capture, a frame of a page that is still animating (the replay) otherwise
           # could wait forever under load (measured: 10 of 10 session captures of the replay
           # instead of 5 of 12; the pictures are identical)
           "--run-all-compositor-stages-before-draw",
           f"--user-data-dir={user_data_dir}", f"--window-size={int(width)},{int(height)}",
           f"--virtual-time-budget={int(budget_ms)}", *action]
    if block_network:
        cmd += ["--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9",
                "--proxy-bypass-list=<-loopback>"]
    return [*cmd, url]


@dataclass(frozen=True)
class Screenshot:
    """Result of :func:`screenshot`."""

    path: Path
    """The PNG written."""
    seconds: float
    """Wall time of the Chromium run [s]."""
    command: list[str]
    """The command line used."""


def screenshot(page: str | Path, png: str | Path, width: int = 1600, height: int = 900,
               budget_ms: int = 4000, block_network: bool = True, timeout: float = 90.0,
               exe: str | None = None) -> Screenshot:
    """Open a local HTML file in headless Chromium and save a screenshot.

    Args:
        page: The HTML file, or an ``http(s)://`` URL (e.g. the live viewer; then use
            ``block_network=False``).
        png: Output PNG path.
        width, height: Window size [px].
        budget_ms: Virtual time the page gets before the screenshot [ms].
        block_network: Run with DNS and connections blocked (proves the page is offline).
        timeout: Kill Chromium (its whole process group) after this many seconds.
        exe: Chromium executable (default: :func:`find_chromium`).

    Raises:
        DependencyError: no Chromium found (the message gives the install command).
        TawexError: Chromium failed, timed out or wrote no PNG.
    """
    exe = exe or find_chromium()
    if exe is None:
        raise DependencyError(f"headless Chromium not found: {INSTALL_HINT}")
    url = _page_url(page)
    out = Path(png).resolve()
    # Chromium writes a temporary file beside ``out``, renamed onto it only when the run
    # succeeded: a failed or killed run leaves no partial PNG (and an older one intact)
    with tempfile.TemporaryDirectory(prefix="tawex_chromium_") as tmp, \
            atomic_path(out) as shot:
        cmd = chromium_command(exe, url, shot, Path(tmp) / "profile", width, height,
                               budget_ms, block_network)
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                start_new_session=True, cwd=tmp)
        try:
            _, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired as exc:
            os.killpg(proc.pid, signal.SIGKILL)  # the group of the Chromium we started
            proc.communicate()
            raise TawexError(f"Chromium timed out after {timeout:g} s on {url}") from exc
        dt = time.perf_counter() - t0
        if proc.returncode != 0 or not shot.is_file() or shot.stat().st_size == 0:
            tail = err.decode(errors="replace").strip().splitlines()[-5:]
            raise TawexError(f"Chromium failed (exit {proc.returncode}) on {url}: "
                             + " | ".join(tail))
    return Screenshot(path=out, seconds=dt, command=cmd)


CAPTURE_STALL_S = 30.0
"""Seconds a :class:`BrowserSession` capture may take before it counts as stalled (a 1600x900
capture takes ~0.1-2 s on the loaded 2-core machine) [s]."""


class _Stall(TawexError):
    """Chromium did not answer in time (a :class:`BrowserSession` restarts once on a stalled
    shot)."""


class BrowserSession:
    """One headless Chromium for several screenshots (fewer launches than :func:`screenshot`).

    Chromium is started once, with the flags of :func:`chromium_command` (the same blocked
    network, the same SwiftShader WebGL), and driven over its DevTools pipe
    (``--remote-debugging-pipe``: JSON messages on file descriptors 3 and 4). Each shot opens
    the page in a fresh tab of the requested size, closed afterwards, so no shot sees
    another's page, and takes the steps of the command line's ``--screenshot
    --virtual-time-budget`` (:meth:`screenshots`: real-time load, then the budget, then the
    capture with virtual time paused; several budgets capture one load at several instants).
    A launch costs ~1.1 CPU-s on the 2-core machine (its renderer and GPU processes
    included; measured before the popup WebUI was disabled, which saves about as much again),
    which is what a session saves per screenshot after the first.

    A shot that stalls (a capture with no answer within :data:`CAPTURE_STALL_S`, another
    step with none within ``timeout``) is taken again, once, in a fresh Chromium
    (:attr:`restarts` counts those). Use it as a context manager; on exit (or a timeout)
    Chromium's whole process group is killed and its temporary profile removed.

    Raises:
        DependencyError: no Chromium found.
        TawexError: Chromium could not be started or stopped answering.
    """

    def __init__(self, block_network: bool = True, timeout: float = 90.0,
                 exe: str | None = None) -> None:
        found = exe or find_chromium()
        if found is None:
            raise DependencyError(f"headless Chromium not found: {INSTALL_HINT}")
        self.exe: str = found
        self.block_network = block_network
        self.timeout = float(timeout)
        self.restarts = 0
        """How many times a stalled capture restarted Chromium (see :meth:`screenshots`)."""
        self._start()

    def _start(self) -> None:
        """Start Chromium with a fresh profile and check that it answers."""
        self._tmp = tempfile.TemporaryDirectory(prefix="tawex_chromium_")
        cmd = chromium_command(self.exe, "about:blank", None, Path(self._tmp.name) / "profile",
                               block_network=self.block_network)
        # the DOM-dump action and the virtual-time flag are per page here (DevTools)
        self.command = [c for c in cmd if not c.startswith(
            ("--dump-dom", "--enable-logging", "--v=", "--virtual-time-budget"))]
        self.command.insert(-1, "--remote-debugging-pipe")
        to_child, self._w = os.pipe()
        self._r, from_child = os.pipe()

        def fds() -> None:  # the pipe's ends on the descriptors Chromium reads and writes
            os.dup2(to_child, 3)
            os.dup2(from_child, 4)

        self._proc = subprocess.Popen(self.command, stdin=subprocess.DEVNULL,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      start_new_session=True, cwd=self._tmp.name,
                                      pass_fds=(3, 4), preexec_fn=fds)
        os.close(to_child)
        os.close(from_child)
        self._buf = b""
        self._id = 0
        self._events: list[dict] = []
        try:
            self._call("Target.getTargets")
        except BaseException:
            self.close()
            raise

    def __enter__(self) -> BrowserSession:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Stop Chromium (its process group) and remove its profile."""
        if self._proc.poll() is None:
            try:
                os.killpg(self._proc.pid, signal.SIGKILL)
            except ProcessLookupError:  # pragma: no cover - exited meanwhile
                pass
        self._proc.wait()
        for fd in (self._r, self._w):
            try:
                os.close(fd)
            except OSError:
                pass
        self._r = self._w = -1
        self._tmp.cleanup()

    # -- the DevTools pipe ------------------------------------------------------------------
    def _send(self, method: str, params: dict | None = None,
              session: str | None = None) -> int:
        self._id += 1
        msg: dict = {"id": self._id, "method": method, "params": params or {}}
        if session is not None:
            msg["sessionId"] = session
        data = json.dumps(msg).encode() + b"\0"
        while data:
            data = data[os.write(self._w, data):]
        return self._id

    def _read(self, deadline: float, limit: float | None = None) -> dict:
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self._r], [], [], left)[0]:
                raise _Stall(f"Chromium did not answer within "
                             f"{self.timeout if limit is None else limit:g} s")
            chunk = os.read(self._r, 1 << 20)
            if not chunk:
                raise TawexError(f"Chromium exited (code {self._proc.poll()})")
            self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return dict(json.loads(msg))

    def _call(self, method: str, params: dict | None = None,
              session: str | None = None, limit: float | None = None) -> dict:
        mid = self._send(method, params, session)
        deadline = time.monotonic() + (self.timeout if limit is None else limit)
        while True:
            msg = self._read(deadline, limit)
            if msg.get("id") == mid:
                if "error" in msg:
                    raise TawexError(f"Chromium: {method} failed: {msg['error']}")
                return dict(msg.get("result", {}))
            self._events.append(msg)

    def _wait_event(self, method: str, session: str,
                    match: Callable[[dict], bool] | None = None) -> dict:
        deadline = time.monotonic() + self.timeout
        while True:
            for i, ev in enumerate(self._events):
                if ev.get("method") == method and ev.get("sessionId") == session and (
                        match is None or match(ev.get("params", {}))):
                    return self._events.pop(i)
            self._events.append(self._read(deadline))

    # -- screenshots ------------------------------------------------------------------------
    def _tab(self, width: int, height: int) -> tuple[str, str]:
        """A blank tab of the viewport size; returns its target and session ids.

        Tabs share the browser's default context (and so a warm renderer process): a fresh
        ``Target.createBrowserContext`` per shot measured ~0.7 CPU-s more (a new renderer)
        for the same pixels; each tab is closed after its shot.
        """
        target = self._call("Target.createTarget", {"url": "about:blank"})["targetId"]
        try:
            sid = self._call("Target.attachToTarget",
                             {"targetId": target, "flatten": True})["sessionId"]
            self._call("Emulation.setDeviceMetricsOverride", {
                "width": int(width), "height": int(height), "deviceScaleFactor": 1,
                "mobile": False}, sid)
        except BaseException:
            self._close_tab(target)
            raise
        return target, sid

    def _close_tab(self, target: str) -> None:
        try:
            self._call("Target.closeTarget", {"targetId": target})
        finally:
            self._events.clear()  # nothing waits across shots

    def screenshot(self, page: str | Path, png: str | Path, width: int = 1600,
                   height: int = 900, budget_ms: int = 4000) -> Screenshot:
        """Screenshot ``page`` into ``png`` as :func:`screenshot` does, in this browser (the
        first shot of :meth:`screenshots`).

        Args:
            page: The HTML file, or an ``http(s)://`` URL.
            png: Output PNG path (written atomically).
            width, height: Viewport size [px].
            budget_ms: Virtual time the page gets after its ``load`` event, before the
                screenshot [ms].

        Raises:
            TawexError: no such page, or Chromium failed or stopped answering.
        """
        return self.screenshots(page, [(png, budget_ms)], width, height)[0]

    def screenshots(self, page: str | Path, shots: Sequence[tuple[str | Path, int]],
                    width: int = 1600, height: int = 900) -> list[Screenshot]:
        """Load ``page`` once and capture it at several instants of virtual time.

        The steps of Chromium's own ``--screenshot --virtual-time-budget`` (its headless
        command handler), in a tab of this browser: the page loads in real time up to its
        ``load`` event, then gets the budget (``pauseIfNetworkFetchesPending``), then is
        captured with virtual time paused; here the budget is granted again for each further
        shot. Each picture is the page at its instant, however long the captures take (a
        replay between two instants of one load, with no second launch or load).

        Args:
            page: The HTML file, or an ``http(s)://`` URL.
            shots: ``(png, budget_ms)`` pairs: ``png`` shows the page ``budget_ms`` of
                virtual time after its ``load`` event (>= 1 ms, increasing) [ms].
            width, height: Viewport size [px].

        Returns:
            One :class:`Screenshot` per pair; ``seconds`` counts from the start of the load.

        Raises:
            TawexError: no such page, a page Chromium could not open (e.g. a URL with the
                network blocked), budgets not positive and increasing, or Chromium failed or
                stopped answering.
        """
        url = _page_url(page)
        budgets = [int(b) for _, b in shots]
        if not budgets or min(budgets) < 1 or any(b <= a for a, b in itertools.pairwise(budgets)):
            raise TawexError(f"budgets must be >= 1 ms and increasing, got {budgets}")
        outs = [Path(png).resolve() for png, _ in shots]
        t0 = time.perf_counter()
        try:
            data, times = self._shoot(url, budgets, width, height, t0)
        except _Stall as exc:
            warnings.warn(f"{exc} on {url}: the shot is taken again in a fresh Chromium",
                          TawexWarning, stacklevel=2)
            # a capture with virtual time paused can wait forever for a frame (rarely, seen
            # about once in 50 session captures): the same steps again in a fresh Chromium
            # give the same pictures (virtual time); a second stall is an error
            self.close()
            self._start()
            self.restarts += 1
            data, times = self._shoot(url, budgets, width, height, t0)
        for out, b64 in zip(outs, data, strict=True):
            with atomic_path(out) as shot:
                shot.write_bytes(base64.b64decode(b64))
        return [Screenshot(path=out, seconds=dt, command=list(self.command))
                for out, dt in zip(outs, times, strict=True)]

    def _shoot(self, url: str, budgets: list[int], width: int, height: int,
               t0: float) -> tuple[list[str], list[float]]:
        """One load of ``url`` in a fresh tab, captured after each budget: the base64 PNGs
        and the seconds since ``t0``. Raises :class:`_Stall` if a capture does not answer
        within :data:`CAPTURE_STALL_S`, or another step within the session's timeout (the
        tab is then left to the restart)."""
        target, sid = self._tab(width, height)
        data, times, spent = [], [], 0
        stalled = False
        try:
            self._call("Page.enable", None, sid)
            self._call("Page.setLifecycleEventsEnabled", {"enabled": True}, sid)
            frame = self._call("Page.navigate", {"url": url}, sid)
            if frame.get("errorText"):
                raise TawexError(f"Chromium could not open {url}: {frame['errorText']}")
            # the load of this navigation (the blank page's own events carry another loader)
            self._wait_event("Page.lifecycleEvent", sid, lambda p: (
                p.get("name") == "load" and p.get("loaderId") == frame.get("loaderId")))
            for budget in budgets:
                self._call("Emulation.setVirtualTimePolicy", {
                    "policy": "pauseIfNetworkFetchesPending", "budget": budget - spent,
                    "maxVirtualTimeTaskStarvationCount": 9999}, sid)
                self._wait_event("Emulation.virtualTimeBudgetExpired", sid)
                spent = budget
                data.append(self._call("Page.captureScreenshot", {"format": "png"}, sid,
                                       limit=min(self.timeout, CAPTURE_STALL_S))["data"])
                times.append(time.perf_counter() - t0)
        except _Stall:
            stalled = True  # closing the tab would wait on the stalled browser again
            raise
        finally:
            if not stalled:
                self._close_tab(target)
        return data, times


def _page_url(page: str | Path) -> str:
    """``page`` as a URL: an ``http(s)://`` URL as it is, a file as its ``file://`` URI.

    Raises:
        TawexError: no such file.
    """
    if isinstance(page, str) and page.startswith(("http://", "https://")):
        return page
    path = Path(page).resolve()
    if not path.is_file():
        raise TawexError(f"no such page: {path}")
    return path.as_uri()


@dataclass(frozen=True)
class PageDump:
    """Result of :func:`dump_dom`."""

    dom: str
    """The serialised DOM after the page's scripts ran."""
    console: list[str]
    """Every console message Chromium logged (its stderr ``CONSOLE`` lines)."""
    console_errors: list[str]
    """The uncaught exceptions among them (Chromium logs ``console.error`` at the same level
    as ``console.log``; a page that must report those hooks ``console.error`` itself, as the
    patient report does)."""
    command: list[str]
    """The command line used."""


def dump_dom(page: str | Path, budget_ms: int = 5000, block_network: bool = True,
             width: int = 1600, height: int = 900, timeout: float = 90.0,
             exe: str | None = None) -> PageDump:
    """Open a local HTML file in headless Chromium; return its DOM and its console errors.

    Args:
        page: The HTML file.
        budget_ms: Virtual time the page gets to run [ms].
        block_network: Run with DNS and connections blocked.
        width, height: Window size [px] (layout-dependent scripts see it).
        timeout: Kill Chromium after this many seconds.
        exe: Chromium executable (default: :func:`find_chromium`).

    Raises:
        DependencyError: no Chromium found.
        TawexError: no such page, Chromium failed or timed out.
    """
    exe = exe or find_chromium()
    if exe is None:
        raise DependencyError(f"headless Chromium not found: {INSTALL_HINT}")
    path = Path(page).resolve()
    if not path.is_file():
        raise TawexError(f"no such page: {path}")
    with tempfile.TemporaryDirectory(prefix="tawex_chromium_") as tmp:
        cmd = chromium_command(exe, path.as_uri(), None, Path(tmp) / "profile", width, height,
                               budget_ms, block_network)
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                start_new_session=True, cwd=tmp)
        try:
            out, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired as exc:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
            raise TawexError(f"Chromium timed out after {timeout:g} s on {path}") from exc
    text = err.decode(errors="replace")
    if proc.returncode != 0 or not out:
        raise TawexError(f"Chromium failed (exit {proc.returncode}) on {path}: "
                         + " | ".join(text.strip().splitlines()[-5:]))
    # Chromium logs console messages as ``...:CONSOLE:line] "message", source: ...``
    console = [ln for ln in text.splitlines() if ":CONSOLE" in ln]
    errors = [ln for ln in console if ":ERROR:" in ln or "Uncaught" in ln]
    return PageDump(dom=out.decode(errors="replace"), console=console, console_errors=errors,
                    command=cmd)


# --------------------------------------------------------------------------------------------
# pixel checks
# --------------------------------------------------------------------------------------------


def load_rgb(png: str | Path) -> np.ndarray:
    """The image as an ``(H, W, 3)`` uint8 array."""
    from PIL import Image

    with Image.open(png) as im:
        return np.asarray(im.convert("RGB"))


def difference_share(a: np.ndarray, b: np.ndarray, threshold: int = 24) -> float:
    """Share of pixels whose largest channel difference exceeds ``threshold`` (0..255).

    Raises:
        TawexError: the images differ in size.
    """
    if a.shape != b.shape:
        raise TawexError(f"images differ in size: {a.shape} vs {b.shape}")
    d = np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=-1)
    return float(np.mean(d > threshold))


def colour_mask(img: np.ndarray, rgb: tuple[float, float, float], max_angle_deg: float = 5.0,
                min_scale: float = 0.35, max_scale: float = 1.5) -> np.ndarray:
    """Pixels that show the material colour ``rgb`` (0..1) under some shading.

    A lit surface of colour ``c`` shows ``k c`` (diffuse light of intensity ``k``, plus a
    little ambient/specular white): a pixel matches when its RGB vector is within
    ``max_angle_deg`` of ``c`` and its scale ``k`` lies in ``[min_scale, max_scale]``. The
    grey background and the other materials are far outside (skin is 11 deg from grey).
    """
    p = img.reshape(-1, 3).astype(float) / 255.0
    c = np.asarray(rgb, float)
    cn = c / np.linalg.norm(c)
    norm = np.linalg.norm(p, axis=1)
    cosang = (p @ cn) / np.maximum(norm, 1e-9)
    scale = (p @ c) / (c @ c)
    ok = (cosang >= math.cos(math.radians(max_angle_deg))) & (scale >= min_scale) & (
        scale <= max_scale)
    return ok.reshape(img.shape[:2])
