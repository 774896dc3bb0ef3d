"""Exceptions that the package raises for bad input and runtime faults."""

from __future__ import annotations


class ConfigError(ValueError):
    """A parameter or scenario value is out of its allowed range.

    The message always starts with the dotted name of the offending field
    (e.g. ``controller.lambda_p``) and states the allowed range.
    """

    def __init__(self, field: str, message: str) -> None:
        self.field = field
        super().__init__(f"{field}: {message}")


class SingularConfigurationError(ValueError):
    """A matrix the generator must invert (the chosen 𝒥_R, or E) is singular."""
