"""Loading a parameter dataclass (or a scenario) from YAML with Drake's ``yaml_load_typed``."""

from pathlib import Path
from typing import Any, TypeVar

from etg_drake.errors import ConfigError

T = TypeVar("T")


def load_params(schema: type[T], filename: str | Path | None = None, data: str | None = None) -> T:
    """Load a parameter dataclass from a YAML file or string and validate it.

    Keys left out keep their defaults (Table 1).  Unknown keys, values of the
    wrong type, wrong vector lengths and out-of-range values raise
    :class:`ConfigError` naming the field.
    """
    from pydrake.common.yaml import yaml_load_typed

    if (filename is None) == (data is None):
        raise TypeError("load_params: give exactly one of filename or data")
    kwargs: dict[str, Any] = {"schema": schema}
    if filename is not None:
        kwargs["filename"] = str(filename)
    else:
        kwargs["data"] = data
    where = str(filename) if filename is not None else "<yaml>"
    try:
        result = yaml_load_typed(**kwargs)
    except RuntimeError as err:  # yaml_load_typed reports schema errors this way
        raise ConfigError(where, str(err)) from None
    validate = getattr(result, "validate", None)
    if validate is not None:
        validate()
    assert isinstance(result, schema)
    return result
