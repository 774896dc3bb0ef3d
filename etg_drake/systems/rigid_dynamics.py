"""M(q), c(q, q̇), N(q), B of Eq. (13) from the controller's rigid model, shared by DP and DM."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from etg_drake.coordinates import N_Q
from etg_drake.model.constraints import actuation_matrix, null_space_basis
from etg_drake.model.dynamics import control_projection
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.systems._ports import vector


class DynamicsTerms(NamedTuple):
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


class RigidDynamics(LeafSystem):
    """Inputs ``q``, ``qdot``; output ``dynamics`` (:class:`DynamicsTerms`), evaluated once per step."""

    def __init__(self, model: RigidModel) -> None:
        super().__init__()
        self._model = model
        self._b = actuation_matrix()
        self._q = self.DeclareVectorInputPort("q", N_Q)
        self._qdot = self.DeclareVectorInputPort("qdot", N_Q)
        zero = DynamicsTerms(np.eye(N_Q), np.zeros(N_Q), np.zeros((N_Q, 6)), self._b, np.zeros((6, N_Q)))
        self.DeclareAbstractOutputPort(
            "dynamics",
            lambda: AbstractValue.Make(zero),
            self._calc,
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )

    def _calc(self, context: Any, output: Any) -> None:
        q = vector(self._q, context)
        qdot = vector(self._qdot, context)
        m, c = self._model.mass_matrix_and_bias(q, qdot)
        n = null_space_basis(q, self._model.robot)
        output.set_value(DynamicsTerms(m, c, n, self._b, control_projection(n, self._b)))
