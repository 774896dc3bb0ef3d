"""Test tooling: headless-Chromium screenshots of replays and live views, and pixel statistics of PNGs.

Used by the tests to check that a Meshcat replay (a ``StaticHtml`` file, or
the live ``Meshcat.web_url()``) actually draws the robot in a real browser,
not merely that a file exists.  See docs/analysis.md, "Browser replay
verification".  Users never call this, so it lives under ``tests/``.

Chromium is Debian's ``/usr/bin/chromium`` (``apt-get install -y chromium``),
driven by Playwright (the ``playwright`` package of the ``test`` extra; its
own browser downloads are never used: ``executable_path`` points at the
system Chromium).  :func:`screenshot` opens the page in a fixed viewport,
waits for its load event, lets it draw for ``settle_s`` seconds of wall-clock
time and captures the viewport.

PNGs are read with :func:`matplotlib.image.imread` (already a dependency).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray
from playwright.sync_api import Error as PlaywrightError
from playwright.sync_api import Page

CHROMIUM = "/usr/bin/chromium"
"""Debian's Chromium; install with ``apt-get update && apt-get install -y chromium``."""

CHROMIUM_ARGS = (
    "--no-sandbox",
    "--disable-gpu",
    "--use-gl=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--hide-scrollbars",
)
"""Software WebGL, and no background connections (this machine's network is closed)."""

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

POLL_S = 0.5
"""Seconds between captures while waiting for ``ready``."""

CAPTURE_S = 10.0
"""Seconds a capture may take even when the deadline is nearer or past.

The deadline bounds the waiting (for the load, for ``ready``, for
``until``); the capture that ends it still gets this long, so a wait that
runs to its deadline is not reported as a failed screenshot."""


class BrowserError(RuntimeError):
    """Chromium is missing, failed, or produced no screenshot in time."""


def chromium_path() -> str | None:
    """Path of the Chromium executable if it is installed, else None."""
    return CHROMIUM if os.access(CHROMIUM, os.X_OK) else None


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
        data = path.read_bytes()
    except OSError:
        return False
    return data.startswith(PNG_SIGNATURE) and len(data) >= len(PNG_SIGNATURE) + 12 and data[-8:-4] == b"IEND"


def screenshot(
    html_path_or_url: str | os.PathLike[str],
    png_path: str | os.PathLike[str],
    *,
    width: int = 1280,
    height: int = 800,
    settle_s: float = 2.0,
    timeout_s: float = 60.0,
    ready: Callable[[Path], bool] | None = None,
    retries: int = 0,
) -> Path:
    """Screenshot a local HTML file or a URL with headless Chromium; return the PNG path.

    The page is opened in a ``width`` × ``height`` viewport; after its load
    event and ``settle_s`` more seconds (wall clock) the viewport is
    captured.  With ``ready`` given, captures repeat every :data:`POLL_S`
    seconds until ``ready(png)`` is true; if it never is before the
    deadline, the last capture is returned for the caller to judge.
    ``timeout_s`` bounds each attempt's waiting (a capture still gets
    :data:`CAPTURE_S`); after ``retries`` more attempts (each
    in a fresh browser) :class:`BrowserError` is raised with the reason.
    """
    out = Path(png_path).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)

    def capture(page: Page, deadline: float) -> Path:
        while True:
            _capture_png(page, out, deadline)
            if ready is None or ready(out) or time.monotonic() + POLL_S > deadline:
                return out
            time.sleep(POLL_S)

    for attempt in range(retries + 1):
        out.unlink(missing_ok=True)
        try:
            return _on_page(html_path_or_url, width, height, settle_s, timeout_s, capture, "screenshot")
        except BrowserError:
            out.unlink(missing_ok=True)
            if attempt == retries:
                raise
    raise AssertionError("unreachable")


def page_value(
    url: str,
    expression: str,
    *,
    until: Callable[[Any], bool] = bool,
    png_path: str | os.PathLike[str] | None = None,
    width: int = 1280,
    height: int = 800,
    settle_s: float = 1.0,
    timeout_s: float = 60.0,
) -> Any:
    """The value of the JavaScript ``expression`` on the page at ``url``, once ``until(value)`` holds.

    The expression is evaluated (it must give JSON; an exception gives None)
    every :data:`POLL_S` seconds after the load event and ``settle_s``; the
    last value is returned at the deadline if ``until`` never held, for the
    caller to judge.  With ``png_path`` the viewport is also captured when
    the value is taken (given :data:`CAPTURE_S`, even at the deadline).
    E.g. the frames of a live Meshcat's published recording: ``viewer.animator.duration``.
    """
    out = Path(png_path).resolve() if png_path is not None else None

    def evaluate(page: Page, deadline: float) -> Any:
        while True:
            try:
                value = page.evaluate(expression)
            except PlaywrightError:  # the expression threw on the page
                value = None
            if until(value) or time.monotonic() + POLL_S > deadline:
                if out is not None:
                    _capture_png(page, out, deadline)
                return value
            time.sleep(POLL_S)

    return _on_page(url, width, height, settle_s, timeout_s, evaluate, "value")


_T = TypeVar("_T")


def _left_ms(deadline: float) -> float:
    return max(1.0, (deadline - time.monotonic()) * 1000.0)


def _on_page(
    html_path_or_url: str | os.PathLike[str],
    width: int,
    height: int,
    settle_s: float,
    timeout_s: float,
    act: Callable[[Page, float], _T],
    what: str,
) -> _T:
    """Open the page in a fresh headless Chromium, wait for load and ``settle_s``; return ``act``'s result.

    ``act(page, deadline)`` does the work; any failure before the deadline
    of ``timeout_s`` raises :class:`BrowserError` naming ``what``.
    """
    from playwright.sync_api import sync_playwright

    exe = _require_chromium()
    url = _target_url(html_path_or_url)
    start = time.monotonic()
    deadline = start + float(timeout_s)
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(
                executable_path=exe, headless=True, args=list(CHROMIUM_ARGS), timeout=_left_ms(deadline)
            )
            try:
                page = browser.new_page(viewport={"width": int(width), "height": int(height)})
                page.goto(url, wait_until="load", timeout=_left_ms(deadline))
                time.sleep(max(0.0, min(settle_s, deadline - time.monotonic())))
                return act(page, deadline)
            finally:
                browser.close()
    except (PlaywrightError, OSError, ValueError) as exc:
        raise BrowserError(
            f"chromium produced no {what} of {url} after {time.monotonic() - start:.1f} s ({exc})"
        ) from exc


def _capture_png(page: Page, out: Path, deadline: float) -> None:
    """The viewport as a PNG at ``out``, written whole or not at all.

    It may take until the deadline, and at least :data:`CAPTURE_S`."""
    part = out.with_name(out.name + ".part")
    page.screenshot(path=str(part), type="png", timeout=max(_left_ms(deadline), CAPTURE_S * 1000.0))
    part.replace(out)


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


def _target_rgb(rgb: Sequence[float]) -> NDArray[np.float64]:
    """``rgb`` as 0–255 floats; values all ≤ 1 are read as 0–1 (as in an SDF ``<diffuse>``)."""
    target = np.asarray(rgb, dtype=float)[:3]
    return target * 255.0 if np.all(target <= 1.0) else target


def count_colour_pixels(png: str | os.PathLike[str], rgb: Sequence[float], tol: float) -> int:
    """Number of pixels within ``tol`` (max-channel distance, 0–255 scale) of ``rgb``."""
    image = _rgb(read_png(png))
    dist = np.max(np.abs(image - _target_rgb(rgb)[None, None, :]), axis=2)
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
    hue_t, _ = _hue_saturation(_target_rgb(rgb)[None, None, :])
    hue, sat = _hue_saturation(_rgb(read_png(png)).astype(float))
    dh = np.abs((hue - hue_t + 180.0) % 360.0 - 180.0)
    return int(np.count_nonzero((dh <= hue_tol_deg) & (sat >= min_saturation)))


def _hue_saturation(rgb: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """HSV hue (degrees) and saturation of an (..., 3) array of 0–255 floats."""
    from matplotlib.colors import rgb_to_hsv

    hsv = rgb_to_hsv(np.clip(rgb / 255.0, 0.0, 1.0))
    return hsv[..., 0] * 360.0, hsv[..., 1]


def non_background_fraction(png: str | os.PathLike[str], tol: float = 8.0) -> float:
    """Fraction of pixels that differ (max channel > ``tol``) from the image's most common colour.

    0 for a blank image; a rendered scene or a plotted figure gives more.
    """
    flat = _rgb(read_png(png)).reshape(-1, 3)
    colours, counts = np.unique(flat, axis=0, return_counts=True)
    background = colours[np.argmax(counts)]
    dist = np.max(np.abs(flat - background[None, :]), axis=1)
    return float(np.count_nonzero(dist > tol)) / float(flat.shape[0])
