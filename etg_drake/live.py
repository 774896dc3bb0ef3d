"""The live Meshcat view of ``simulate --meshcat`` and ``paper --meshcat``, as Drake's examples behave.

Every Meshcat the project starts is made by :func:`start_meshcat`: it listens on
:data:`LOOPBACK_HOST` (this machine only) unless a host is asked for
(``--meshcat-host HOST``), and warns when that host is not a loopback address,
since Meshcat's viewer has no authentication.  Drake's own default is every
interface.

While a run is simulated it is paced (``--realtime-rate R``, default
:data:`DEFAULT_REALTIME_RATE` with ``--meshcat``; 0 = as fast as possible)
and its visualizer records every frame it publishes.  After the run the
recording is published to the live Meshcat (its "Animations" controls play
and scrub it), the target and the tip's path are drawn, and the command
keeps serving until Ctrl-C (:func:`serve_until_stopped`).  Headless runs are
never paced and never wait.

Usage (what :mod:`etg_drake.cli` does)::

    meshcat = start_meshcat()
    live = LiveRecording(meshcat)
    outcome = run(scenario, meshcat=meshcat, before_start=live.before_start, realtime_rate=1.0)
    live.publish(outcome)
    serve_until_stopped(meshcat)
"""

from __future__ import annotations

import ipaddress
import math
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams, MeshcatVisualizer

from etg_drake.errors import ConfigError

LOOPBACK_HOST = "127.0.0.1"
"""Where every Meshcat of the project listens unless ``--meshcat-host`` says otherwise."""

DEFAULT_REALTIME_RATE = 1.0
"""Pacing of a run with ``--meshcat`` unless ``--realtime-rate`` says otherwise: real time."""

TIP_PATH_STRIDE = 20
"""Every this many logged samples (of ``controller.period``) one point of the drawn tip path."""

SERVING_POLL_S = 0.2
"""How often :func:`serve_until_stopped` looks at its stop flag."""

RECORDING_JS = """(() => {
  const a = viewer.animator;
  if (!a || a.actions.length === 0) return null;
  const frames = a.actions.map(x => Math.max(0, ...x.getClip().tracks.map(t => t.times.length)));
  return {duration: a.duration, tracks: a.actions.length, frames: Math.max(...frames)};
})()"""
"""JavaScript for `browser.page_value` (tests/browser.py) on a live Meshcat page: its published recording
(Meshcat's Animator holds one clip per animated object) as {duration, tracks, frames}, or null."""

SHOW_END_JS = """(() => {
  const a = viewer.animator;
  if (!a || a.duration === 0) return null;
  viewer.gui.open(); a.pause(); a.seek(a.duration); a.display_progress(a.duration);
  return a.duration;
})()"""
"""Opens a live Meshcat page's controls and shows its recording's last frame; gives the duration."""


def realtime_rate(value: float | None, *, meshcat: bool) -> float:
    """The pacing for a run: ``value`` if given (validated), else 1 with Meshcat and 0 without.

    A rate without Meshcat is refused: a headless run is never paced.
    """
    if value is None:
        return DEFAULT_REALTIME_RATE if meshcat else 0.0
    if not meshcat:
        raise ConfigError(
            "--realtime-rate", "paces the live view; use it with --meshcat (headless runs are not paced)"
        )
    if not math.isfinite(value) or value < 0.0:
        raise ConfigError(
            "--realtime-rate", f"must be finite and >= 0 (0 = as fast as possible), got {value}"
        )
    return float(value)


def meshcat_host(value: str | None, *, meshcat: bool) -> str:
    """The host the live view listens on: ``value`` if given (with ``--meshcat``), else :data:`LOOPBACK_HOST`.

    A host without Meshcat is refused, as is an empty one (Drake would read it as every interface).
    """
    if value is None:
        return LOOPBACK_HOST
    if not meshcat:
        raise ConfigError(
            "--meshcat-host",
            "sets where the live view listens; use it with --meshcat (a headless run's replay listens on "
            f"{LOOPBACK_HOST} only)",
        )
    if not value.strip():
        raise ConfigError("--meshcat-host", "must name a host or an address, e.g. 127.0.0.1 or 0.0.0.0")
    return value.strip()


def is_loopback(host: str) -> bool:
    """True for ``localhost`` and the loopback addresses (127.0.0.0/8, ::1)."""
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def start_meshcat(
    host: str = LOOPBACK_HOST, *, warn: Callable[[str], None] = lambda line: print(line, file=sys.stderr)
) -> Meshcat:
    """A Meshcat server listening on ``host`` (loopback by default): every Meshcat of the project.

    A host that is not a loopback address (``0.0.0.0``, ``*``, a name, a LAN address) is warned about:
    anyone who can reach this machine there can open the viewer.
    """
    if not is_loopback(host):
        warn(
            f"warning: Meshcat listens on {host}: anyone who can reach this machine there can open the "
            f"viewer (it has no authentication); without --meshcat-host it listens on {LOOPBACK_HOST} only"
        )
    return Meshcat(MeshcatParams(host=host))


def camera_for(start_tip: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A camera right of and a little behind the way from the start tip to the target, looking at its middle.

    Its distance grows with the way's length L (at least 0.8 m), so that the whole path is in view.
    """
    start, end = np.asarray(start_tip, dtype=float), np.asarray(target, dtype=float)
    middle = 0.5 * (start + end)
    middle[2] = 0.2
    way = end - start
    length = max(0.8, float(np.linalg.norm(way)))
    heading = way[:2] / np.linalg.norm(way[:2]) if np.linalg.norm(way[:2]) > 1e-6 else np.array([1.0, 0.0])
    right = np.array([heading[1], -heading[0]])
    offset = np.concatenate([length * (1.1 * right - 0.4 * heading), [0.7 * length]])
    return middle + offset, middle


class LiveRecording:
    """Records a run's visualizer and publishes the recording, target and tip path to the live Meshcat."""

    def __init__(self, meshcat: Meshcat) -> None:
        self.meshcat = meshcat
        self.visualizer: MeshcatVisualizer | None = None

    def before_start(self, built: Any, simulator: Any) -> None:
        """``simulate.run``'s hook: aim the camera and start recording (frames at the visualizer's rate)."""
        from etg_drake.model import end_effector_position
        from etg_drake.replay import look_at, start_recording

        sc = built.scenario
        self.meshcat.Delete("/etg")
        camera, target = camera_for(end_effector_position(sc.q0_array, sc.robot), sc.target_array)
        look_at(self.meshcat, camera.tolist(), target.tolist())
        self.visualizer = start_recording(built.diagram)

    def publish(self, outcome: Any) -> None:
        """Publish the recording and draw the target and the tip path."""
        from etg_drake.metrics import tip_positions
        from etg_drake.replay import draw_target_and_path, publish_replay

        if self.visualizer is None:
            raise RuntimeError("LiveRecording.publish before the run started (pass before_start to run)")
        publish_replay(self.visualizer, self.meshcat, None)
        sc = outcome.built.scenario
        tips = tip_positions(outcome.log["q"][::TIP_PATH_STRIDE], sc.robot)
        draw_target_and_path(self.meshcat, sc.target_array, tips)


def serve_until_stopped(
    meshcat: Meshcat,
    *,
    what: str = "the run's recording",
    say: Callable[[str], None] = lambda line: print(line, flush=True),
) -> str:
    """Keep the process (and so Meshcat's server) alive until SIGINT or SIGTERM; return the signal's name."""
    from etg_drake.simulate import StopRequest, stop_on_signals

    say(
        f"Meshcat keeps serving {what} at {meshcat.web_url()} "
        "(Animations: play, pause, scrub the time); press Ctrl-C to stop."
    )
    with stop_on_signals(StopRequest()) as stop:
        while not stop.requested:
            time.sleep(SERVING_POLL_S)
    say(f"stopped serving ({stop.signal_name})")
    return stop.signal_name


__all__ = [
    "DEFAULT_REALTIME_RATE",
    "LOOPBACK_HOST",
    "RECORDING_JS",
    "SHOW_END_JS",
    "LiveRecording",
    "is_loopback",
    "meshcat_host",
    "realtime_rate",
    "serve_until_stopped",
    "start_meshcat",
]
