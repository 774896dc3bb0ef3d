"""TS of Fig. 2: the scaled trajectory q̈ = −E⁻¹(v₁ + u v₂) (Eq. 17)."""

from __future__ import annotations

from pydrake.systems.framework import BasicVector, Context, LeafSystem

from etg_drake.coordinates import N_Q
from etg_drake.model.trajectory_generator import scaled_acceleration_into
from etg_drake.systems._ports import storage, vector
from etg_drake.systems.signals import Directions, size


class TrajectoryScaling(LeafSystem):
    """Inputs ``directions`` (18, [E⁻¹v₁, E⁻¹v₂]) and ``u`` (1); output ``qddot`` (9)."""

    def __init__(self) -> None:
        super().__init__()
        self._dirs = self.DeclareVectorInputPort("directions", size(Directions))
        self._u = self.DeclareVectorInputPort("u", 1)
        self.DeclareVectorOutputPort(
            "qddot", N_Q, self._calc, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def _calc(self, context: Context, output: BasicVector) -> None:
        u = float(vector(self._u, context)[0])
        scaled_acceleration_into(vector(self._dirs, context), u, storage(output))
