"""Headless Chromium screenshots of the static meshcat pages, and the pixel checks on them.

Chromium runs with a fresh ``--user-data-dir`` (a temporary directory removed afterwards),
no first-run, sync, component updates or background networking. WebGL has no GPU under
headless, so the page is rendered by SwiftShader (``--use-angle=swiftshader
--enable-unsafe-swiftshader``, the software GL that ships with Chromium);
``--virtual-time-budget`` lets the page run its scripts and draw before the screenshot.
With ``block_network`` every host name resolves to nothing and every connection goes to a
dead proxy, so a page that needs the network cannot render.

The Debian packages are ``chromium`` and ``chromium-driver`` (``apt-get install -y chromium
chromium-driver``); set ``TAWEX_CHROMIUM`` to use another binary.
"""

from __future__ import annotations

import math
import os
import shutil
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..exceptions import DependencyError, TawexError
from ..fileio import atomic_path

__all__ = [
    "CHROMIUM_CANDIDATES",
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
    if isinstance(page, str) and page.startswith(("http://", "https://")):
        url = page
    else:
        path = Path(page).resolve()
        if not path.is_file():
            raise TawexError(f"no such page: {path}")
        url = path.as_uri()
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
