"""TG of Fig. 1 / Fig. 2: the trajectory generator q̈ = −E⁻¹(v₁ + v₂) (Eq. 12)."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from etg_drake.coordinates import N_Q
from etg_drake.model.trajectory_generator import (
    ErrorTerms,
    directions_into,
    scaled_acceleration_into,
)
from etg_drake.systems._ports import storage, value, vector
from etg_drake.systems.signals import Directions, size


class TrajectoryGenerator(LeafSystem):
    """Input ``terms`` (from :class:`~etg_drake.systems.ErrorBlock`); outputs

    * ``directions`` (18): [E⁻¹v₁, E⁻¹v₂], the unscaled trajectory's affine parts for DP and TS;
    * ``qddot`` (9): q̈' = −E⁻¹(v₁ + v₂) of Eq. (12).
    """

    def __init__(self) -> None:
        super().__init__()
        self._terms = self.DeclareAbstractInputPort("terms", AbstractValue.Make(None))
        self._dirs = self.DeclareVectorOutputPort(
            "directions",
            size(Directions),
            self._calc_directions,
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )
        self.DeclareVectorOutputPort(
            "qddot", N_Q, self._calc_qddot, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def _calc_directions(self, context: Context, output: BasicVector) -> None:
        terms: ErrorTerms = value(self._terms, context)
        directions_into(terms, storage(output))  # written into the output's own storage

    def _calc_qddot(self, context: Context, output: BasicVector) -> None:
        # −(E⁻¹v₁ + E⁻¹v₂): Eq. (17) at u = 1
        scaled_acceleration_into(vector(self._dirs, context), 1.0, storage(output))
