"""Exceptions that the package raises for bad input and runtime faults."""

from __future__ import annotations


class ConfigError(ValueError):
    """A parameter or scenario value is out of its allowed range, or an input file cannot be read.

    The message starts with the file (when the value came from one), then the dotted name of the
    offending field (e.g. ``controller.lambda_p``; empty for a fault of the file as a whole: not
    found, not text, a YAML syntax error), and states the allowed range or what was expected.
    """

    def __init__(self, field: str, message: str, *, file: str | None = None) -> None:
        self.field = field
        self.message = message
        self.file = file
        super().__init__(": ".join([*(p for p in (file, field) if p), message]))

    def in_file(self, file: str) -> ConfigError:
        """The same error, its message led by ``file`` (the file the value was read from)."""
        return ConfigError(self.field, self.message, file=file)


class SingularConfigurationError(ValueError):
    """A matrix the generator must invert (the chosen 𝒥_R, or E) is singular."""
