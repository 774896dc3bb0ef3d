"""Parameters as dataclasses, with Table 1 of the paper as the defaults, one module per thing they
parameterise: the robot (``robot``), the controller's gains, limits and virtual control
(``controller``), the joint-level tracking loop (``tracking``); the checks they share (``checks``)
and the loader (``loading``).  A generator's own parameters are its config, in its module of
:mod:`etg_drake.generators`; the simulated plant's are :mod:`etg_drake.plant.params`.

Every dataclass here loads from YAML with :func:`pydrake.common.yaml.yaml_load_typed` through
:func:`load_params`, which also validates the result: a bad value raises
:class:`etg_drake.errors.ConfigError` whose message names the field and the allowed range.  The
readings of the paper behind the defaults are in ``docs/paper-notes.md``.
"""

from etg_drake.params.checks import (
    UnderdampedGainsWarning,
    check_finite,
    check_in_range,
    check_nonnegative,
    check_positive,
    check_vector,
)
from etg_drake.params.controller import DEFAULT_R_COLUMNS, ControllerParams
from etg_drake.params.loading import load_params
from etg_drake.params.robot import RobotParams
from etg_drake.params.tracking import TrackingParams

__all__ = [
    "DEFAULT_R_COLUMNS",
    "ControllerParams",
    "RobotParams",
    "TrackingParams",
    "UnderdampedGainsWarning",
    "check_finite",
    "check_in_range",
    "check_nonnegative",
    "check_positive",
    "check_vector",
    "load_params",
]
