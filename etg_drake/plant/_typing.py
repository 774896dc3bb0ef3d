"""Typing helper: pydrake's stubs spell numpy arrays in a way numpy's own types do not match."""

from typing import Any

import numpy as np
from numpy.typing import ArrayLike


def arr(x: ArrayLike) -> Any:
    """``np.asarray(x, float)`` typed as Any, to pass to pydrake functions."""
    return np.asarray(x, dtype=float)
