"""What the vibration is: the gears' deflections δ and the true (link-side) tip, for the loggers.

The controller sees the motor angles (encoders) and computes the tip k(q) of Eq. (24) from
them; the link-side tip is where the arm really is.  :class:`ElasticSignals` outputs
``deflection`` = δ (4: link − motor angle per arm joint, 0 where welded) and ``tip`` = the
world position of the frame ``tip`` (3), read from the plant's state and body poses.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from etg_drake.plant._typing import arr
from etg_drake.plant.sdf import SPRING_JOINTS, TIP_FRAME
from etg_drake.plant.youbot import StateMap


class ElasticSignals(LeafSystem):
    """Inputs ``plant_state``, ``body_poses``; outputs ``deflection`` (4) and ``tip`` (3, world, m)."""

    def __init__(self, plant: MultibodyPlant, state_map: StateMap) -> None:
        super().__init__()
        self._map = state_map
        tip = plant.GetFrameByName(TIP_FRAME)
        self._body = int(tip.body().index())
        self._p_tip = np.asarray(tip.GetFixedPoseInBodyFrame().translation(), dtype=float)
        self._x = self.DeclareVectorInputPort(
            "plant_state", state_map.num_positions + state_map.num_velocities
        )
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", plant.get_body_poses_output_port().Allocate()
        )
        self.DeclareVectorOutputPort("deflection", len(SPRING_JOINTS), self._calc_deflection)
        self.DeclareVectorOutputPort("tip", 3, self._calc_tip)

    def _calc_deflection(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(arr(self._map.deflections(np.asarray(self._x.Eval(context)))))

    def _calc_tip(self, context: Context, output: BasicVector) -> None:
        poses: Any = self._poses.Eval(context)
        output.SetFromVector(arr(poses[self._body].multiply(self._p_tip)))
