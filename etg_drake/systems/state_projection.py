"""Plant state → the paper's (q, q̇) (Eq. 23): the measurement side of Fig. 1."""

from __future__ import annotations

from pydrake.systems.framework import BasicVector, Context, LeafSystem

from etg_drake.coordinates import N_Q, THETA
from etg_drake.plant.state_map import StateMap
from etg_drake.systems._ports import storage, vector


class StateProjection(LeafSystem):
    """Inputs ``plant_state`` and ``held`` (18, the [q; q̇] of the last controller step); output
    ``state`` = [q; q̇] (18, what the controller blocks read, like the ``estimated_state`` input of
    Drake's own controllers).

    The heading θ of ``state`` is unwrapped against the θ of ``held``, so it stays continuous over
    full turns.  The diagram closes ``held`` through a C++ ``ZeroOrderHold`` of ``state``
    (``state_hold``, sampled every controller period), whose output is also what the loggers and
    the run's checks read: the [q; q̇] the controller used at the last step, held, so a logged
    sample costs no projection.  Without that hold (a test, a hand-built diagram) fix ``held``.
    """

    def __init__(self, state_map: StateMap) -> None:
        super().__init__()
        self._map = state_map
        n_x = state_map.num_positions + state_map.num_velocities
        self._x = self.DeclareVectorInputPort("plant_state", n_x)
        self._held = self.DeclareVectorInputPort("held", 2 * N_Q)
        self.DeclareVectorOutputPort(
            "state", 2 * N_Q, self._calc_state, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def _calc_state(self, context: Context, output: BasicVector) -> None:
        theta_ref = vector(self._held, context)[THETA]
        self._map.paper_state_into(vector(self._x, context), theta_ref, storage(output))
