"""The error block of Fig. 1: e(q, q̇) of Eq. (10) from k (Eq. 24), HC (Eq. 25) and AC (Eq. 9)."""

from __future__ import annotations

from typing import Any

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, EventStatus, LeafSystem

from etg_drake.coordinates import N_Q
from etg_drake.model.trajectory_generator import ErrorModel, ErrorTerms
from etg_drake.params import ControllerParams, RobotParams
from etg_drake.systems._ports import SUCCEEDED, set_discrete, set_vector, value, vector


class ErrorBlock(LeafSystem):
    """Input ``state`` = [q; q̇] (18); outputs ``e`` (9) and ``terms`` (:class:`ErrorTerms`, for TG).

    ``terms`` carries, besides e, the derivative pieces from which TG builds
    E, v₁ and v₂, so they are computed once per step.

    With ``hold`` (what the paper's loop, closed on the robot, builds) also ``e_held`` (9): the e
    of the last controller step, held in discrete state (sampled every ``period`` and at
    initialization), for a logger of the robot's e beside the held q of
    :class:`~etg_drake.systems.StateProjection`.  On a reference model's discrete state the
    logger reads ``e`` itself: at the logger's instant it is the next step's e, which that
    step then reuses from the cache, so holding it would cost an update and save nothing.
    """

    def __init__(
        self, target: np.ndarray, robot: RobotParams, controller: ControllerParams, hold: bool = True
    ) -> None:
        super().__init__()
        self._model = ErrorModel(target, robot, controller)  # the constants, prepared once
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
        if hold:
            self._held = self.DeclareDiscreteState(N_Q)
            self.DeclarePeriodicDiscreteUpdateEvent(controller.period, 0.0, self._update)
            self.DeclareInitializationDiscreteUpdateEvent(self._update)
            self.DeclareStateOutputPort("e_held", self._held)

    def _calc_terms(self, context: Any, output: Any) -> None:
        output.set_value(self._model(vector(self._state, context)))

    def _calc_e(self, context: Context, output: BasicVector) -> None:
        terms: ErrorTerms = value(self._terms, context)
        set_vector(output, terms.error)

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        set_discrete(state, self._held, vector(self._e, context))
        return SUCCEEDED
