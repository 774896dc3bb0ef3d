"""The error block of Fig. 1: e(q, q̇) of Eq. (10) from k (Eq. 24), HC (Eq. 25) and AC (Eq. 9)."""

from __future__ import annotations

from typing import Any

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from etg_drake.coordinates import N_Q
from etg_drake.model.trajectory_generator import ErrorTerms, ErrorTermsEvaluator
from etg_drake.params import ControllerParams, RobotParams
from etg_drake.systems._ports import set_vector, value, vector


class ErrorBlock(LeafSystem):
    """Input ``state`` = [q; q̇] (18); outputs ``e`` (9) and ``terms`` (:class:`ErrorTerms`, for TG).

    ``terms`` carries, besides e, the derivative pieces from which TG builds
    E, v₁ and v₂, so they are computed once per step.  (On the paper's loop the diagram logs the
    robot's e through a C++ ``ZeroOrderHold``, ``e_hold``, beside the held q.)
    """

    def __init__(self, target: np.ndarray, robot: RobotParams, controller: ControllerParams) -> None:
        super().__init__()
        self._model = ErrorTermsEvaluator(target, robot, controller)  # the constants, prepared once
        self._state = self.DeclareVectorInputPort("state", 2 * N_Q)
        model = self._model(np.concatenate([np.full(N_Q, 0.1), np.zeros(N_Q)]))
        self._terms = self.DeclareAbstractOutputPort(
            "terms",
            lambda: AbstractValue.Make(model),
            self._calc_terms,
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )
        self._e = self.DeclareVectorOutputPort(
            "e", N_Q, self._calc_e, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def _calc_terms(self, context: Any, output: Any) -> None:
        output.set_value(self._model(vector(self._state, context)))

    def _calc_e(self, context: Context, output: BasicVector) -> None:
        terms: ErrorTerms = value(self._terms, context)
        set_vector(output, terms.error)
