"""What the vibration is: the gears' deflections δ and the true (link-side) tip, from logged plant states.

The controller sees the motor angles (encoders) and computes the tip k(q) of Eq. (24) from
them; the link-side tip is where the arm really is.  The run logs the plant's state (a C++
logger, no Python callback per step) and :class:`ElasticSignals` turns the samples into
``deflection`` = δ (4: link − motor angle per arm joint, 0 where welded) and ``tip`` = the world
position of the frame ``tip`` (3) after the run: the same kinematics at the same states as a
block evaluated at each logger's instant, without a block in the loop.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pydrake.multibody.plant import MultibodyPlant

from etg_drake.plant._typing import arr
from etg_drake.plant.sdf import TIP_FRAME
from etg_drake.plant.state_map import StateMap

FloatArray = NDArray[np.float64]


class ElasticSignals:
    """δ and the link-side tip of plant states [q_plant; v_plant] (rows of a plant-state log)."""

    def __init__(self, plant: MultibodyPlant, state_map: StateMap) -> None:
        self._plant = plant
        self._map = state_map
        self._context = plant.CreateDefaultContext()
        tip = plant.GetFrameByName(TIP_FRAME)
        self._body = tip.body()
        self._p_tip = np.asarray(tip.GetFixedPoseInBodyFrame().translation(), dtype=float)

    def deflection(self, states: FloatArray) -> FloatArray:
        """δ (N, 4) of the rows of ``states``."""
        return self._map.deflections(states)

    def tip(self, states: FloatArray) -> FloatArray:
        """World position (N, 3) of the frame ``tip`` at the rows of ``states``, m."""
        nq = self._map.num_positions
        out = np.empty((len(states), 3))
        for i, x in enumerate(states):
            self._plant.SetPositions(self._context, arr(x[:nq]))
            out[i] = self._plant.EvalBodyPoseInWorld(self._context, self._body).multiply(self._p_tip)
        return out
