"""Meshcat visualization of the simulated robot."""

from __future__ import annotations

from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role, SceneGraph
from pydrake.systems.framework import DiagramBuilder, OutputPort


def add_meshcat_visualizer(
    builder: DiagramBuilder,
    scene_graph: SceneGraph | OutputPort,
    meshcat: Meshcat,
    *,
    publish_period: float = 1.0 / 32,
) -> MeshcatVisualizer:
    """Add Drake's MeshcatVisualizer (illustration geometry) for the plant's scene graph.

    ``scene_graph`` is the SceneGraph or its query output port (exported from a sub-diagram).
    """
    params = MeshcatVisualizerParams()
    params.role = Role.kIllustration
    params.publish_period = publish_period
    return MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)
