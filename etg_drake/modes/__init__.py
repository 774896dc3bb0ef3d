"""The closed loop's vibration modes: identified from a free decay, predicted by linearisation.

The parts are in :mod:`~etg_drake.modes.experiment`; this package names them where they have
always been imported from (``etg_drake.modes``).
"""

from etg_drake.modes.experiment import (
    AXES,
    BAND_HZ,
    DECAY_S,
    FIT_DELAY_S,
    PULSE_N,
    PULSE_S,
    REST_S,
    Mode,
    ModesResult,
    PredictedMode,
    dominant_mode,
    fit_axis,
    format_table,
    identify_modes,
    matching_prediction,
    matrix_pencil,
    plot_modes,
    predicted_modes,
)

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
