"""An offline reference q(t) for the joint-level tracking loop (not in the paper; etg_drake.reference)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, Context, LeafSystem
from pydrake.trajectories import Trajectory

from etg_drake.coordinates import N_Q
from etg_drake.systems._ports import set_vector


class TrajectoryReferenceSource(LeafSystem):
    """No inputs; outputs, at the context's time t,

    * ``state`` (18): x_r = [q(t); q̇(t)], what ``JointTracking`` reads as ``reference``;
    * ``directions`` (18): [−q̈(t); 0], in the slots of TG's [E⁻¹v₁, E⁻¹v₂], so that TS at u = 1
      gives q̈(t) (plus the tracking feedback) as DM's feed-forward.

    Outside [start, end] of the trajectory, q holds its value at the nearer end and q̇ = q̈ = 0.
    """

    def __init__(self, trajectory: Trajectory) -> None:
        super().__init__()
        self._traj = trajectory
        self._t0, self._t1 = trajectory.start_time(), trajectory.end_time()
        time = {self.time_ticket()}
        self.DeclareVectorOutputPort("state", 2 * N_Q, self._calc_state, prerequisites_of_calc=time)
        self.DeclareVectorOutputPort("directions", 2 * N_Q, self._calc_directions, prerequisites_of_calc=time)

    def _inside(self, t: float) -> bool:
        return self._t0 <= t <= self._t1

    def _calc_state(self, context: Context, output: BasicVector) -> None:
        t = context.get_time()
        tc = min(max(t, self._t0), self._t1)
        q = np.asarray(self._traj.value(tc), dtype=float).reshape(-1)
        qdot = np.asarray(self._traj.EvalDerivative(t, 1), dtype=float).reshape(-1)
        set_vector(output, np.concatenate([q, qdot if self._inside(t) else np.zeros(N_Q)]))

    def _calc_directions(self, context: Context, output: BasicVector) -> None:
        t = context.get_time()
        out = np.zeros(2 * N_Q)
        if self._inside(t):
            out[:N_Q] = -np.asarray(self._traj.EvalDerivative(t, 2), dtype=float).reshape(-1)
        set_vector(output, out)
