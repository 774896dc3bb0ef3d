"""VCC of ``generator: etg_fast`` (docs/etg_fast.md): the warp speed σ as a state, its rate α = σ̇
chosen each step under Eq. (20) for (F-18) (:mod:`etg_drake.model.stopping_bound`), β = α / σ."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from etg_drake.coordinates import N_CONTROLS, N_Q
from etg_drake.model.stopping_bound import choose_rate, restart_speed, stop_warp
from etg_drake.model.time_warp import N_COEF_ROWS
from etg_drake.params import ControllerParams
from etg_drake.systems._ports import storage, vector
from etg_drake.systems.warp_control import CONTROL_SPLIT, _Limits

if TYPE_CHECKING:
    from etg_drake.generators.etg_fast import EtgFastConfig

FAST_CONTROL_SPLIT = [*CONTROL_SPLIT, 3, 2, 1]
"""FastWarpControl's ``control`` = the time warp's [σ, β, σ target; u; infeasible steps, shaped
steps] (:data:`~etg_drake.systems.warp_control.CONTROL_SPLIT`), then [α, restarts, the last restart's
σ], [how far its ramp has gone (1: done), 1 while the trajectory is stopped] (the stopping bound's
``paused`` input: it predicts afresh once both are over) and [the count of stops]."""


RAMP = sum(CONTROL_SPLIT) + 3
"""Where ``control`` holds how far the last restart's ramp has gone (then 1 while stopped)."""


class FastWarpControl(LeafSystem):
    """VCC of ``etg_fast``.  Inputs ``state`` (18, the generator's [q; q̇]: whether a stopped motion is at
    rest), ``coef`` (24, DP's [g; a_V; a_P; b] of TW-18), ``bound`` (2, the stopping bound's
    [σ_bound, its rate]) and ``last`` (12, the last step's ``control``); output ``control`` (12,
    computed once per step, :data:`FAST_CONTROL_SPLIT`).

    Each step σ = σ_last + period · α_last (the warp's state).  At its floor (the start, where the
    memory holds 0, or braked down to ``sigma_floor``) σ is chosen afresh
    (:func:`~etg_drake.model.stopping_bound.restart_speed`, a restart) and ramped in: σ² (the torque
    at rest) rises linearly over ``shaping_time_s``, no higher at each step than the margins allow
    there.  Otherwise α by
    :func:`~etg_drake.model.stopping_bound.choose_rate` towards the target: the stopping bound, less
    ``bound_margin`` (σ_max where the bound is above it or switched off); where no α meets the
    margins, the trajectory stops and the motion is braked to rest (at the deepest braking the
    margins allow) before σ is chosen afresh.  The
    diagram closes ``last`` through a C++ one-period delay of ``control`` (``warp_control_memory``)
    that starts at :meth:`initial_state`.
    """

    SPLIT = FAST_CONTROL_SPLIT

    def __init__(self, controller: ControllerParams, fast: EtgFastConfig) -> None:
        super().__init__()
        self._c, self._lim = controller, _Limits(controller)
        self._brake, self._x_max, self._floor = fast.brake_rate_max, fast.sigma_max, fast.sigma_floor
        self._shaping, self._bounded = fast.shaping_time_s, fast.stopping_fraction > 0.0
        self._margin, self._rest = fast.bound_margin, fast.rest_speed
        self._state = self.DeclareVectorInputPort("state", 2 * N_Q)
        self._coef = self.DeclareVectorInputPort("coef", N_COEF_ROWS * N_CONTROLS)
        self._bound = self.DeclareVectorInputPort("bound", 2)
        n = sum(self.SPLIT)
        self._last = self.DeclareVectorInputPort("last", n)
        self.DeclareVectorOutputPort(
            "control", n, self._calc, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def initial_state(self) -> np.ndarray:
        """The memory before the first step: σ = 0 (chosen afresh at the first step), no counts, no
        ramp under way."""
        out = np.zeros(sum(self.SPLIT))
        out[RAMP] = 1.0
        return out

    def _calc(self, context: Context, output: BasicVector) -> None:
        h, lim = self._c.period, self._lim
        last = vector(self._last, context)
        coef = vector(self._coef, context)
        bound, slope = vector(self._bound, context).tolist()
        target, slope = (bound, slope) if self._bounded and bound < self._x_max else (self._x_max, 0.0)
        target, slope = target * (1.0 - self._margin), slope * (1.0 - self._margin)
        sigma = float(last[0]) + h * float(last[6])
        restarts, sigma_start, ramp, stopped = float(last[7]), float(last[8]), float(last[9]), float(last[10])
        if stopped > 0.0:  # braking to rest with the trajectory stopped, then going on
            qdot = vector(self._state, context)[N_Q:]
            if float(np.sqrt(qdot @ qdot)) > self._rest:
                self._brake_to_rest(output, coef, last, target, restarts, sigma_start, float(last[11]))
                return
            stopped, sigma = 0.0, self._floor
        if sigma <= self._floor * (1.0 + 1e-9) and ramp >= 1.0:  # chosen afresh, then ramped in
            sigma_start = max(
                restart_speed(coef, lim.idx, lim.lo, lim.hi, max(target, self._floor)), self._floor
            )
            restarts, ramp = restarts + 1.0, 0.0
        if ramp < 1.0:  # σ² (the torque at rest) rises linearly over the shaping time
            ramp = min(ramp + h / self._shaping, 1.0) if self._shaping > 0.0 else 1.0
            sigma = self._ramped(coef, sigma_start * math.sqrt(ramp))
            alpha, feasible, shaped = 0.0, True, True
        else:
            alpha, feasible, shaped = choose_rate(
                coef,
                lim.idx,
                lim.lo,
                lim.hi,
                sigma,
                target,
                slope,
                self._x_max,
                float(last[6]),
                self._brake,
                self._shaping,
                h,
            )
            if not feasible and self._floor > 0.0:  # no rate meets the margins: stop the trajectory
                self._brake_to_rest(output, coef, last, target, restarts, sigma_start, last[11] + 1.0)
                return
        self._write(output, last, sigma, alpha / sigma, target, alpha, feasible, shaped)
        out = storage(output)
        out[7], out[8], out[9], out[10] = restarts, sigma_start, ramp, stopped
        out[11] = last[11]

    def _ramped(self, coef: np.ndarray, sigma: float) -> float:
        """σ of a ramp step: the ramp's ``sigma``, lowered to the largest σ below it that keeps the
        margins at this step's state (the state moves while σ is ramped in from its value at rest);
        the ramp's own value where no σ > 0 below it does.  A lowered step does not hold the ramp
        back: the next step is the ramp's value again, lowered if it must be."""
        lim = self._lim
        held = restart_speed(coef, lim.idx, lim.lo, lim.hi, sigma)
        return max(held if 0.0 < held < sigma else sigma, self._floor)

    def _brake_to_rest(
        self,
        output: BasicVector,
        coef: np.ndarray,
        last: np.ndarray,
        target: float,
        restarts: float,
        sigma_start: float,
        stops: float,
    ) -> None:
        """A step of a stopped trajectory: (σ, β) braking to rest (σ ≤ 1,
        :func:`~etg_drake.model.stopping_bound.stop_warp`), and α = −σ / period so that σ is chosen afresh
        once the motion is at rest."""
        lim = self._lim
        sigma, beta, feasible = stop_warp(coef, lim.idx, lim.lo, lim.hi, self._floor, 1.0, self._brake)
        self._write(output, last, sigma, beta, target, -sigma / self._c.period, feasible, False)
        out = storage(output)
        out[7], out[8], out[9], out[10], out[11] = restarts, sigma_start, 1.0, 1.0, stops

    def _write(
        self,
        output: BasicVector,
        last: np.ndarray,
        sigma: float,
        beta: float,
        target: float,
        alpha: float,
        feasible: bool,
        shaped: bool,
    ) -> None:
        """The time warp's part of ``control`` and α."""
        out = storage(output)
        out[0], out[1], out[2] = sigma, beta, target
        out[3] = sigma * sigma
        out[4] = last[4] + (0.0 if feasible else 1.0)
        out[5] = last[5] + (1.0 if shaped else 0.0)
        out[6] = alpha
