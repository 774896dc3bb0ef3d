"""Atomic writers for run outputs (metrics JSON, logs as ``.npz``, replay HTML).

Each writer puts the data into a temporary file in the destination's own
directory (so the final rename never crosses a file system), flushes and
fsyncs it, then ``os.replace``-s it over the destination and fsyncs the
directory.  A reader therefore sees either the old file or the complete new
one, never a truncated file, even if the process dies mid-write; on any
error the temporary file is removed.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np

TEMP_SUFFIX = ".tmp"
"""Suffix of the temporary files (they start with ``.<name>.``); a test checks none are left."""


def _fsync_dir(directory: Path) -> None:
    # Directory fsync makes the rename durable; not supported everywhere (e.g. some CI file systems).
    with contextlib.suppress(OSError):
        fd = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _current_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def _atomic_binary(path: str | os.PathLike[str]) -> Iterator[IO[bytes]]:
    dest = Path(path)
    dest.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=TEMP_SUFFIX, dir=dest.parent)
    tmp = Path(tmp_name)
    os.chmod(tmp, 0o666 & ~_current_umask())  # mkstemp makes 0600; outputs get the usual mode
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, dest)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(dest.parent)


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; return the path."""
    with _atomic_binary(path) as fh:
        fh.write(data)
    return Path(path)


def write_text_atomic(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically; return the path."""
    return write_bytes_atomic(path, text.encode(encoding))


def to_jsonable(obj: Any) -> Any:
    """Plain-Python copy of ``obj`` for JSON: numpy scalars/arrays → floats/lists, NaN/±inf → None.

    Keys of mappings become strings; tuples become lists; ``Path`` becomes str.
    """
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, bool | np.bool_):
        return bool(obj)
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        value = float(obj)
        return value if math.isfinite(value) else None
    if isinstance(obj, str | np.str_):
        return str(obj)
    if isinstance(obj, Path):
        return str(obj)
    if obj is None:
        return None
    raise TypeError(f"not JSON-serialisable: {type(obj).__name__}")


def write_json_atomic(path: str | os.PathLike[str], obj: Any, *, indent: int | None = 2) -> Path:
    """Write ``obj`` as JSON (via :func:`to_jsonable`: NaN → null) to ``path`` atomically.

    Strict JSON (``allow_nan=False``): a value that cannot be represented
    raises before anything is written.
    """
    text = json.dumps(to_jsonable(obj), indent=indent, allow_nan=False, sort_keys=False) + "\n"
    return write_text_atomic(path, text)


def save_npz_atomic(
    path: str | os.PathLike[str],
    arrays: Mapping[str, Any],
    *,
    compressed: bool = False,
) -> Path:
    """Save ``arrays`` as a ``.npz`` at ``path`` atomically (the name is used as given).

    Values are converted with :func:`numpy.asarray`; object arrays are
    refused, so the file loads with ``np.load(path)`` (``allow_pickle=False``).
    """
    data = {str(k): np.asarray(v) for k, v in arrays.items()}
    for key, value in data.items():
        if value.dtype == object:
            raise TypeError(f"save_npz_atomic: array {key!r} has dtype object (would need pickle)")
    saver: Callable[..., None] = np.savez_compressed if compressed else np.savez
    with _atomic_binary(path) as fh:
        saver(fh, **data)
    return Path(path)


def load_npz(path: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """Load a ``.npz`` into a plain dict (no pickle), e.g. a ``log.npz`` for :mod:`etg_drake.metrics`."""
    with np.load(path, allow_pickle=False) as data:
        return {k: data[k] for k in data.files}
