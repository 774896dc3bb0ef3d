"""The closed loop's predicted modes: eigenvalues of its one-step map, linearised at rest.

Central differences of the diagram's discrete update give the Jacobian of x_{k+1} = F(x_k);
s = ln(z)/h, f = |Im s|/2π, ζ = −Re s/|s| of each oscillatory eigenvalue z, labelled by how much
its eigenvector moves the tip along the sensor's X, Y, Z.  pydrake is imported inside the functions.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from etg_drake.modes.pencil import BAND_HZ, Mode

FloatArray = NDArray[np.float64]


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
