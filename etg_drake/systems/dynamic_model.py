"""DM of Fig. 1: the controls τ = (NᵀB)⁻¹Nᵀ(M q̈ + c) (Eq. 15)."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from etg_drake.coordinates import N_CONTROLS, N_Q
from etg_drake.model.dynamic_model import controls_into
from etg_drake.systems._ports import storage, value, vector
from etg_drake.systems.rigid_model import RigidModelTerms


class DynamicModel(LeafSystem):
    """Inputs ``qddot`` (9) and ``dynamics``; output ``tau`` (6) = [τ_φ₁, τ_φ₂, τ_q₁…τ_q₄]."""

    def __init__(self) -> None:
        super().__init__()
        self._qdd = self.DeclareVectorInputPort("qddot", N_Q)
        self._dyn = self.DeclareAbstractInputPort("dynamics", AbstractValue.Make(None))
        self.DeclareVectorOutputPort(
            "tau", N_CONTROLS, self._calc, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def _calc(self, context: Context, output: BasicVector) -> None:
        dyn: RigidModelTerms = value(self._dyn, context)
        controls_into(dyn.pm, dyn.pc, vector(self._qdd, context), storage(output))
