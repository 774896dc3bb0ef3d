"""The generator's reference model (tracking, not in the paper): x_r integrates q̈ of Eq. (17)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pydrake.systems.framework import Context, DiscreteValues, EventStatus, LeafSystem

from etg_drake.coordinates import N_Q
from etg_drake.model.tracking import reference_step_into
from etg_drake.systems._ports import SUCCEEDED, as_drake, discrete_view, next_discrete, vector
from etg_drake.systems.signals import Directions, size


class ReferenceModel(LeafSystem):
    """Inputs ``directions`` (18, [E⁻¹v₁, E⁻¹v₂] from TG at x_r) and ``u`` (1); output ``state`` =
    x_r = [q_r; q̇_r] (18), what the error block reads when tracking is enabled.

    State x_r, updated every ``period`` by :func:`~etg_drake.model.tracking.reference_step_into`;
    it starts at ``x_init`` (the run sets it to the robot's settled state).
    """

    def __init__(self, x_init: ArrayLike, period: float) -> None:
        super().__init__()
        self._h = period
        self._dirs = self.DeclareVectorInputPort("directions", size(Directions))
        self._u = self.DeclareVectorInputPort("u", 1)
        x0 = np.asarray(x_init, dtype=float)
        if x0.shape != (2 * N_Q,):
            raise ValueError(f"x_init must have {2 * N_Q} entries, got shape {x0.shape}")
        self._x = self.DeclareDiscreteState(as_drake(x0))
        self._x_i = int(self._x)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)  # lets a caller (or a test) step it
        self.DeclareStateOutputPort("state", self._x)

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        x_next = next_discrete(state, self._x_i)
        u = vector(self._u, context)[0]
        x_r = discrete_view(context, self._x_i)
        reference_step_into(x_r, vector(self._dirs, context), u, self._h, x_next)
        return SUCCEEDED
