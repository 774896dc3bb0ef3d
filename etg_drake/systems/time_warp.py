"""The blocks of ``generator: etg_timewarp`` (not in the paper; docs/controller.md, "The time-warped
generator"): the TG's directions split for the time warp, DP, VCC and TS of (TW), and the look-ahead.

    terms ─► WarpDirections (27) ─► WarpParameters ([g; a_V; a_P; b]) ─► WarpControl (σ, β) ─► WarpScaling
                          state ─► LookAhead (σ cap, β_des) ─────────────────┘  │
                                      ▲──────── VCC warp (σ) ───────────────────┘

With the online reference (tracking, ``OnlineReference``) the same blocks read the reference model's
x_r instead of the robot's state, and two more join them: WarpFeedback adds JointTracking's N ν̈_fb
to the unscaled directions (so that VCC limits the torque with the feedback), and TS's
``reference_directions`` (the warped q̈ at x_r without the feedback) drives the reference model.

The math is :mod:`etg_drake.model.time_warp`; each block is the thin wrapper of one function.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, EventStatus, LeafSystem

from etg_drake.coordinates import CONTROL_NAMES, N_CONTROLS, N_Q
from etg_drake.model.time_warp import (
    N_COEF_ROWS,
    N_DIRECTIONS,
    braking_rate,
    select_warp,
    speed_bound,
    warp_ceiling,
    warp_coefficients_into,
    warp_directions,
    warp_directions_into,
    warped_acceleration_into,
)
from etg_drake.model.tracking import reference_step, shifted_directions_into
from etg_drake.model.trajectory_generator import ErrorModel, ErrorTerms
from etg_drake.model.virtual_control import growth_coefficient, recover, safety_margins
from etg_drake.params import ControllerParams, RobotParams
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.systems._ports import as_drake, discrete, set_discrete, set_vector, storage, value, vector
from etg_drake.systems.rigid_model import DynamicsTerms

N_WARP = 3
"""The ``warp`` port: [σ, β, σ cap of the look-ahead]."""


class WarpDirections(LeafSystem):
    """Input ``terms`` (from the error block); output ``directions`` (27) = [E⁻¹(v₁ + v_II); E⁻¹v_V;
    E⁻¹v_P] of (TW) (:func:`~etg_drake.model.time_warp.warp_directions`)."""

    def __init__(self, target: np.ndarray, robot: RobotParams, controller: ControllerParams) -> None:
        super().__init__()
        self._target, self._robot, self._controller = np.asarray(target, dtype=float), robot, controller
        self._terms = self.DeclareAbstractInputPort("terms", AbstractValue.Make(None))
        self.DeclareVectorOutputPort(
            "directions", N_DIRECTIONS, self._calc, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def _calc(self, context: Context, output: BasicVector) -> None:
        terms: ErrorTerms = value(self._terms, context)
        warp_directions_into(terms, self._target, self._robot, self._controller, storage(output))


class WarpFeedback(LeafSystem):
    """Inputs ``directions`` (27, WarpDirections' at x_r), ``dynamics`` (N at the robot's state) and
    ``nu_ddot`` (6, JointTracking's ν̈_fb); output ``directions`` (27) = [E⁻¹(v₁ + v_II) − N ν̈_fb;
    E⁻¹v_V; E⁻¹v_P]: the feedback enters the unscaled part, as it enters E⁻¹v₁ for the ETG
    (:func:`~etg_drake.model.tracking.shifted_directions_into`), so that it is part of b in (TW-18)
    and VCC keeps the torque with the feedback inside the margins."""

    def __init__(self) -> None:
        super().__init__()
        self._dirs = self.DeclareVectorInputPort("directions", N_DIRECTIONS)
        self._dyn = self.DeclareAbstractInputPort("dynamics", AbstractValue.Make(None))
        self._fb = self.DeclareVectorInputPort("nu_ddot", N_CONTROLS)
        self.DeclareVectorOutputPort(
            "directions", N_DIRECTIONS, self._calc, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def _calc(self, context: Context, output: BasicVector) -> None:
        dyn: DynamicsTerms = value(self._dyn, context)
        d, out = vector(self._dirs, context), storage(output)
        # [E⁻¹(v₁ + v_II); E⁻¹v_V] as the ETG's [E⁻¹v₁; E⁻¹v₂]: the first half shifted, the second copied
        shifted_directions_into(d[: 2 * N_Q], dyn.n, vector(self._fb, context), out[: 2 * N_Q])
        out[2 * N_Q :] = d[2 * N_Q :]


class WarpParameters(LeafSystem):
    """DP of (TW-18).  Inputs ``directions`` (27), ``dynamics``, ``state`` (18, for q̇); output ``coef``
    (24) = [g; a_V; a_P; b], τ = β g + σ a_V + σ² a_P + b."""

    def __init__(self, paper_damping: bool) -> None:
        super().__init__()
        self._paper = paper_damping
        self._dirs = self.DeclareVectorInputPort("directions", N_DIRECTIONS)
        self._dyn = self.DeclareAbstractInputPort("dynamics", AbstractValue.Make(None))
        self._state = self.DeclareVectorInputPort("state", 2 * N_Q)
        self.DeclareVectorOutputPort(
            "coef",
            N_COEF_ROWS * N_CONTROLS,
            self._calc,
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )

    def _calc(self, context: Context, output: BasicVector) -> None:
        dyn: DynamicsTerms = value(self._dyn, context)
        qdot = vector(self._state, context)[N_Q:]
        warp_coefficients_into(
            dyn.pm, dyn.pc, vector(self._dirs, context), qdot, self._paper, storage(output)
        )


class _Limits:
    """The limited controls' indices and ε-margins (Eq. 19), prepared once."""

    def __init__(self, controller: ControllerParams) -> None:
        self.idx = np.array([CONTROL_NAMES.index(n) for n in controller.limited_controls], dtype=np.int64)
        self.lo, self.hi = safety_margins(
            np.array(controller.tau_min), np.array(controller.tau_max), controller.eps_tau
        )


class WarpControl(LeafSystem):
    """VCC of (TW).  Inputs ``coef`` (24, from DP), ``e`` (9) and ``bound`` (2, [σ cap, β_des] from
    the look-ahead); outputs ``u`` (1; u = σ² for constant ζ, σ for the paper's damping), ``warp``
    (3) = [σ, β, σ cap], ``warp_held`` (3, the warp of the last step, held for the logger) and
    ``state`` = [σ of the last step, infeasible-step count, braking-step count].  The step's selection,
    [σ, β, σ cap, feasible, braked], is computed once (output ``selection``) and read by the others.

    Each step: σ_rec by Eqs. (21)–(22) from the last σ (σ plays u's part), capped by the look-ahead, then
    :func:`~etg_drake.model.time_warp.select_warp`.
    """

    def __init__(self, controller: ControllerParams) -> None:
        super().__init__()
        tw = controller.time_warp
        self._c, self._paper, self._brake = controller, tw.paper_damping, tw.brake_rate_max
        self._lim, self._rho_scale, self._x_max = _Limits(controller), tw.rho_scale, tw.sigma_max
        self._blend = tw.sigma_max_distance_m
        self._coef = self.DeclareVectorInputPort("coef", N_COEF_ROWS * N_CONTROLS)
        self._e = self.DeclareVectorInputPort("e", N_Q)
        self._bound = self.DeclareVectorInputPort("bound", 2)
        if controller.u_initial == "largest_feasible":  # σ(0): the largest feasible value
            x_init = tw.sigma_max
        else:
            x_init = controller.u0 if self._paper else math.sqrt(controller.u0)
        self._state = self.DeclareDiscreteState(as_drake([x_init, 0.0, 0.0]))
        self._state_i = int(self._state)
        self.DeclarePeriodicDiscreteUpdateEvent(controller.period, 0.0, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        self._held = self.DeclareDiscreteState(N_WARP)
        self.DeclareInitializationDiscreteUpdateEvent(self._hold)
        deps = {self.all_input_ports_ticket(), self.discrete_state_ticket(self._state)}
        self._sel = self.DeclareVectorOutputPort(
            "selection", N_WARP + 2, self._calc_selection, prerequisites_of_calc=deps
        )
        self._warp = self.DeclareVectorOutputPort("warp", N_WARP, self._calc_warp, prerequisites_of_calc=deps)
        self.DeclareVectorOutputPort("u", 1, self._calc_u, prerequisites_of_calc=deps)
        self.DeclareStateOutputPort("state", self._state)
        self.DeclareStateOutputPort("warp_held", self._held)

    def _select(self, context: Context) -> tuple[Any, float]:
        c = self._c
        x_prev = float(context.get_discrete_state(self._state_i).GetAtIndex(0))
        e = vector(self._e, context)
        ex, ey, ez = e[:3].tolist()
        dist = math.sqrt(ex * ex + ey * ey + ez * ez)  # ‖k − p_f‖
        rho = self._rho_scale * growth_coefficient(dist, c.rho_min, c.rho_max)
        x_max = warp_ceiling(dist, self._x_max, self._blend)
        # Eq. (21) on the warp speed σ (u for the paper's damping), towards its ceiling
        x_rec = x_max * recover(min(x_prev, x_max) / x_max, rho, c.period)
        cap, beta_des = vector(self._bound, context).tolist()
        lim = self._lim
        vc = select_warp(
            vector(self._coef, context),
            lim.idx,
            lim.lo,
            lim.hi,
            min(x_rec, cap),
            beta_des,
            self._brake,
            x_max,
        )
        return vc, cap

    def _calc_selection(self, context: Context, output: BasicVector) -> None:
        vc, cap = self._select(context)
        set_vector(output, np.array([vc.sigma, vc.beta, cap, float(vc.feasible), float(vc.braked)]))

    def _calc_warp(self, context: Context, output: BasicVector) -> None:
        set_vector(output, vector(self._sel, context)[:N_WARP])

    def _calc_u(self, context: Context, output: BasicVector) -> None:
        x = float(vector(self._warp, context)[0])
        output.SetAtIndex(0, x if self._paper else x * x)

    def _hold(self, context: Context, state: DiscreteValues) -> EventStatus:
        set_discrete(state, self._held, vector(self._sel, context)[:N_WARP])
        return EventStatus.Succeeded()

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        sigma, _, _, feasible, braked = vector(self._sel, context).tolist()
        old = discrete(context, self._state)
        set_discrete(state, self._state, [sigma, old[1] + (1.0 - feasible), old[2] + braked])
        return self._hold(context, state)


class WarpScaling(LeafSystem):
    """TS of (TW).  Inputs ``directions`` (27), ``state`` (18, for q̇) and ``warp`` (3); outputs
    ``qddot`` (9) = β q̇ − E⁻¹(v₁ + v_II) − σ E⁻¹v_V − σ² E⁻¹v_P, and ``reference_directions`` (18) =
    [−q̈; 0]: what ReferenceModel reads as [E⁻¹v₁; E⁻¹v₂], so that it integrates this q̈ whatever its
    u (q̈_r = −(E⁻¹v₁ + u·0), Eq. 17's form).  On the online reference the instance that drives the
    reference model reads the directions without the feedback (the reference's own warped q̈)."""

    def __init__(self, paper_damping: bool) -> None:
        super().__init__()
        self._paper = paper_damping
        self._dirs = self.DeclareVectorInputPort("directions", N_DIRECTIONS)
        self._state = self.DeclareVectorInputPort("state", 2 * N_Q)
        self._warp = self.DeclareVectorInputPort("warp", N_WARP)
        deps = {self.all_input_ports_ticket()}
        self._qddot = self.DeclareVectorOutputPort("qddot", N_Q, self._calc, prerequisites_of_calc=deps)
        self.DeclareVectorOutputPort(
            "reference_directions", 2 * N_Q, self._calc_reference, prerequisites_of_calc=deps
        )

    def _calc_reference(self, context: Context, output: BasicVector) -> None:
        out = storage(output)
        out[:N_Q] = -vector(self._qddot, context)
        out[N_Q:] = 0.0

    def _calc(self, context: Context, output: BasicVector) -> None:
        sigma, beta, _ = vector(self._warp, context).tolist()
        qdot = vector(self._state, context)[N_Q:]
        warped_acceleration_into(vector(self._dirs, context), qdot, sigma, beta, self._paper, storage(output))


class LookAhead(LeafSystem):
    """The look-ahead of (TW): predicts the generator's own trajectory from the measured state at the
    current σ (β = 0, semi-implicit Euler with ``lookahead_step_s``), one predicted step per
    controller period, and bounds the speed so that the velocity-dependent torque b of (TW-18)
    along the prediction stays inside ``lookahead_torque_fraction`` of the margins.

    Inputs ``state`` (18, the measured [q; q̇]) and ``warp`` (VCC's, for this step's σ: read in the
    update only, so there is no loop through the output); output
    ``bound`` = [σ cap, β_des] (from the state only: no feedthrough).  When the speed bound
    λ < 1 (:func:`~etg_drake.model.time_warp.speed_bound`, the smallest over the last horizon and
    over this one so far), σ cap = λ σ(start of the horizon) and
    β_des = ln(λ)/``brake_time_s``; otherwise [σ_max, 0].  State: [x_p (18), step index, λ so far,
    σ at the horizon's start, λ of the last horizon, σ cap, β_des].
    """

    def __init__(
        self, target: np.ndarray, robot: RobotParams, controller: ControllerParams, rigid: RigidModel
    ) -> None:
        super().__init__()
        tw = controller.time_warp
        self._model = ErrorModel(target, robot, controller)
        self._target, self._robot, self._c = np.asarray(target, dtype=float), robot, controller
        self._rigid, self._lim = rigid, _Limits(controller)
        self._k_max, self._h, self._paper = tw.lookahead_steps(), tw.lookahead_step_s, tw.paper_damping
        self._fraction, self._brake_time, self._x_max = (
            tw.lookahead_torque_fraction,
            tw.brake_time_s,
            tw.sigma_max,
        )
        self._x = self.DeclareVectorInputPort("state", 2 * N_Q)
        self._vcc = self.DeclareVectorInputPort("warp", N_WARP)
        init = np.zeros(2 * N_Q + 6)
        init[2 * N_Q + 1 :] = [1.0, 1.0, 1.0, tw.sigma_max, 0.0]
        self._state = self.DeclareDiscreteState(as_drake(init))
        if self._k_max > 0:
            self.DeclarePeriodicDiscreteUpdateEvent(controller.period, 0.0, self._update)
            self.DeclareForcedDiscreteUpdateEvent(self._update)
        self.DeclareVectorOutputPort("bound", 2, self._calc, prerequisites_of_calc={self.xd_ticket()})

    def _calc(self, context: Context, output: BasicVector) -> None:
        set_vector(output, discrete(context, self._state)[2 * N_Q + 4 :])

    def predict(self, x_p: np.ndarray, sigma: float) -> tuple[np.ndarray, float]:
        """One predicted step from x_p at the scale σ: (the next x_p, the speed bound λ at x_p)."""
        q, qdot = x_p[:N_Q], x_p[N_Q:]
        d = warp_directions(self._model(x_p), self._target, self._robot, self._c)
        _, _, _, pm, pc = self._rigid.controller_terms(q, qdot)
        coef = np.empty(N_COEF_ROWS * N_CONTROLS)
        warp_coefficients_into(pm, pc, d, qdot, self._paper, coef)
        lam = speed_bound(coef[3 * N_CONTROLS + self._lim.idx], self._lim.lo, self._lim.hi, self._fraction)
        qddot = np.empty(N_Q)
        warped_acceleration_into(d, qdot, sigma, 0.0, self._paper, qddot)
        # semi-implicit Euler: reference_step with q̈ = −(E⁻¹v₁ + u E⁻¹v₂) for E⁻¹v₁ = −q̈, u = 0
        return reference_step(x_p, -qddot, qddot, 0.0, self._h), lam

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        s = discrete(context, self._state)
        n = 2 * N_Q
        k, lam_run, sigma0, lam_done, cap, beta_des = s[n:].tolist()
        if k == 0.0:
            s[:n] = vector(self._x, context)
            sigma0 = float(vector(self._vcc, context)[0])  # σ of this step (VCC's output)
            lam_run = 1.0
        x_next, lam = self.predict(s[:n], sigma0)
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
        s[n:] = [k, lam_run, sigma0, lam_done, cap, beta_des]
        set_discrete(state, self._state, s)
        return EventStatus.Succeeded()
