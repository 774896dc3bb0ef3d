"""The checks every parameter's ``validate`` uses: each raises :class:`~etg_drake.errors.ConfigError`
naming the field and its allowed range."""

import math
from collections.abc import Sequence

from etg_drake.errors import ConfigError


class UnderdampedGainsWarning(UserWarning):
    """Λ_V < 2√Λ_P: allowed (a user may want it), but outside the paper's monotonicity condition."""


def check_finite(field: str, value: float) -> None:
    """Raise if ``value`` is NaN or infinite."""
    if not math.isfinite(value):
        raise ConfigError(field, f"must be a finite number, got {value!r}")


def check_positive(field: str, value: float) -> None:
    """Raise unless ``0 < value < ∞``."""
    check_finite(field, value)
    if not value > 0.0:
        raise ConfigError(field, f"must be > 0 (allowed range (0, inf)), got {value!r}")


def check_nonnegative(field: str, value: float) -> None:
    """Raise unless ``0 ≤ value < ∞``."""
    check_finite(field, value)
    if not value >= 0.0:
        raise ConfigError(field, f"must be >= 0 (allowed range [0, inf)), got {value!r}")


def check_in_range(field: str, value: float, lo: float, hi: float) -> None:
    """Raise unless ``lo ≤ value ≤ hi``."""
    check_finite(field, value)
    if not lo <= value <= hi:
        raise ConfigError(field, f"must lie in [{lo}, {hi}], got {value!r}")


def check_vector(field: str, value: Sequence[float], length: int) -> None:
    """Raise unless ``value`` has ``length`` finite entries."""
    if len(value) != length:
        raise ConfigError(field, f"must have exactly {length} entries, got {len(value)}")
    for i, v in enumerate(value):
        check_finite(f"{field}[{i}]", float(v))
