"""The stopping bound of ``generator: etg_fast``: the braking curve over the generator's own predicted
path (:mod:`etg_drake.model.stopping_bound`), as the σ VCC may aim at."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from pydrake.systems.framework import Context, DiscreteValues, EventStatus, LeafSystem

from etg_drake.coordinates import N_CONTROLS, N_Q
from etg_drake.model.error_block import ErrorTermsEvaluator
from etg_drake.model.lookahead import predicted_step
from etg_drake.model.stopping_bound import braking_curve_into, point_terms_into
from etg_drake.params import ControllerParams, RobotParams
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.systems._ports import SUCCEEDED, as_drake, storage, target_input, target_value, vector
from etg_drake.systems.warp_control import N_WARP, _Limits

if TYPE_CHECKING:
    from etg_drake.generators.etg_fast import EtgFastConfig


def _curve_at(z: np.ndarray, at: float) -> tuple[float, float]:
    """(z, dz per point) of the curve ``z`` at the fractional point ``at`` (linear between points; the
    last point's value and no slope past the end)."""
    n = z.shape[0]
    if at >= n - 1:
        return max(float(z[-1]), 0.0), 0.0
    i = int(at)
    w = at - i
    return max(float((1.0 - w) * z[i] + w * z[i + 1]), 0.0), float(z[i + 1] - z[i])


FRESH, GROWING, RECEDING = 0.0, 1.0, 2.0
"""The bound's modes (its state's ``mode``).  Fresh: a new horizon is to start (at the start, after a
pause).  Growing: the horizon being predicted, one point a period, is the one in use, its curve
ending at rest at its last point.  Receding: the completed horizon is in use while the next one is
predicted."""


class StoppingBound(LeafSystem):
    """The receding-horizon stopping bound of ``etg_fast``.

    Predicts the TG's flow at unit speed (x_p = [q; q̇ / σ] of the generator's state at the horizon's
    start, ``horizon_steps`` steps of ``horizon_step_s`` of the flow's own time, one per controller
    period), keeps at each predicted point the terms (ĝ, c, d) of τ ≈ α ĝ + σ² c + d
    (:func:`~etg_drake.model.stopping_bound.point_terms_into`) and their braking curve
    (:func:`~etg_drake.model.stopping_bound.braking_curve_into`).  At the start, after a pause and
    after the goal moved, the horizon grows from the generator's state, a point a period, and its
    curve, recomputed each period, ends at rest at its last point (nothing beyond it is known yet);
    once complete, the horizon recedes: it is in use while the next one is predicted, and replaced when
    that one is complete.  Every update predicts one point: none costs more than a period's share.
    The generator's progress along the horizon in use, s = Σ σ · period since its start, is counted
    from the ``warp`` input (σ of each step, read in the update only: no loop through the output).

    Inputs ``state`` (18: the generator's [q; q̇]), ``warp`` (3), ``paused`` (2: VCC's [ramp, stopped];
    while σ is ramped in or the trajectory stopped, the bound is σ_max and nothing is predicted) and,
    built without a fixed ``target``, ``target`` (3).  Output ``bound`` (its state, 2) = [σ_bound,
    α_bound]: the square root of the braking curve at s, or at s + σ · ``shaping_time_s`` where it is
    lower there (the rate bound's ramp is the delay before the deepest braking), and the rate
    dσ/dt = (dz/ds) / 2 that follows the curve at that point (0 past the horizon's end).
    """

    def __init__(
        self,
        robot: RobotParams,
        controller: ControllerParams,
        fast: EtgFastConfig,
        rigid: RigidModel,
        target: np.ndarray | None = None,
    ) -> None:
        super().__init__()
        self._model = ErrorTermsEvaluator(target, robot, controller)
        self._rigid, self._lim, self._period = rigid, _Limits(controller), controller.period
        self._coulomb = np.empty(N_CONTROLS)
        self._n, self._h = fast.horizon_steps, fast.horizon_step_s
        self._z_cap, self._fraction, self._x_max = fast.sigma_max**2, fast.stopping_fraction, fast.sigma_max
        self._delay = fast.shaping_time_s
        self._forced = fast.forced_factor
        k = self._lim.idx.shape[0]
        self._k = k
        n = self._n
        # [x_p (18), step index, s since the building horizon's start, s since the one in use started,
        #  mode; rows (ĝ, c, d) of the building horizon (3 n k); the curve in use z (n); the goal the
        #  horizon in use heads for (3, where the goal can move)]
        self._rows_at = 2 * N_Q + 4
        self._z_at = self._rows_at + 3 * n * k
        self._goal_at = self._z_at + n
        self._state = self.DeclareDiscreteState(as_drake(np.zeros(self._goal_at + 3)))
        self._bound = self.DeclareDiscreteState(as_drake([fast.sigma_max, 0.0]))
        self._x = self.DeclareVectorInputPort("state", 2 * N_Q)
        self._target = target_input(self, target)
        self._warp = self.DeclareVectorInputPort("warp", N_WARP)
        self._paused = self.DeclareVectorInputPort("paused", 2)
        self.DeclarePeriodicDiscreteUpdateEvent(controller.period, 0.0, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        self.DeclareStateOutputPort("bound", self._bound)

    def _row(self, s: np.ndarray, i: int, target: np.ndarray | None) -> None:
        """Predict one step from the x_p in ``s``, writing point ``i``'s terms."""
        n_x, k = 2 * N_Q, self._k
        x_next, coef = predicted_step(self._model, self._rigid, s[:n_x], 1.0, self._h, False, target)
        self._rigid.coulomb_controls_into(s[N_Q:n_x], self._coulomb)
        point_terms_into(coef, self._coulomb, self._lim.idx, s, self._rows_at + i * k, self._n * k)
        s[:n_x] = x_next

    @staticmethod
    def _start(s: np.ndarray, x: np.ndarray, sigma: float) -> None:
        """x_p = [q; q̇ / σ] of the generator's state ``x`` into ``s`` (at rest where σ is 0)."""
        s[:N_Q] = x[:N_Q]
        s[N_Q : 2 * N_Q] = x[N_Q:] / sigma if sigma > 0.0 else 0.0

    def _curve(self, s: np.ndarray, n: int, z_end: float) -> None:
        """The braking curve over the first ``n`` points of the building horizon into the one in use
        (ending no higher than ``z_end`` at point n − 1)."""
        k, n_all, at = self._k, self._n, self._rows_at
        rows = [s[at + r * n_all * k : at + (r + 1) * n_all * k].reshape(n_all, k) for r in range(3)]
        lim = self._lim
        braking_curve_into(
            rows[0],
            rows[1],
            rows[2],
            lim.lo,
            lim.hi,
            self._h,
            self._z_cap,
            self._fraction,
            self._forced,
            n,
            s[self._z_at : self._z_at + n],
            z_end,
        )

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        # the update's values start as the context's (Drake's discrete update): change them in place
        s = storage(state.get_mutable_vector(int(self._state)))
        bound = storage(state.get_mutable_vector(int(self._bound)))
        n_x, n = 2 * N_Q, self._n
        sigma = float(vector(self._warp, context)[0])
        target = target_value(self._target, context)
        k, s_build, s_done, mode = s[n_x : n_x + 4].tolist()
        ramp, stopped = vector(self._paused, context).tolist()
        if stopped > 0.0 or ramp < 1.0:  # VCC has stopped the trajectory, or ramps σ in: no bound
            s[n_x + 3] = FRESH  # a new horizon grows when it goes on
            bound[0], bound[1] = self._x_max, 0.0
            return SUCCEEDED
        goal = s[self._goal_at : self._goal_at + 3]
        moved = target is not None and bool(np.any(goal != target))
        if mode == FRESH or moved:  # a new horizon grows from here
            mode, k = GROWING, 0.0
            if target is not None:
                goal[:] = target
        if k == 0.0:  # the next horizon from the generator's state, at unit speed
            self._start(s, vector(self._x, context), sigma)
            s_build = 0.0
        self._row(s, int(k), target)
        k += 1.0
        s_build += sigma * self._period
        used = n
        if mode == GROWING:  # the horizon in use is the one growing: at rest at its last point
            s_done, used = s_build, int(k)
            self._curve(s, used, 0.0 if used < n else math.inf)
            if used == n:
                mode, k = RECEDING, 0.0
        elif k >= n:  # the next horizon is complete: in use from now on
            self._curve(s, n, math.inf)
            s_done, k = s_build, 0.0
        else:
            s_done += sigma * self._period
        s[n_x], s[n_x + 1], s[n_x + 2], s[n_x + 3] = k, s_build, s_done, mode
        z = s[self._z_at : self._z_at + used]
        here, slope = _curve_at(z, s_done / self._h)
        ahead, slope_ahead = _curve_at(z, (s_done + sigma * self._delay) / self._h)
        if ahead < here:  # braking ahead: the rate bound's ramp is the delay before it bites
            here, slope = ahead, slope_ahead
        bound[0], bound[1] = math.sqrt(here), slope / (2.0 * self._h)  # dσ/dt = (dz/ds) / 2
        return SUCCEEDED
