"""A retiming s(t) of the TG's path (the :class:`Profile` every retiming returns) and its sampling."""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class Profile(Protocol):
    """A retiming s(t) of a path, t ∈ [0, duration], s from 0 to L, at rest at both ends."""

    @property
    def duration(self) -> float: ...

    def evaluate(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(s, ṡ, s̈) at times ``t`` (clipped to [0, duration])."""
        ...


def sample(profile: Profile, dt: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(t, s, ṡ, s̈) at a step ``dt`` from 0 to the profile's duration (its end included)."""
    n = max(2, math.ceil(profile.duration / dt) + 1)
    t = np.linspace(0.0, profile.duration, n)
    return (t, *profile.evaluate(t))
