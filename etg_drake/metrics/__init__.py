"""The figures of merit of logged runs, one concern per module, every public name re-exported here.

* :mod:`~etg_drake.metrics.spectra` — the task-time rule, spectra, band RMS, gravity removal, limits;
* :mod:`~etg_drake.metrics.run` — :func:`compute_metrics`, the ``metrics.json`` of one run;
* :mod:`~etg_drake.metrics.claims` — the figures the paper's claims are checked on.

Pure numpy (no pydrake, no matplotlib).  The definitions, and the reasons for them, are in
``docs/analysis.md``.
"""

from etg_drake.metrics.claims import (
    CLAIM_BANDS_HZ,
    EARLY_PHASE_S,
    band_ratios,
    early_late_rms,
    path_gap,
    spectrum_peaks,
    u_rate_by_headroom,
)
from etg_drake.metrics.run import (
    METRIC_KEYS,
    RESIDUAL_WINDOW_S,
    compute_metrics,
    generator_name,
    limited_controls,
    link4_pitch,
    residual_vibration,
    signal,
    tip_positions,
    true_tip_task,
)
from etg_drake.metrics.spectra import (
    DEFAULT_TOLERANCE_M,
    LIMIT_EXCESS_ATOL,
    VIBRATION_BAND_HZ,
    TipAccelFigures,
    amplitude_spectrum,
    band_pass,
    band_rms,
    first_reach_time,
    gravity_in_sensor,
    gravity_removed,
    limit_excess,
    rms,
    safety_margins,
    task_time,
    tip_accel_figures,
    uniform_samples,
)

__all__ = [
    "CLAIM_BANDS_HZ",
    "DEFAULT_TOLERANCE_M",
    "EARLY_PHASE_S",
    "LIMIT_EXCESS_ATOL",
    "METRIC_KEYS",
    "RESIDUAL_WINDOW_S",
    "VIBRATION_BAND_HZ",
    "TipAccelFigures",
    "amplitude_spectrum",
    "band_pass",
    "band_ratios",
    "band_rms",
    "compute_metrics",
    "early_late_rms",
    "first_reach_time",
    "generator_name",
    "gravity_in_sensor",
    "gravity_removed",
    "limit_excess",
    "limited_controls",
    "link4_pitch",
    "path_gap",
    "residual_vibration",
    "rms",
    "safety_margins",
    "signal",
    "spectrum_peaks",
    "task_time",
    "tip_accel_figures",
    "tip_positions",
    "true_tip_task",
    "u_rate_by_headroom",
    "uniform_samples",
]
