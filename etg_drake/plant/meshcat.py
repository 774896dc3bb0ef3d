"""Meshcat visualization of the simulated robot."""

from __future__ import annotations

from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role, SceneGraph
from pydrake.systems.framework import DiagramBuilder


def add_meshcat_visualizer(
    builder: DiagramBuilder, scene_graph: SceneGraph, meshcat: Meshcat, *, publish_period: float = 1.0 / 32
) -> MeshcatVisualizer:
    """Add Drake's MeshcatVisualizer (illustration geometry) for the plant's scene graph."""
    params = MeshcatVisualizerParams()
    params.role = Role.kIllustration
    params.publish_period = publish_period
    return MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)
