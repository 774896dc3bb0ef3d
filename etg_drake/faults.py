"""How a run's fault is named: the physics failed (``diverged``), the configuration is singular
(``ill_conditioned``), or the code failed (``error``); see :mod:`etg_drake.simulate`."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

STATE_LIMIT = 1.0e6
"""|x| of the plant state (positions in m or rad, velocities per s) above which a run has ``diverged``."""
SOLVER_FAILURES = (
    "The SAP solver failed to converge",
    "MultibodyPlant's discrete update solver failed to converge",
)
"""How Drake 1.51 reports a failed contact solve: ``Simulator.AdvanceTo`` raises a ``RuntimeError``
(C++ ``std::runtime_error``) whose message starts with one of these (SAP, the plant's solver here;
the other is the TAMSI one); the run has then ``diverged``."""
TRACEBACK_FILE = "traceback.txt"
"""Written beside ``metrics.json`` for a run that ended in ``error``."""


def plant_state_fault(x: FloatArray) -> str:
    """Why the plant state ``x`` has diverged ("" if it has not): non-finite or beyond :data:`STATE_LIMIT`."""
    if not np.all(np.isfinite(x)):
        return "plant state non-finite"
    if np.max(np.abs(x), initial=0.0) > STATE_LIMIT:
        return f"plant state beyond {STATE_LIMIT:.0e}"
    return ""


def classify_fault(err: Exception, x: FloatArray, t: float) -> tuple[str, str]:
    """The status and detail of a run in which ``err`` was raised at time ``t``, the plant state being ``x``.

    In order: a singular configuration (:class:`~etg_drake.errors.SingularConfigurationError`)
    is ``ill_conditioned``; a ``RuntimeError`` whose message starts as one of
    :data:`SOLVER_FAILURES` (the contact solver gave up) is ``diverged``; so is any exception while
    the plant state is non-finite or beyond :data:`STATE_LIMIT` (the physics went first, a block then
    failed on it).  Any other exception — a bug in a block, a wrong port size, NaN torques from a
    finite state — is ``error``: its detail names the exception, its traceback is the caller's to keep.
    """
    from etg_drake.errors import SingularConfigurationError

    first_line = (str(err).strip().splitlines() or [""])[0]
    if isinstance(err, SingularConfigurationError):
        return "ill_conditioned", f"singular configuration at t = {t:.3f} s: {first_line}"
    if isinstance(err, RuntimeError) and any(str(err).lstrip().startswith(m) for m in SOLVER_FAILURES):
        return "diverged", f"contact solver failed at t = {t:.3f} s: {first_line}"
    why = plant_state_fault(x)
    if why:
        return "diverged", f"{why} at t = {t:.3f} s ({type(err).__name__}: {first_line})"
    return "error", f"{type(err).__name__} at t = {t:.3f} s: {first_line} (traceback in {TRACEBACK_FILE})"
