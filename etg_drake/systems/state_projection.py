"""Plant state → the paper's (q, q̇) (Eq. 23): the measurement side of Fig. 1."""

from __future__ import annotations

from pydrake.systems.framework import BasicVector, Context, DiscreteValues, EventStatus, LeafSystem

from etg_drake.coordinates import N_Q, THETA
from etg_drake.plant.youbot import StateMap
from etg_drake.systems._ports import discrete_view, set_discrete, set_vector, vector


class StateProjection(LeafSystem):
    """Input ``plant_state``; outputs ``state`` = [q; q̇] (18, what the controller blocks read, like
    the ``estimated_state`` input of Drake's own controllers) and ``q``, ``qdot`` (9 each, for
    loggers and users): the [q; q̇] of the last controller step, held in discrete state.

    Every ``period`` (and at initialization) the update samples ``state`` into the held q and q̇,
    and the heading θ of ``state`` is unwrapped against the held θ, so it stays continuous over
    full turns.  The loggers read the held values, so a logged sample costs no projection: it is
    the [q; q̇] the controller used at the step before, the same as evaluating ``state`` at the
    logger's instant (the plant's state has changed before the controller's update reads it).
    """

    def __init__(self, state_map: StateMap, period: float) -> None:
        super().__init__()
        self._map = state_map
        n_x = state_map.num_positions + state_map.num_velocities
        self._x = self.DeclareVectorInputPort("plant_state", n_x)
        self._q = self.DeclareDiscreteState(N_Q)
        self._qdot = self.DeclareDiscreteState(N_Q)
        self._q_i = int(self._q)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self._state = self.DeclareVectorOutputPort(
            "state",
            2 * N_Q,
            self._calc_state,
            prerequisites_of_calc={self.all_input_ports_ticket(), self.discrete_state_ticket(self._q)},
        )
        self.DeclareStateOutputPort("q", self._q)
        self.DeclareStateOutputPort("qdot", self._qdot)

    def _calc_state(self, context: Context, output: BasicVector) -> None:
        theta_ref = float(discrete_view(context, self._q_i)[THETA])
        set_vector(output, self._map.to_paper_state(vector(self._x, context), theta_ref))

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        x = vector(self._state, context)
        set_discrete(state, self._q, x[:N_Q])
        set_discrete(state, self._qdot, x[N_Q:])
        return EventStatus.Succeeded()
