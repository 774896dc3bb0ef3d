"""Headless-Chromium screenshots of replays, and pixel statistics of PNGs.

Used to check that a Meshcat replay (a ``StaticHtml`` file, or the live
``Meshcat.web_url()``) actually draws the robot in a real browser, not merely
that a file exists.  See docs/analysis.md, "Browser replay verification".

Chromium is Debian's ``/usr/bin/chromium`` (``apt-get install -y chromium``),
run headless with software WebGL (SwiftShader) and driven over the DevTools
protocol on a pipe (``--remote-debugging-pipe``: JSON messages ended by a NUL
byte on file descriptors 3 and 4, so nothing beyond the standard library is
needed).  :func:`screenshot` opens the page, waits for its load event, lets
it draw for ``settle_s`` seconds of wall-clock time and captures the
viewport with ``Page.captureScreenshot``.

Why not ``--screenshot`` with ``--virtual-time-budget``: Meshcat animates
without end, and every software-rendered frame of virtual time costs real
time; on a loaded 2-core CI machine that stalled the browser past 25 s twice
in a row (both attempts of a test).  Wall-clock waiting has no such mode.

PNGs are read with :func:`matplotlib.image.imread` (already a
dependency); :func:`png_complete` checks a file's signature and IEND chunk
without decoding it.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import select
import shutil
import signal
import subprocess
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from etg_drake.io import write_bytes_atomic

CHROMIUM = "/usr/bin/chromium"
"""Debian's Chromium; install with ``apt-get update && apt-get install -y chromium``."""

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

POLL_S = 0.5
"""Seconds between captures while waiting for ``ready``."""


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
    user_data_dir: Path, *, width: int, height: int, extra_args: Sequence[str] = ()
) -> list[str]:
    """The Chromium command line :func:`screenshot` runs (the page is opened over DevTools)."""
    return [
        _require_chromium(),
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--use-gl=swiftshader",
        "--enable-unsafe-swiftshader",
        "--remote-debugging-pipe",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--hide-scrollbars",
        f"--user-data-dir={user_data_dir}",
        f"--window-size={int(width)},{int(height)}",
        *extra_args,
        "about:blank",
    ]


class _DevTools:
    """A DevTools-protocol client on Chromium's ``--remote-debugging-pipe`` (fd 3 in, fd 4 out)."""

    def __init__(self, cmd: list[str], log: Any) -> None:
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()

        def wire_fds() -> None:  # in the child: the pipe ends on fds 3 and 4, inheritable
            read_end, write_end = os.dup(to_child_r), os.dup(from_child_w)
            os.dup2(read_end, 3)
            os.dup2(write_end, 4)

        try:
            self.proc = subprocess.Popen(
                cmd,
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
                preexec_fn=wire_fds,
                close_fds=False,
                start_new_session=True,
            )
        finally:
            os.close(to_child_r)
            os.close(from_child_w)
        self._buffer = b""
        self._next_id = 0
        self.events: list[str] = []

    def close(self) -> None:
        with contextlib.suppress(OSError):
            self.call("Browser.close", deadline=time.monotonic() + 2.0)
        _end_group(self.proc)
        for fd in (self._to_child, self._from_child):
            with contextlib.suppress(OSError):
                os.close(fd)

    def _receive(self, deadline: float) -> dict[str, Any]:
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no DevTools message before the deadline")
            ready, _, _ = select.select([self._from_child], [], [], left)
            if ready:
                chunk = os.read(self._from_child, 1 << 20)
                if not chunk:
                    raise BrowserError(f"chromium closed its DevTools pipe (exit code {self.proc.poll()})")
                self._buffer += chunk
        message, _, self._buffer = self._buffer.partition(b"\0")
        result: dict[str, Any] = json.loads(message)
        return result

    def call(
        self,
        method: str,
        params: dict[str, Any] | None = None,
        *,
        session: str | None = None,
        deadline: float,
    ) -> dict[str, Any]:
        """Send one command and return its ``result``; events that arrive meanwhile are noted by name."""
        self._next_id += 1
        message: dict[str, Any] = {"id": self._next_id, "method": method, "params": params or {}}
        if session is not None:
            message["sessionId"] = session
        os.write(self._to_child, json.dumps(message).encode() + b"\0")
        while True:
            reply = self._receive(deadline)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise BrowserError(f"DevTools {method} failed: {reply['error']}")
                result: dict[str, Any] = reply.get("result", {})
                return result
            if "method" in reply:
                self.events.append(str(reply["method"]))

    def wait_event(self, name: str, deadline: float) -> None:
        while name not in self.events:
            reply = self._receive(deadline)
            if "method" in reply:
                self.events.append(str(reply["method"]))


def screenshot(
    html_path_or_url: str | os.PathLike[str],
    png_path: str | os.PathLike[str],
    *,
    width: int = 1280,
    height: int = 800,
    settle_s: float = 2.0,
    timeout_s: float = 60.0,
    ready: Callable[[Path], bool] | None = None,
    extra_args: Sequence[str] = (),
    retries: int = 0,
) -> Path:
    """Screenshot a local HTML file or a URL with headless Chromium; return the PNG path.

    The page is opened in a ``width`` × ``height`` viewport; after its load
    event and ``settle_s`` more seconds (wall clock) the viewport is
    captured.  With ``ready`` given, captures repeat every
    :data:`POLL_S` seconds until ``ready(png)`` is true; if it never is
    before the deadline, the last capture is returned for the caller to
    judge.  ``timeout_s`` bounds each attempt: past it the browser is ended
    and, after ``retries`` more attempts (each with a fresh profile),
    :class:`BrowserError` is raised with the tail of Chromium's output.
    """
    _require_chromium()  # a missing browser is not worth retrying
    for attempt in range(retries + 1):
        try:
            return _screenshot_once(
                _target_url(html_path_or_url),
                Path(png_path).resolve(),
                width,
                height,
                settle_s,
                timeout_s,
                ready,
                tuple(extra_args),
            )
        except BrowserError:
            if attempt == retries:
                raise
    raise AssertionError("unreachable")


def _screenshot_once(
    url: str,
    out: Path,
    width: int,
    height: int,
    settle_s: float,
    timeout_s: float,
    ready: Callable[[Path], bool] | None,
    extra_args: tuple[str, ...],
) -> Path:
    out.parent.mkdir(parents=True, exist_ok=True)
    out.unlink(missing_ok=True)

    def capture(browser: _DevTools, session: str, deadline: float) -> None:
        while True:
            _capture_png(browser, session, out, deadline)
            if ready is None or ready(out) or time.monotonic() + POLL_S > deadline:
                return
            time.sleep(POLL_S)

    _on_page(url, width, height, settle_s, timeout_s, extra_args, capture, lambda: png_complete(out))
    return out


_T = TypeVar("_T")


def _on_page(
    url: str,
    width: int,
    height: int,
    settle_s: float,
    timeout_s: float,
    extra_args: tuple[str, ...],
    act: Callable[[_DevTools, str, float], _T],
    succeeded: Callable[[], bool] = lambda: True,
    what: str = "screenshot",
) -> _T:
    """Open ``url`` in a fresh headless Chromium, wait for load and ``settle_s``, return ``act``'s result.

    ``act(browser, session, deadline)`` does the work; a failure (or
    ``succeeded()`` false afterwards) raises :class:`BrowserError` naming ``what``.
    """
    start = time.monotonic()
    deadline = start + float(timeout_s)
    with tempfile.TemporaryDirectory(prefix="etg-chromium-") as tmp:
        log_path = Path(tmp) / "chromium.log"
        cmd = chromium_command(Path(tmp) / "profile", width=width, height=height, extra_args=extra_args)
        result: list[_T] = []
        with log_path.open("wb") as log:
            browser = _DevTools(cmd, log)
            try:
                session = _open(browser, url, width, height, settle_s, deadline)
                result.append(act(browser, session, deadline))
            except (TimeoutError, BrowserError, OSError, ValueError) as exc:
                problem: Exception | None = exc
            else:
                problem = None
            finally:
                browser.close()
        if problem is not None or not succeeded():
            tail = log_path.read_text(errors="replace")[-2000:]
            raise BrowserError(
                f"chromium produced no {what} of {url} after {time.monotonic() - start:.1f} s "
                f"({problem or 'no PNG'}; exit code {browser.proc.returncode}); last output:\n{tail}"
            )
    return result[0]


def _open(browser: _DevTools, url: str, width: int, height: int, settle_s: float, deadline: float) -> str:
    """A new page showing ``url`` after its load event and ``settle_s`` more seconds; its session id."""
    target = browser.call("Target.createTarget", {"url": "about:blank"}, deadline=deadline)["targetId"]
    session = browser.call("Target.attachToTarget", {"targetId": target, "flatten": True}, deadline=deadline)[
        "sessionId"
    ]
    metrics = {"width": int(width), "height": int(height), "deviceScaleFactor": 1, "mobile": False}
    browser.call("Emulation.setDeviceMetricsOverride", metrics, session=session, deadline=deadline)
    browser.call("Page.enable", session=session, deadline=deadline)
    browser.events.clear()
    browser.call("Page.navigate", {"url": url}, session=session, deadline=deadline)
    browser.wait_event("Page.loadEventFired", deadline)
    time.sleep(max(0.0, min(settle_s, deadline - time.monotonic())))
    return str(session)


def _capture_png(browser: _DevTools, session: str, out: Path, deadline: float) -> None:
    shot = browser.call("Page.captureScreenshot", {"format": "png"}, session=session, deadline=deadline)
    write_bytes_atomic(out, base64.b64decode(shot["data"]))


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
    extra_args: Sequence[str] = (),
) -> Any:
    """The value of the JavaScript ``expression`` on the page at ``url``, once ``until(value)`` holds.

    The expression is evaluated (``Runtime.evaluate``, by value: it must give
    JSON) every :data:`POLL_S` seconds after the load event and ``settle_s``;
    the last value is returned at the deadline if ``until`` never held, for
    the caller to judge.  With ``png_path`` the viewport is also captured
    when the value is taken.  E.g. the frames of a live Meshcat's published
    recording: ``viewer.animator.duration``.
    """
    _require_chromium()
    out = Path(png_path).resolve() if png_path is not None else None

    def evaluate(browser: _DevTools, session: str, deadline: float) -> Any:
        while True:
            reply = browser.call(
                "Runtime.evaluate",
                {"expression": expression, "returnByValue": True},
                session=session,
                deadline=deadline,
            )
            value = None if "exceptionDetails" in reply else reply.get("result", {}).get("value")
            if until(value) or time.monotonic() + POLL_S > deadline:
                if out is not None:
                    _capture_png(browser, session, out, deadline)
                return value
            time.sleep(POLL_S)

    done = (lambda: png_complete(out)) if out is not None else (lambda: True)
    return _on_page(
        _target_url(url), width, height, settle_s, timeout_s, tuple(extra_args), evaluate, done, "value"
    )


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
