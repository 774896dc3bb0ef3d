"""Plant state → the paper's (q, q̇) (Eq. 23): the measurement side of Fig. 1."""

from __future__ import annotations

from pydrake.systems.framework import BasicVector, Context, DiscreteValues, EventStatus, LeafSystem

from etg_drake.coordinates import N_Q, THETA
from etg_drake.plant.state_map import StateMap
from etg_drake.systems._ports import SUCCEEDED, discrete_view, set_discrete, storage, vector


class StateProjection(LeafSystem):
    """Input ``plant_state``; outputs ``state`` = [q; q̇] (18, what the controller blocks read, like
    the ``estimated_state`` input of Drake's own controllers) and ``state_held`` (18, for loggers,
    the run's checks and users): the [q; q̇] of the last controller step, held in discrete state.

    Every ``period`` (and at initialization) the update samples ``state`` into the held [q; q̇],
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
        self._held = self.DeclareDiscreteState(2 * N_Q)
        self._held_i = int(self._held)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self._state = self.DeclareVectorOutputPort(
            "state",
            2 * N_Q,
            self._calc_state,
            prerequisites_of_calc={self.all_input_ports_ticket(), self.discrete_state_ticket(self._held)},
        )
        self.DeclareStateOutputPort("state_held", self._held)

    def _calc_state(self, context: Context, output: BasicVector) -> None:
        theta_ref = discrete_view(context, self._held_i)[THETA]
        self._map.paper_state_into(vector(self._x, context), theta_ref, storage(output))

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        set_discrete(state, self._held_i, vector(self._state, context))
        return SUCCEEDED
