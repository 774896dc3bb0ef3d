"""DP of Fig. 2: a(q, q̇), b(q, q̇) with τ = a u + b (Eq. 18)."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from etg_drake.coordinates import N_CONTROLS, N_Q
from etg_drake.model.dynamic_model import affine_controls_into
from etg_drake.systems._ports import set_vector, storage, value, vector
from etg_drake.systems.rigid_model import DynamicsTerms


class DynamicParameters(LeafSystem):
    """Inputs ``directions`` (18, from TG) and ``dynamics``; outputs ``ab`` (12) = [a; b], what VCC
    reads, and ``a``, ``b`` (6 each) for loggers and users."""

    def __init__(self) -> None:
        super().__init__()
        self._dirs = self.DeclareVectorInputPort("directions", 2 * N_Q)
        self._dyn = self.DeclareAbstractInputPort("dynamics", AbstractValue.Make(None))
        self._ab = self.DeclareVectorOutputPort(
            "ab", 2 * N_CONTROLS, self._calc_ab, prerequisites_of_calc={self.all_input_ports_ticket()}
        )
        self.DeclareVectorOutputPort(
            "a", N_CONTROLS, self._calc_a, prerequisites_of_calc={self.all_input_ports_ticket()}
        )
        self.DeclareVectorOutputPort(
            "b", N_CONTROLS, self._calc_b, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def _calc_ab(self, context: Context, output: BasicVector) -> None:
        dyn: DynamicsTerms = value(self._dyn, context)
        # Eq. (18), written into the output's own storage
        affine_controls_into(dyn.pm, dyn.pc, vector(self._dirs, context), storage(output))

    def _calc_a(self, context: Context, output: BasicVector) -> None:
        set_vector(output, vector(self._ab, context)[:N_CONTROLS])

    def _calc_b(self, context: Context, output: BasicVector) -> None:
        set_vector(output, vector(self._ab, context)[N_CONTROLS:])
