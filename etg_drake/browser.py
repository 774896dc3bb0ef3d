"""Headless-Chromium screenshots of replays, and pixel statistics of PNGs.

Used to check that a Meshcat replay (a ``StaticHtml`` file, or the live
``Meshcat.web_url()``) actually draws the robot in a real browser, not merely
that a file exists.  See docs/analysis.md, "Browser replay verification".

Chromium is Debian's ``/usr/bin/chromium`` (``apt-get install -y chromium``),
run headless with software WebGL (SwiftShader).  Two behaviours of that
set-up shape :func:`screenshot`:

* Every software-rendered WebGL frame costs real time, and Meshcat animates
  continuously, so the virtual-time budget is expensive: keep it small
  (1–2 s of virtual time is enough for Meshcat to load and draw).
* On a page with an open WebSocket (the live Meshcat URL) Chromium writes
  the PNG but may never exit.  :func:`screenshot` therefore polls for a
  complete PNG and then ends the browser's process group itself.

PNGs are read with :func:`matplotlib.image.imread` (already a
dependency); :func:`png_complete` checks a file's signature and IEND chunk
without decoding it.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

CHROMIUM = "/usr/bin/chromium"
"""Debian's Chromium; install with ``apt-get update && apt-get install -y chromium``."""

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class BrowserError(RuntimeError):
    """Chromium is missing, failed, or produced no screenshot in time."""


def chromium_path() -> str | None:
    """Path of the Chromium executable if it is installed, else None."""
    if os.access(CHROMIUM, os.X_OK):
        return CHROMIUM
    return None


def chromium_version() -> str:
    """``chromium --version`` output, e.g. "Chromium 156.0.8078.149 built on Debian ..."."""
    exe = _require_chromium()
    out = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=30, check=False)
    return out.stdout.strip()


def _require_chromium() -> str:
    exe = chromium_path()
    if exe is None:
        raise BrowserError(
            f"{CHROMIUM} not found: install Debian's Chromium with "
            "`apt-get update && apt-get install -y chromium`"
        )
    return exe


def _target_url(html_path_or_url: str | os.PathLike[str]) -> str:
    text = os.fspath(html_path_or_url)
    if "://" in text:
        return text
    path = Path(text).resolve()
    if not path.is_file():
        raise FileNotFoundError(f"no such HTML file: {path}")
    return path.as_uri()


def png_complete(path: Path) -> bool:
    """True if ``path`` holds a whole PNG (signature first, IEND chunk last)."""
    try:
        size = path.stat().st_size
        if size < len(PNG_SIGNATURE) + 12:
            return False
        with path.open("rb") as fh:
            head = fh.read(len(PNG_SIGNATURE))
            fh.seek(size - 12)
            tail = fh.read(12)
    except OSError:
        return False
    return head == PNG_SIGNATURE and tail[4:8] == b"IEND"


def _end_group(proc: subprocess.Popen[bytes]) -> None:
    """Terminate the process group we started for ``proc`` (its pid is the group id)."""
    for sig, wait in ((signal.SIGTERM, 3.0), (signal.SIGKILL, 5.0)):
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, sig)
        try:
            proc.wait(timeout=wait)
            # The leader is gone; give stragglers in the group the same signal.
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            return
        except subprocess.TimeoutExpired:
            continue


def chromium_command(
    url: str,
    png_path: Path,
    user_data_dir: Path,
    *,
    width: int,
    height: int,
    budget_ms: int,
    extra_args: Sequence[str] = (),
) -> list[str]:
    """The Chromium command line :func:`screenshot` runs."""
    return [
        _require_chromium(),
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--use-gl=swiftshader",
        "--enable-unsafe-swiftshader",
        f"--virtual-time-budget={int(budget_ms)}",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--hide-scrollbars",
        f"--user-data-dir={user_data_dir}",
        f"--screenshot={png_path}",
        f"--window-size={int(width)},{int(height)}",
        *extra_args,
        url,
    ]


def screenshot(
    html_path_or_url: str | os.PathLike[str],
    png_path: str | os.PathLike[str],
    *,
    width: int = 1280,
    height: int = 800,
    budget_ms: int = 10000,
    timeout_s: float | None = None,
    extra_args: Sequence[str] = (),
    retries: int = 0,
) -> Path:
    """Screenshot a local HTML file or a URL with headless Chromium; return the PNG path.

    ``budget_ms`` is Chromium's ``--virtual-time-budget``.  On software WebGL
    an animating page (Meshcat) pays real time for every frame of virtual
    time, so for Meshcat pages pass 1000–2000 ms; the 10 s default suits
    static pages.  ``timeout_s`` is a wall-clock limit per attempt (default
    ``30 + budget_ms / 100`` s); past it the browser is ended and, after
    ``retries`` more attempts, :class:`BrowserError` raised with the tail of
    Chromium's output.  Retrying helps because software-WebGL Chromium now
    and then stalls under virtual time (seen 2 in 16 runs at 1280×800 on a
    loaded 2-core machine, 0 in 14 at 640×400).  A fresh temporary profile
    is used every attempt.
    """
    _require_chromium()  # a missing browser is not worth retrying
    for attempt in range(retries + 1):
        try:
            return _screenshot_once(
                html_path_or_url, png_path, width, height, budget_ms, timeout_s, tuple(extra_args)
            )
        except BrowserError:
            if attempt == retries:
                raise
    raise AssertionError("unreachable")


def _screenshot_once(
    html_path_or_url: str | os.PathLike[str],
    png_path: str | os.PathLike[str],
    width: int,
    height: int,
    budget_ms: int,
    timeout_s: float | None,
    extra_args: tuple[str, ...],
) -> Path:
    url = _target_url(html_path_or_url)
    out = Path(png_path).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    out.unlink(missing_ok=True)
    limit = 30.0 + budget_ms / 100.0 if timeout_s is None else float(timeout_s)
    with tempfile.TemporaryDirectory(prefix="etg-chromium-") as tmp:
        profile = Path(tmp) / "profile"
        log_path = Path(tmp) / "chromium.log"
        cmd = chromium_command(
            url, out, profile, width=width, height=height, budget_ms=budget_ms, extra_args=extra_args
        )
        with log_path.open("wb") as log:
            proc = subprocess.Popen(
                cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
            )
            start = time.monotonic()
            try:
                while True:
                    if png_complete(out):
                        # Written: Chromium may linger (open WebSocket); let it exit briefly, then end it.
                        with contextlib.suppress(subprocess.TimeoutExpired):
                            proc.wait(timeout=1.0)
                        break
                    if proc.poll() is not None:
                        break
                    if time.monotonic() - start > limit:
                        break
                    time.sleep(0.05)
            finally:
                _end_group(proc)
        if not png_complete(out):
            tail = log_path.read_text(errors="replace")[-2000:]
            elapsed = time.monotonic() - start
            raise BrowserError(
                f"chromium produced no screenshot of {url} after {elapsed:.1f} s "
                f"(exit code {proc.returncode}); last output:\n{tail}"
            )
    return out


# ---------------------------------------------------------------- PNG reading


def read_png(path: str | os.PathLike[str]) -> NDArray[np.uint8]:
    """Decode a PNG into an (H, W, C) uint8 array (C = 3 or 4), with :func:`matplotlib.image.imread`."""
    from matplotlib import image as mpimg

    with Path(path).open("rb") as fh:
        head = fh.read(len(PNG_SIGNATURE))
    if head != PNG_SIGNATURE:
        raise ValueError(f"{path}: not a PNG file")
    data = np.asarray(mpimg.imread(os.fspath(path), format="png"))
    if data.dtype != np.uint8:  # imread gives floats in [0, 1] for PNGs
        data = np.clip(np.rint(data * 255.0), 0, 255).astype(np.uint8)
    if data.ndim == 2:
        data = data[..., None]
    return data


def _rgb(image: NDArray[np.uint8]) -> NDArray[np.int16]:
    if image.shape[2] == 1:
        image = np.repeat(image, 3, axis=2)
    return image[..., :3].astype(np.int16)


def count_colour_pixels(png: str | os.PathLike[str], rgb: Sequence[float], tol: float) -> int:
    """Number of pixels within ``tol`` (max-channel distance, 0–255 scale) of ``rgb``.

    ``rgb`` is either 0–255 integers or 0–1 floats (as in an SDF
    ``<diffuse>``); values all ≤ 1 are read as the latter.
    """
    target = np.asarray(rgb, dtype=float)[:3]
    if np.all(target <= 1.0):
        target = target * 255.0
    image = _rgb(read_png(png))
    dist = np.max(np.abs(image - target[None, None, :]), axis=2)
    return int(np.count_nonzero(dist <= tol))


def count_hue_pixels(
    png: str | os.PathLike[str],
    rgb: Sequence[float],
    *,
    hue_tol_deg: float = 12.0,
    min_saturation: float = 0.5,
) -> int:
    """Pixels whose hue is within ``hue_tol_deg`` of ``rgb``'s and whose saturation ≥ ``min_saturation``.

    Shading changes a lit surface's brightness, not its hue, so this counts
    a coloured part (e.g. the orange arm) under any lighting.
    """
    target = np.asarray(rgb, dtype=float)[:3]
    if np.all(target <= 1.0):
        target = target * 255.0
    hue_t, _, _ = _hsv(target[None, None, :])
    hue, sat, _ = _hsv(_rgb(read_png(png)).astype(float))
    dh = np.abs((hue - hue_t + 180.0) % 360.0 - 180.0)
    return int(np.count_nonzero((dh <= hue_tol_deg) & (sat >= min_saturation)))


def _hsv(rgb: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    mx = np.max(rgb, axis=-1)
    mn = np.min(rgb, axis=-1)
    delta = mx - mn
    safe = np.where(delta > 0, delta, 1.0)
    hue = np.where(
        mx == r, ((g - b) / safe) % 6.0, np.where(mx == g, (b - r) / safe + 2.0, (r - g) / safe + 4.0)
    )
    hue = np.where(delta > 0, hue * 60.0, 0.0)
    sat = np.where(mx > 0, delta / np.where(mx > 0, mx, 1.0), 0.0)
    return hue, sat, mx / 255.0


def non_background_fraction(png: str | os.PathLike[str], tol: float = 8.0) -> float:
    """Fraction of pixels that differ (max channel > ``tol``) from the image's most common colour.

    0 for a blank image; a rendered scene or a plotted figure gives more.
    """
    image = _rgb(read_png(png))
    flat = image.reshape(-1, 3)
    keys = (flat[:, 0].astype(np.int64) << 16) | (flat[:, 1].astype(np.int64) << 8) | flat[:, 2]
    values, counts = np.unique(keys, return_counts=True)
    bg = int(values[np.argmax(counts)])
    background = np.array([(bg >> 16) & 0xFF, (bg >> 8) & 0xFF, bg & 0xFF], dtype=np.int16)
    dist = np.max(np.abs(flat - background[None, :]), axis=1)
    return float(np.count_nonzero(dist > tol)) / float(flat.shape[0])


def which_chromium() -> str | None:
    """Chromium on PATH (``chromium``), for diagnostics; :data:`CHROMIUM` is what is used."""
    return shutil.which("chromium")
