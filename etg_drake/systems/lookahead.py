"""The look-ahead of ``generator: etg_timewarp``: the speed bound along the generator's predicted
trajectory (:mod:`etg_drake.model.lookahead`), as [σ cap, β_des] for VCC."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from pydrake.systems.framework import Context, DiscreteValues, EventStatus, LeafSystem

from etg_drake.coordinates import N_CONTROLS, N_Q
from etg_drake.model.error_block import ErrorTermsEvaluator
from etg_drake.model.lookahead import braking_rate, predicted_step, speed_bound
from etg_drake.params import ControllerParams, RobotParams
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.systems._ports import (
    SUCCEEDED,
    as_drake,
    discrete,
    set_discrete,
    target_input,
    target_value,
    vector,
)
from etg_drake.systems.warp_control import N_WARP, _Limits

if TYPE_CHECKING:
    from etg_drake.generators.etg_timewarp import EtgTimewarpConfig


class LookAhead(LeafSystem):
    """The look-ahead of (TW): predicts the generator's own trajectory from the measured state at the
    current σ (β = 0, semi-implicit Euler with ``lookahead_step_s``), one predicted step per
    controller period, and bounds the speed so that the velocity-dependent torque b of (TW-18)
    along the prediction stays inside ``lookahead_torque_fraction`` of the margins.

    Inputs ``state`` (18, the measured [q; q̇]), built without a fixed ``target`` also ``target`` (p_f
    of this instant, 3, as TG's: the prediction of each step heads for it), and ``warp`` (VCC's, for
    this step's σ: read in the update only, so there is no loop through the output); output
    ``bound`` = [σ cap, β_des], its state (no feedthrough, no calc).  When the speed bound
    λ < 1 (:func:`~etg_drake.model.time_warp.speed_bound`, the smallest over the last horizon and
    over this one so far), σ cap = λ σ(start of the horizon) and
    β_des = ln(λ)/``brake_time_s``; otherwise [σ_max, 0].  State: the prediction [x_p (18), step
    index, λ so far, σ at the horizon's start, λ of the last horizon] and the bound [σ cap, β_des],
    both set by the one update per period.
    """

    def __init__(
        self,
        robot: RobotParams,
        controller: ControllerParams,
        tw: EtgTimewarpConfig,
        rigid: RigidModel,
        target: np.ndarray | None = None,
    ) -> None:
        super().__init__()
        self._model = ErrorTermsEvaluator(target, robot, controller)
        self._rigid, self._lim = rigid, _Limits(controller)
        self._k_max, self._h, self._paper = tw.lookahead_steps(), tw.lookahead_step_s, tw.paper_damping
        self._fraction, self._brake_time, self._x_max = (
            tw.lookahead_torque_fraction,
            tw.brake_time_s,
            tw.sigma_max,
        )
        self._x = self.DeclareVectorInputPort("state", 2 * N_Q)
        self._target = target_input(self, target)
        self._vcc = self.DeclareVectorInputPort("warp", N_WARP)
        init = np.zeros(2 * N_Q + 4)
        init[2 * N_Q + 1 :] = [1.0, 1.0, 1.0]
        self._state = self.DeclareDiscreteState(as_drake(init))
        self._bound = self.DeclareDiscreteState(as_drake([tw.sigma_max, 0.0]))
        if self._k_max > 0:
            self.DeclarePeriodicDiscreteUpdateEvent(controller.period, 0.0, self._update)
            self.DeclareForcedDiscreteUpdateEvent(self._update)
        self.DeclareStateOutputPort("bound", self._bound)

    def predict(
        self, x_p: np.ndarray, sigma: float, target: np.ndarray | None = None
    ) -> tuple[np.ndarray, float]:
        """One predicted step from x_p at the scale σ towards the goal ``target`` (the fixed one when
        None): (the next x_p, the speed bound λ at x_p)."""
        x_next, coef = predicted_step(self._model, self._rigid, x_p, sigma, self._h, self._paper, target)
        lam = speed_bound(coef[3 * N_CONTROLS + self._lim.idx], self._lim.lo, self._lim.hi, self._fraction)
        return x_next, lam

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        s = discrete(context, self._state)
        n = 2 * N_Q
        k, lam_run, sigma0, lam_done = s[n:].tolist()
        if k == 0.0:
            s[:n] = vector(self._x, context)
            sigma0 = float(vector(self._vcc, context)[0])  # σ of this step (VCC's output)
            lam_run = 1.0
        x_next, lam = self.predict(s[:n], sigma0, target_value(self._target, context))
        lam_run = min(lam_run, lam)
        k += 1.0
        # the bound holds the smallest λ of the last horizon until this one is done, and this one's
        # so far (the first predicted step is the measured state: a bound there acts at once)
        lam_eff = min(lam_done, lam_run)
        cap = lam_eff * sigma0 if lam_eff < 1.0 else self._x_max
        beta_des = braking_rate(lam_eff, self._brake_time)
        if k >= self._k_max:
            lam_done, k = lam_run, 0.0
        s[:n] = x_next
        s[n:] = [k, lam_run, sigma0, lam_done]
        set_discrete(state, self._state, s)
        set_discrete(state, self._bound, [cap, beta_des])
        return SUCCEEDED
