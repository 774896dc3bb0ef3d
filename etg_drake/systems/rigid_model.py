"""M(q), c(q, q̇), N(q), B of Eq. (13) from the controller's rigid model, shared by DP and DM."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from etg_drake.coordinates import N_Q
from etg_drake.model.constraints import actuation_matrix
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.systems._ports import state


class RigidModelTerms(NamedTuple):
    m: np.ndarray
    """M(q), (9, 9)"""
    c: np.ndarray
    """c(q, q̇), (9,)"""
    n: np.ndarray
    """N(q), (9, 6)"""
    b: np.ndarray
    """B, (9, 6)"""
    p: np.ndarray
    """(NᵀB)⁻¹Nᵀ, (6, 9): τ = P (M q̈ + c) (Eq. 15)"""
    pm: np.ndarray
    """P M, (6, 9)"""
    pc: np.ndarray
    """P c, (6,): with ``pm``, τ = P M q̈ + P c, what DP and DM evaluate"""


class RigidModelBlock(LeafSystem):
    """Input ``state`` = [q; q̇] (18); output ``dynamics`` (:class:`RigidModelTerms`), once per step."""

    def __init__(self, model: RigidModel) -> None:
        super().__init__()
        self._model = model
        self._b = actuation_matrix()
        self._state = self.DeclareVectorInputPort("state", 2 * N_Q)
        z6 = np.zeros((6, N_Q))
        zero = RigidModelTerms(np.eye(N_Q), np.zeros(N_Q), np.zeros((N_Q, 6)), self._b, z6, z6, np.zeros(6))
        self.DeclareAbstractOutputPort(
            "dynamics",
            lambda: AbstractValue.Make(zero),
            self._calc,
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )

    def _calc(self, context: Any, output: Any) -> None:
        q, qdot = state(self._state, context, N_Q)
        m, c, n, pm, pc = self._model.controller_terms(q, qdot)
        # N's driven rows are the identity (NᵀB = I, tests/test_model.py), so P = (NᵀB)⁻¹Nᵀ = Nᵀ
        output.set_value(RigidModelTerms(m, c, n, self._b, n.T, pm, pc))
