"""The replay in a real browser: headless Chromium must draw the robot, from the HTML file and live.

Needs Debian's ``/usr/bin/chromium`` (``apt-get install -y chromium``).
Without it the tests skip, except under ``CI`` where they fail.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import browser
import numpy as np
import pytest

from etg_drake.plant.sdf import ARM_JOINTS, DEFAULT_SDF_PATH

Q0 = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -math.pi / 8, math.pi / 8, 0.0])
TARGET = np.array([0.55, 0.35, 0.3])
WIDTH, HEIGHT = 640, 400
SHOT = {"width": WIDTH, "height": HEIGHT, "settle_s": 2.0, "timeout_s": 45.0, "retries": 1}
MIN_ARM_FRACTION = 0.003  # of the pixels: the orange arm covers ~1.1% (an empty viewer: 0.02%)


def _require_chromium() -> None:
    if browser.chromium_path() is None:
        if os.environ.get("CI"):
            pytest.fail(f"{browser.CHROMIUM} is missing under CI: apt-get install -y chromium")
        pytest.skip(f"{browser.CHROMIUM} not installed (apt-get install -y chromium); CI would fail here")


def _sdf_colours() -> list[tuple[float, float, float]]:
    """The distinct diffuse colours of the model's visuals."""
    found = re.findall(r"<diffuse>([\d.]+) ([\d.]+) ([\d.]+) [\d.]+</diffuse>", DEFAULT_SDF_PATH.read_text())
    return sorted({(float(r), float(g), float(b)) for r, g, b in found})


def _arm_colour() -> tuple[float, float, float]:
    """The most saturated visual colour of the SDF: the youBot-orange arm links."""
    return max(_sdf_colours(), key=lambda c: max(c) - min(c))


@dataclass
class Run:
    meshcat: object
    html: Path
    seconds: float


def _drive(meshcat: object, seconds: float, html: Path | None) -> np.ndarray:
    """Build the plant with Meshcat, push the wheels for ``seconds``; record to ``html`` if given.

    Returns the tip positions every 50 ms.
    """
    from pydrake.systems.analysis import Simulator

    from etg_drake.plant.youbot import build_plant_diagram
    from etg_drake.replay import draw_target_and_path, look_at, record_replay

    diagram, yb = build_plant_diagram(meshcat=meshcat, accelerometer=False)  # type: ignore[arg-type]
    ctx = diagram.CreateDefaultContext()
    pc = yb.plant.GetMyMutableContextFromRoot(ctx)
    yb.plant.SetPositionsAndVelocities(pc, yb.from_paper(Q0, np.zeros(9)))
    diagram.get_input_port(0).FixValue(ctx, np.array([0.2, 0.1, 0.0, 0.0, 0.0, 0.0]))
    for name in ARM_JOINTS:  # no arm torques here: hold the arm joints, as the plant tests do
        yb.plant.GetJointByName(name).Lock(pc)
    look_at(meshcat, [0.75, -0.75, 0.6], [0.3, 0.05, 0.2])  # type: ignore[arg-type]
    sim = Simulator(diagram, ctx)
    tips = []
    recorder = record_replay(diagram, meshcat, html) if html is not None else contextlib.nullcontext()  # type: ignore[arg-type]
    with recorder:
        for t in np.arange(0.05, seconds + 1e-9, 0.05):
            sim.AdvanceTo(t)
            tips.append(yb.tip_position(pc))
        draw_target_and_path(meshcat, TARGET, np.array(tips))  # type: ignore[arg-type]
    return np.array(tips)


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Run]:
    _require_chromium()
    from etg_drake.live import start_meshcat

    start = time.perf_counter()
    meshcat = start_meshcat()
    html = tmp_path_factory.mktemp("replay") / "replay.html"
    tips = _drive(meshcat, 0.5, html)
    assert html.is_file()
    assert np.linalg.norm(tips[-1] - tips[0]) > 1e-3  # the wheel torque moved the robot
    yield Run(meshcat, html, time.perf_counter() - start)


def _arm_drawn(png: Path) -> bool:
    """``screenshot``'s ready test: enough orange arm pixels (a slow machine may need another frame)."""
    return browser.count_hue_pixels(png, _arm_colour()) > MIN_ARM_FRACTION * WIDTH * HEIGHT


def _check_robot_drawn(png: Path) -> dict[str, float]:
    image = browser.read_png(png)
    assert image.shape[:2] == (HEIGHT, WIDTH)
    total = WIDTH * HEIGHT
    arm = browser.count_hue_pixels(png, _arm_colour())
    target = browser.count_hue_pixels(png, (0.85, 0.1, 0.1), hue_tol_deg=10.0)
    nonbg = browser.non_background_fraction(png)
    figures = {"arm_px": arm, "arm_fraction": arm / total, "target_px": target, "non_background": nonbg}
    print(png.name, figures)
    assert arm / total > MIN_ARM_FRACTION, figures
    assert target > 20, figures  # the red target sphere of draw_target_and_path
    return figures


def test_replay_html_from_disk_draws_the_robot(run: Run, tmp_path: Path) -> None:
    html = run.html.read_text()
    assert len(html) > 100_000 and "<html" in html.lower()
    png = browser.screenshot(run.html, tmp_path / "replay.png", ready=_arm_drawn, **SHOT)
    _check_robot_drawn(png)


def test_live_meshcat_url_draws_the_robot(tmp_path: Path) -> None:
    """The live viewer after a short run, without a recording.

    The recording is the HTML file's business (the test above); here the
    live page must show the plant's last published pose.
    """
    _require_chromium()
    from etg_drake.live import start_meshcat

    meshcat = start_meshcat()
    _drive(meshcat, 0.3, None)
    png = browser.screenshot(meshcat.web_url(), tmp_path / "live.png", ready=_arm_drawn, **SHOT)
    _check_robot_drawn(png)


def test_an_empty_scene_has_no_robot_colours(tmp_path: Path) -> None:
    """Control: the pixel test does tell a drawn robot from an empty viewer."""
    _require_chromium()
    from etg_drake.live import start_meshcat
    from etg_drake.replay import write_static_html

    empty = start_meshcat()
    html = write_static_html(empty, tmp_path / "empty.html")
    png = browser.screenshot(html, tmp_path / "empty.png", **SHOT)
    arm = browser.count_hue_pixels(png, _arm_colour())
    print("empty", arm)
    assert arm < 0.1 * MIN_ARM_FRACTION * WIDTH * HEIGHT


def test_missing_chromium_is_a_clear_error(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setattr(browser, "CHROMIUM", str(tmp_path / "no-such-chromium"))
    (tmp_path / "x.html").write_text("<html></html>")
    with pytest.raises(browser.BrowserError, match="apt-get install -y chromium"):
        browser.screenshot(tmp_path / "x.html", tmp_path / "x.png")


def test_png_helpers_on_a_known_image(tmp_path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 1), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.0, 0.5, 1.0))
    ax.set_axis_off()
    ax.add_patch(
        __import__("matplotlib.patches", fromlist=["Rectangle"]).Rectangle((0, 0), 1, 1, color=(1, 0.5, 0))
    )
    path = tmp_path / "half.png"
    fig.savefig(path, dpi=100, facecolor="white")
    assert browser.png_complete(path)
    assert browser.read_png(path).shape[:2] == (100, 200)
    assert browser.count_colour_pixels(path, (255, 128, 0), tol=3) == pytest.approx(100 * 100, rel=0.03)
    assert browser.count_hue_pixels(path, (1.0, 0.5, 0.0)) == pytest.approx(100 * 100, rel=0.03)
    assert browser.non_background_fraction(path) == pytest.approx(0.5, abs=0.02)
    truncated = tmp_path / "cut.png"
    truncated.write_bytes(path.read_bytes()[:-20])
    assert not browser.png_complete(truncated)


def test_a_page_that_never_loads_ends_in_a_browser_error_by_the_deadline(tmp_path: Path) -> None:
    """A server that accepts and never answers: the load event never comes; the deadline ends it."""
    _require_chromium()
    import socket

    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen()
        url = f"http://127.0.0.1:{server.getsockname()[1]}/"
        start = time.monotonic()
        with pytest.raises(browser.BrowserError, match=r"no screenshot of http://127\.0\.0\.1"):
            browser.screenshot(url, tmp_path / "never.png", width=320, height=200, timeout_s=4.0)
        elapsed = time.monotonic() - start
    assert elapsed < 4.0 + 15.0, elapsed  # the deadline, plus ending the browser (3 s TERM, 5 s KILL)
    assert not (tmp_path / "never.png").exists()


def test_page_value_waits_for_the_value_and_reports_a_throwing_expression_as_none(tmp_path: Path) -> None:
    _require_chromium()
    page = tmp_path / "late.html"
    page.write_text(
        "<html><body><script>setTimeout(() => { window.late = 42; }, 1500);</script></body></html>"
    )
    start = time.monotonic()
    assert browser.page_value(page.as_uri(), "window.late", settle_s=0.0, timeout_s=30.0) == 42
    assert time.monotonic() - start >= 1.5  # it waited for the page's timer, not the first evaluation
    png = tmp_path / "late.png"
    start = time.monotonic()

    def judged_past_the_deadline(value: object) -> bool:
        time.sleep(max(0.0, start + 11.0 - time.monotonic()))  # a wait that outlasts timeout_s=10
        return False

    value = browser.page_value(
        page.as_uri(),
        "no_such_name.x",
        until=judged_past_the_deadline,
        settle_s=0.0,
        timeout_s=10.0,
        png_path=png,
        width=320,
        height=200,
    )
    assert value is None  # the expression threw on the page, until the deadline
    # the capture after the deadline still had its own CAPTURE_S (CI once gave it 1 ms and failed)
    assert browser.read_png(png).shape[:2] == (200, 320)
