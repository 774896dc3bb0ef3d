"""Plant state → the paper's (q, q̇) (Eq. 23): the measurement side of Fig. 1."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, EventStatus, LeafSystem

from etg_drake.coordinates import N_Q, THETA
from etg_drake.plant.youbot import StateMap
from etg_drake.systems._ports import set_discrete, set_vector, vector


class StateProjection(LeafSystem):
    """Input ``plant_state``; outputs ``state`` = [q; q̇] (18, what the controller blocks read, like
    the ``estimated_state`` input of Drake's own controllers) and ``q``, ``qdot`` (9 each, for
    loggers and users).

    The heading θ is unwrapped against the last sampled θ (discrete state,
    updated every ``period``), so it stays continuous over full turns.
    """

    def __init__(self, state_map: StateMap, period: float) -> None:
        super().__init__()
        self._map = state_map
        n_x = state_map.num_positions + state_map.num_velocities
        self._x = self.DeclareVectorInputPort("plant_state", n_x)
        self._theta = self.DeclareDiscreteState(1)
        self._theta_i = int(self._theta)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        # q and qdot read this one cached projection, computed once per step
        self._both = self.DeclareVectorOutputPort(
            "state",
            2 * N_Q,
            self._calc_both,
            prerequisites_of_calc={self.all_input_ports_ticket(), self.xd_ticket()},
        )
        self.DeclareVectorOutputPort(
            "q", N_Q, self._calc_q, prerequisites_of_calc={self.all_input_ports_ticket(), self.xd_ticket()}
        )
        self.DeclareVectorOutputPort(
            "qdot",
            N_Q,
            self._calc_qdot,
            prerequisites_of_calc={self.all_input_ports_ticket(), self.xd_ticket()},
        )

    def _project(self, context: Context) -> NDArray[np.float64]:
        theta_ref = float(context.get_discrete_state(self._theta_i).GetAtIndex(0))
        return self._map.to_paper_state(vector(self._x, context), theta_ref)

    def _calc_both(self, context: Context, output: BasicVector) -> None:
        set_vector(output, self._project(context))

    def _calc_q(self, context: Context, output: BasicVector) -> None:
        set_vector(output, vector(self._both, context)[:N_Q])

    def _calc_qdot(self, context: Context, output: BasicVector) -> None:
        set_vector(output, vector(self._both, context)[N_Q:])

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        set_discrete(state, self._theta, [self._project(context)[THETA]])
        return EventStatus.Succeeded()
