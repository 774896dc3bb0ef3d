"""Meshcat replays of a run: record the visualizer, publish, save a self-contained HTML file.

``Meshcat.StaticHtml()`` embeds the viewer's JavaScript and the whole
scene (with the recorded animation), so the file opens in a browser with no
server; the tests' `tests/browser.py` screenshots it to check that the robot is
actually drawn.

Usage::

    diagram = ...  # built with a MeshcatVisualizer on `meshcat`
    with record_replay(diagram, meshcat, out_dir / "replay.html"):
        simulator.AdvanceTo(T)
    # replay.html now holds the recording (also written if the run raised)
"""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, Rgba, Sphere
from pydrake.math import RigidTransform
from pydrake.systems.framework import Diagram

from etg_drake.io import write_text_atomic
from etg_drake.plant._typing import arr

_log = logging.getLogger(__name__)

OVERLAY_PREFIX = "/etg"
"""Meshcat path of the overlays drawn by :func:`draw_target_and_path`."""

TARGET_RGBA = (0.85, 0.1, 0.1, 1.0)
PATH_RGBA = (0.1, 0.3, 0.9, 1.0)


def find_meshcat_visualizers(diagram: Diagram) -> list[MeshcatVisualizer]:
    """Every ``MeshcatVisualizer`` among the diagram's systems (searching nested diagrams)."""
    found: list[MeshcatVisualizer] = []
    for system in diagram.GetSystems():
        if isinstance(system, MeshcatVisualizer):
            found.append(system)
        elif isinstance(system, Diagram):
            found.extend(find_meshcat_visualizers(system))
    return found


def find_meshcat_visualizer(diagram: Diagram) -> MeshcatVisualizer:
    """The diagram's (first) ``MeshcatVisualizer``; ValueError if it has none."""
    found = find_meshcat_visualizers(diagram)
    if not found:
        raise ValueError("the diagram has no MeshcatVisualizer: build it with a Meshcat to record a replay")
    return found[0]


def start_recording(diagram: Diagram) -> MeshcatVisualizer:
    """Start recording the diagram's visualizer (frames at its publish rate); return it."""
    vis = find_meshcat_visualizer(diagram)
    vis.StartRecording(set_transforms_while_recording=True)
    return vis


def write_static_html(meshcat: Meshcat, html_path: str | os.PathLike[str]) -> Path:
    """Write ``meshcat.StaticHtml()`` to ``html_path`` atomically; return the path."""
    return write_text_atomic(html_path, meshcat.StaticHtml())


def publish_replay(
    visualizer: MeshcatVisualizer, meshcat: Meshcat, html_path: str | os.PathLike[str] | None
) -> Path | None:
    """Stop recording, publish the animation to Meshcat, and (if a path is given) save the HTML."""
    visualizer.StopRecording()
    visualizer.PublishRecording()
    return None if html_path is None else write_static_html(meshcat, html_path)


@dataclass
class Replay:
    """What :func:`record_replay` yields; ``html_path`` is set once the file is written."""

    visualizer: MeshcatVisualizer
    meshcat: Meshcat
    html_path: Path | None = None


@contextlib.contextmanager
def record_replay(
    diagram: Diagram, meshcat: Meshcat, html_path: str | os.PathLike[str] | None
) -> Iterator[Replay]:
    """Record the diagram's visualizer for the duration of the block, then publish and save the HTML.

    The replay is published and written also when the block raises — a
    replay of a failed run is the most useful one — after which the
    exception propagates; a failure to write then is only logged.
    """
    vis = start_recording(diagram)
    replay = Replay(vis, meshcat)
    try:
        yield replay
    except BaseException:
        try:
            replay.html_path = publish_replay(vis, meshcat, html_path)
        except Exception as err:  # keep the original exception
            _log.warning("could not write the replay of the failed run: %s", err)
        raise
    replay.html_path = publish_replay(vis, meshcat, html_path)


def draw_target_and_path(
    meshcat: Meshcat,
    target: Sequence[float] | np.ndarray,
    path_xyz: np.ndarray | None = None,
    *,
    radius: float = 0.03,
    line_width: float = 3.0,
    prefix: str = OVERLAY_PREFIX,
) -> None:
    """A red sphere at the target p_f and, if given, a blue line through the end-effector path (N, 3)."""
    target_v = np.asarray(target, dtype=float).reshape(3)
    meshcat.SetObject(f"{prefix}/target", Sphere(radius), Rgba(*TARGET_RGBA))
    meshcat.SetTransform(f"{prefix}/target", RigidTransform(arr(target_v)))
    if path_xyz is not None:
        pts = np.asarray(path_xyz, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3:
            raise ValueError(f"path_xyz must have shape (N, 3), got {pts.shape}")
        if pts.shape[0] >= 2:
            meshcat.SetLine(f"{prefix}/ee_path", arr(np.asfortranarray(pts.T)), line_width, Rgba(*PATH_RGBA))


def look_at(meshcat: Meshcat, camera: Sequence[float], target: Sequence[float]) -> None:
    """Place the default camera at ``camera`` looking at ``target`` (world frame, m)."""
    meshcat.SetCameraPose(arr(camera), arr(target))


def record_logged_runs(
    visualizer: MeshcatVisualizer,
    context: Any,
    plant: Any,
    models: Mapping[str, Any],
    logs: Mapping[str, Mapping[str, Any]],
    state_maps: Mapping[str, Any],
    offsets_y: Mapping[str, float],
    fps: float = 30.0,
) -> None:
    """Record, into ``visualizer``'s Meshcat animation, each run's logged q (``logs[n]["q"]`` at
    ``logs[n]["q_t"]``) posed on its model instance ``models[n]`` of ``plant``, shifted by
    ``offsets_y[n]`` m along y; then publish the recording.  ``state_maps[n]`` maps the paper's q to
    the plant's positions (:class:`~etg_drake.plant.youbot.StateMap`)."""
    pctx = plant.GetMyMutableContextFromRoot(context)
    vis_ctx = visualizer.GetMyContextFromRoot(context)
    t_end = max(float(lg["q_t"][-1]) for lg in logs.values())
    visualizer.StartRecording(False)
    for t in np.arange(0.0, t_end + 1e-9, 1.0 / fps):
        for n, lg in logs.items():
            i = min(int(np.searchsorted(lg["q_t"], t)), len(lg["q_t"]) - 1)
            q = np.array(lg["q"][i], dtype=float)
            q[1] += offsets_y[n]
            x = state_maps[n].from_paper(q, np.zeros(9))
            plant.SetPositions(pctx, models[n], x[: state_maps[n].num_positions])
        context.SetTime(float(t))
        visualizer.ForcedPublish(vis_ctx)
    visualizer.StopRecording()
    visualizer.PublishRecording()
