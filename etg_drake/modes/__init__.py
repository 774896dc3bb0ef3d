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

The parts: :mod:`~etg_drake.modes.experiment` (steps 1–3 and the result),
:mod:`~etg_drake.modes.pencil` (the matrix-pencil fit, numpy only),
:mod:`~etg_drake.modes.linearisation` (step 4), :mod:`~etg_drake.modes.report` (the figure and the
printed table); their public names are imported from here.
"""

from etg_drake.modes.experiment import (
    AXES,
    DECAY_S,
    FIT_DELAY_S,
    PULSE_N,
    PULSE_S,
    REST_S,
    ModesResult,
    identify_modes,
)
from etg_drake.modes.linearisation import PredictedMode, matching_prediction, predicted_modes
from etg_drake.modes.pencil import BAND_HZ, Mode, dominant_mode, fit_axis, matrix_pencil
from etg_drake.modes.report import format_table, plot_modes

__all__ = [
    "AXES",
    "BAND_HZ",
    "DECAY_S",
    "FIT_DELAY_S",
    "PULSE_N",
    "PULSE_S",
    "REST_S",
    "Mode",
    "ModesResult",
    "PredictedMode",
    "dominant_mode",
    "fit_axis",
    "format_table",
    "identify_modes",
    "matching_prediction",
    "matrix_pencil",
    "plot_modes",
    "predicted_modes",
]
