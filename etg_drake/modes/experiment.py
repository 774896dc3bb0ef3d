"""The closed loop's vibration modes: identified from a free decay, predicted by linearisation.

``etg-drake modes`` (docs/plant.md, "Closed-loop modes"):

1. The robot rests under the scenario's generator with the target at its own tip k(q₀), for
   :data:`REST_S`.
2. A known disturbance: a force pulse at the tip (``ExternallyAppliedSpatialForce``,
   :data:`PULSE_N` for :data:`PULSE_S`, along the sensor's Y and Z at q₀).
3. The free decay of the tip acceleration (accelerometer, gravity removed by subtracting the
   rest reading) is fitted per axis with the matrix-pencil method (:func:`matrix_pencil`):
   frequency, damping ratio and amplitude of each damped sinusoid.
4. The prediction: the eigenvalues of the closed loop's one-step map x_{k+1} = F(x_k) at rest,
   linearised by central differences of the diagram's discrete update
   (:func:`predicted_modes`): s = ln(z)/h, f = |Im s|/2π, ζ = −Re s/|s|.  Each predicted mode is
   labelled by how much it moves the tip along the sensor's X, Y, Z.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from etg_drake.reference import is_tracking

FloatArray = NDArray[np.float64]

REST_S = 0.6
"""Closed-loop rest before the pulse, s (the loop settles on its own tip)."""
PULSE_S = 0.01
"""Duration of the tip force pulse, s."""
PULSE_N = 20.0
"""Magnitude of the tip force pulse, N (impulse 0.2 N·s)."""
DECAY_S = 1.0
"""Length of the fitted free decay, s."""
FIT_DELAY_S = 0.01
"""Start of the fit after the pulse ends, s."""
BAND_HZ = (5.0, 50.0)
"""Modes are looked for in this band (the paper's Fig. 9 shows 0–50 Hz)."""
AXES = ("X", "Y", "Z")


@dataclasses.dataclass(frozen=True)
class Mode:
    """One damped sinusoid A e^{−ζωt} cos(ω_d t + φ): natural frequency f (Hz), ζ, amplitude A."""

    frequency_hz: float
    damping_ratio: float
    amplitude: float


def matrix_pencil(y: ArrayLike, dt: float, order: int = 8, pencil: int | None = None) -> list[Mode]:
    """Damped sinusoids of a uniformly sampled real signal y_k = Σ Aᵢ e^{sᵢ k dt} (matrix pencil).

    Hua & Sarkar (1990): with the Hankel matrix Y (N−L)×(L+1) of y, its truncated SVD keeps
    ``order`` components; the poles z = e^{s dt} are the eigenvalues of V₁⁺ V₂ (V without its
    last / first row), the amplitudes the least-squares fit of y on zᵏ.  Complex pairs are
    merged into one :class:`Mode` (amplitude of the real sinusoid, 2|A|), real poles dropped.
    Sorted by amplitude, largest first.
    """
    x = np.asarray(y, dtype=float).reshape(-1)
    n = x.size
    lp = pencil if pencil is not None else n // 3
    if not 2 <= order <= lp < n - order:
        raise ValueError(
            f"matrix_pencil: need 2 <= order ({order}) <= pencil ({lp}) < N - order ({n - order})"
        )
    hankel = np.lib.stride_tricks.sliding_window_view(x, lp + 1)  # (N − L, L + 1)
    _, _, vt = np.linalg.svd(hankel, full_matrices=False)
    v = vt[:order].T  # (L + 1, order)
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:])
    powers = z[None, :] ** np.arange(n)[:, None]
    amp = np.linalg.lstsq(powers, x.astype(complex), rcond=None)[0]
    modes = []
    for zi, ai in zip(z, amp, strict=True):
        if zi.imag <= 1e-9:  # keep one of each conjugate pair; drop real poles
            continue
        s = np.log(zi) / dt
        omega_n = abs(s)
        modes.append(Mode(float(omega_n / (2 * math.pi)), float(-s.real / omega_n), float(2 * abs(ai))))
    return sorted(modes, key=lambda m: -m.amplitude)


def dominant_mode(modes: Sequence[Mode], band: tuple[float, float] = BAND_HZ) -> Mode | None:
    """The largest-amplitude mode with a frequency inside ``band`` and a positive ζ, or None."""
    inside = [m for m in modes if band[0] <= m.frequency_hz <= band[1] and m.damping_ratio > 0]
    return max(inside, key=lambda m: m.amplitude) if inside else None


# ------------------------------------------------------------------ prediction


@dataclasses.dataclass(frozen=True)
class PredictedMode:
    """An oscillatory eigenvalue of the linearised closed loop and the tip motion it causes."""

    frequency_hz: float
    damping_ratio: float
    tip_participation: tuple[float, float, float]
    """|tip velocity| along sensor X, Y, Z of the eigenvector, normalised to the largest of all modes."""


def predicted_modes(built: Any, context: Any, step: float = 1e-6) -> list[PredictedMode]:
    """Oscillatory modes of the closed loop at ``context`` from the Jacobian of its one-step map.

    Every discrete update of the diagram (the plant's step, the controller's holds and states)
    must share one period h (the plant's time step = the controller period); the map is one
    Simulator step of h from a copy of ``context`` with the perturbed discrete state (the
    discrete MultibodyPlant's step is not a periodic event Drake's ``EvalUniquePeriodicDiscreteUpdate``
    would run).  Central differences of ``step`` per state.
    """
    diagram = built.diagram
    plant = built.youbot.plant
    h = built.youbot.params.time_step
    if abs(built.scenario.controller.period - h) > 1e-12:
        raise ValueError("predicted_modes: needs controller.period == plant.time_step")
    ctx = context.Clone()
    x0 = _discrete_vector(ctx.get_discrete_state())
    n = x0.size
    jac = np.empty((n, n))
    for i in range(n):
        cols = []
        for sign in (1.0, -1.0):
            x = x0.copy()
            x[i] += sign * step
            cols.append(_one_step(diagram, ctx, x, h))
        jac[:, i] = (cols[0] - cols[1]) / (2 * step)
    _set_discrete(ctx, x0)
    z, vecs = np.linalg.eig(jac)
    # Tip velocity of each eigenvector, in the sensor (tip) frame at rest.
    pc = plant.GetMyContextFromRoot(ctx)
    tip = plant.GetFrameByName("tip")
    jv = plant.CalcJacobianTranslationalVelocity(
        pc, _jacobian_wrt_v(), tip, np.zeros(3), plant.world_frame(), plant.world_frame()
    )
    r_ws = tip.CalcPoseInWorld(pc).rotation().matrix()
    jv_s = r_ws.T @ jv
    plant_x = _plant_state_slice(diagram, plant, ctx)
    nq = plant.num_positions()
    out = []
    raw = []
    for zi, vi in zip(z, vecs.T, strict=True):
        if zi.imag <= 1e-12 or abs(zi) < 1e-9:
            continue
        s = np.log(zi) / h
        f = abs(s.imag) / (2 * math.pi)
        if not BAND_HZ[0] / 5 <= f <= 0.5 / h:
            continue
        v_plant = vi[plant_x][nq:]
        part = np.abs(jv_s @ v_plant) / max(np.linalg.norm(vi), 1e-300)
        raw.append((abs(s) / (2 * math.pi), float(-s.real / abs(s)), part))
    scale = max((float(np.max(p)) for _, _, p in raw), default=1.0) or 1.0
    for fn, zeta, part in raw:
        p = part / scale
        out.append(PredictedMode(float(fn), zeta, (float(p[0]), float(p[1]), float(p[2]))))
    return sorted(out, key=lambda m: m.frequency_hz)


def _jacobian_wrt_v() -> Any:
    from pydrake.multibody.tree import JacobianWrtVariable

    return JacobianWrtVariable.kV


def _one_step(diagram: Any, ctx: Any, x: FloatArray, h: float) -> FloatArray:
    """The diagram's discrete state one step h after ``ctx`` with its discrete state set to ``x``."""
    from pydrake.systems.analysis import Simulator

    c = ctx.Clone()
    _set_discrete(c, x)
    sim = Simulator(diagram, c)
    sim.Initialize()
    sim.AdvanceTo(c.get_time() + h)
    return _discrete_vector(c.get_discrete_state())


def _discrete_vector(values: Any) -> FloatArray:
    """All groups of a DiscreteValues, concatenated."""
    return np.concatenate([np.array(values.get_vector(g).CopyToVector()) for g in range(values.num_groups())])


def _set_discrete(ctx: Any, x: FloatArray) -> None:
    values = ctx.get_mutable_discrete_state()
    start = 0
    for g in range(values.num_groups()):
        vec = values.get_mutable_vector(g)
        vec.SetFromVector(x[start : start + vec.size()])
        start += vec.size()


def _plant_state_slice(diagram: Any, plant: Any, ctx: Any) -> slice:
    """Where the plant's [q; v] sits in the diagram's discrete state vector."""
    x_all = _discrete_vector(ctx.get_discrete_state())
    x_plant = np.array(plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(ctx)))
    m = x_plant.size
    for start in range(x_all.size - m + 1):
        if np.array_equal(x_all[start : start + m], x_plant):
            return slice(start, start + m)
    raise RuntimeError("predicted_modes: the plant state is not a contiguous part of the diagram state")


def matching_prediction(
    mode: Mode, predicted: Sequence[PredictedMode], axis: int, min_participation: float = 0.05
) -> PredictedMode | None:
    """The predicted mode nearest in frequency to ``mode`` among those that move the tip along ``axis``."""
    cands = [
        p for p in predicted if p.tip_participation[axis] >= min_participation * max(p.tip_participation)
    ]
    if not cands:
        return None
    return min(cands, key=lambda p: abs(p.frequency_hz - mode.frequency_hz))


# ------------------------------------------------------------------ experiment


@dataclasses.dataclass
class ModesResult:
    """What ``etg-drake modes`` measured."""

    generator: str
    tracking: bool
    t: FloatArray
    """Accelerometer sample times of the decay window, s (from the pulse's end)."""
    accel: FloatArray
    """Gravity-removed tip acceleration in the window, (N, 3), m/s²."""
    identified: list[list[Mode]]
    """Fitted modes per axis X, Y, Z."""
    predicted: list[PredictedMode]
    status: str

    def table(self, min_relative_amplitude: float = 0.1) -> list[dict[str, Any]]:
        """Per axis, every identified mode in 5–50 Hz (ζ in (0, 0.5), amplitude at least
        ``min_relative_amplitude`` of the axis' largest there) and its matching prediction."""
        rows = []
        for a, name in enumerate(AXES):
            inside = [
                m for m in self.identified[a]
                if BAND_HZ[0] <= m.frequency_hz <= BAND_HZ[1] and 0.0 < m.damping_ratio < 0.5
            ]  # fmt: skip
            top = max((m.amplitude for m in inside), default=0.0)
            for m in sorted(inside, key=lambda m: m.frequency_hz):
                if m.amplitude < min_relative_amplitude * top:
                    continue
                pred = matching_prediction(m, self.predicted, a)
                rows.append(
                    {
                        "axis": name,
                        "frequency_hz": m.frequency_hz,
                        "damping_ratio": m.damping_ratio,
                        "amplitude_m_s2": m.amplitude,
                        "predicted_frequency_hz": None if pred is None else pred.frequency_hz,
                        "predicted_damping_ratio": None if pred is None else pred.damping_ratio,
                        "frequency_error": None if pred is None else m.frequency_hz / pred.frequency_hz - 1.0,
                    }
                )
        return rows

    def band_modes(self, axis: str, band: tuple[float, float] = (10.0, 20.0)) -> list[dict[str, Any]]:
        """The table's rows of ``axis`` whose identified frequency lies in ``band``."""
        return [r for r in self.table() if r["axis"] == axis and band[0] <= r["frequency_hz"] <= band[1]]

    def to_json(self) -> dict[str, Any]:
        return {
            "generator": self.generator,
            "tracking": self.tracking,
            "status": self.status,
            "pulse": {"force_n": PULSE_N, "duration_s": PULSE_S, "rest_s": REST_S, "decay_s": DECAY_S},
            "table": self.table(),
            "identified": {
                name: [dataclasses.asdict(m) for m in self.identified[a]] for a, name in enumerate(AXES)
            },
            "predicted": [dataclasses.asdict(p) for p in self.predicted],
        }


def identify_modes(scenario: Any) -> ModesResult:
    """Rest at the own tip, pulse the tip, fit the decay, linearise the loop: see the module docstring."""
    from pydrake.multibody.math import SpatialForce
    from pydrake.multibody.plant import ExternallyAppliedSpatialForce

    from etg_drake.model.kinematics import end_effector_position
    from etg_drake.plant._typing import arr
    from etg_drake.simulate import run

    rest = dataclasses.replace(
        scenario,
        target=[float(v) for v in end_effector_position(scenario.q0_array, scenario.robot)],
        duration=REST_S,
    )
    outcome = run(rest)
    built, sim = outcome.built, outcome.simulator
    ctx = sim.get_mutable_context()
    plant = built.youbot.plant
    pc = plant.GetMyMutableContextFromRoot(ctx)
    predicted = predicted_modes(built, ctx) if outcome.status in ("ok", "not_reached") else []
    # Tip force pulse along the sensor's Y and Z (at rest), applied at the tip point of link 4.
    tip = plant.GetFrameByName("tip")
    r_ws = tip.CalcPoseInWorld(pc).rotation().matrix()
    direction = r_ws @ np.array([0.0, 1.0, 1.0]) / math.sqrt(2.0)
    force = ExternallyAppliedSpatialForce()
    force.body_index = built.youbot.tip_body.index()
    force.p_BoBq_B = tip.GetFixedPoseInBodyFrame().translation()
    force.F_Bq_W = SpatialForce(arr(np.zeros(3)), arr(PULSE_N * direction))
    port = plant.get_applied_spatial_force_input_port()
    t0 = ctx.get_time()
    status = outcome.status
    try:
        port.FixValue(pc, [force])
        sim.AdvanceTo(t0 + PULSE_S)
        port.FixValue(pc, [])
        sim.AdvanceTo(t0 + PULSE_S + FIT_DELAY_S + DECAY_S)
    except RuntimeError as err:  # the loop could not hold the arm
        status = f"diverged: {err}"
    log = built.loggers["accel"].FindLog(ctx)
    t_all = np.asarray(log.sample_times(), dtype=float)
    a_all = np.asarray(log.data(), dtype=float).T
    before = (t_all > t0 - 0.2) & (t_all <= t0)
    a_rest = a_all[before].mean(axis=0) if np.any(before) else np.zeros(3)
    t_fit0 = t0 + PULSE_S + FIT_DELAY_S
    keep = t_all >= t_fit0 - 1e-9
    t, accel = t_all[keep] - t_fit0, a_all[keep] - a_rest
    identified = [fit_axis(t, accel[:, a]) for a in range(3)] if t.size > 50 else [[], [], []]
    return ModesResult(
        scenario.generator,
        is_tracking(scenario.reference_source),
        t,
        accel,
        identified,
        predicted,
        status,
    )


def fit_axis(t: FloatArray, y: FloatArray, order: int = 16) -> list[Mode]:
    """Matrix-pencil modes of one axis' decay, decimated to 500 Hz (the fit needs ≤ 50 Hz)."""
    dt = float(np.median(np.diff(t)))
    step = max(1, round(0.002 / dt))
    ys = y[::step]
    return matrix_pencil(ys, dt * step, order=order)


def plot_modes(result: ModesResult, path: Path) -> Path:
    """Decay per axis with the dominant fitted mode, and the predicted modes' frequencies."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    rows = result.table()
    for a, ax in enumerate(axes):
        ax.plot(result.t, result.accel[:, a], lw=0.8, label=f"tip acceleration {AXES[a]} (gravity removed)")
        found = [
            f"{r['frequency_hz']:.1f} Hz ζ {r['damping_ratio']:.3f}"
            + (
                ""
                if r["predicted_frequency_hz"] is None
                else f" (pred. {r['predicted_frequency_hz']:.1f} Hz)"
            )
            for r in rows
            if r["axis"] == AXES[a]
        ]
        ax.set_title(f"{AXES[a]}: " + ("; ".join(found) if found else "no mode in 5–50 Hz"), fontsize=9)
        ax.set_ylabel("m/s²")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time after the pulse, s")
    fig.suptitle(
        f"closed-loop free decay after a {PULSE_N:g} N × {PULSE_S * 1e3:g} ms tip pulse ({result.generator})"
    )
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def format_table(result: ModesResult) -> str:
    """The table ``etg-drake modes`` prints (Markdown)."""

    def f(v: float | None, fmt: str) -> str:
        return "—" if v is None else format(v, fmt)

    lines = [
        "| axis | identified f, Hz | ζ | amplitude, m/s² | predicted f, Hz | predicted ζ | f error |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in result.table():
        err = row["frequency_error"]
        lines.append(
            f"| {row['axis']} | {row['frequency_hz']:.2f} | {row['damping_ratio']:.3f} | "
            f"{row['amplitude_m_s2']:.3g} | {f(row['predicted_frequency_hz'], '.2f')} | "
            f"{f(row['predicted_damping_ratio'], '.3f')} | {'—' if err is None else f'{100 * err:+.1f} %'} |"
        )
    lines.append("")
    lines.append(
        "predicted oscillatory modes of the closed loop (f in 1–500 Hz; tip participation X / Y / Z):"
    )
    for p in result.predicted:
        if p.frequency_hz <= 60 and max(p.tip_participation) > 1e-3:
            px, py, pz = p.tip_participation
            lines.append(
                f"  {p.frequency_hz:7.2f} Hz  ζ = {p.damping_ratio:.3f}  tip {px:.3f} / {py:.3f} / {pz:.3f}"
            )
    return "\n".join(lines)
