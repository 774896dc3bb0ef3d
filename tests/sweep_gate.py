"""A gate in a sweep's worker processes, so that a test decides which runs finish before a stop or a kill.

Installed in a worker, it wraps :func:`etg_drake.simulate.run` for the sweep's tasks (the calls that
pass a ``stop``; the workers' warm-up passes none and is left alone): the first ``free`` runs to
start under a gate directory run through; every later run simulates its first chunk (also when the
stop came before), then leaves a file ``held-<worker pid>-<n>`` in the directory and waits, without
simulating further, until its stop is requested (the sweep's stop event) or the file ``release``
appears in the directory.  How fast the machine is then changes nothing in which runs finish: a
held run ends ``interrupted`` at t = one chunk after the stop, or goes on when the test releases it.

Two ways in: :func:`install` / :func:`uninstall` through ``client.run`` on a running cluster (this
module travels to the workers by value), and Dask's worker preload of this file with
:data:`GATE_DIR_ENV` naming the directory, for the workers that a tested command starts itself
(:func:`preload_env`).
"""

from __future__ import annotations

import itertools
import os
import sys
import time
from pathlib import Path
from typing import Any

import cloudpickle

cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers need not find this file

GATE_DIR_ENV = "ETG_DRAKE_TEST_SWEEP_GATE"
"""The gate's directory, for a worker that loads this file as its preload."""
HOLD_LIMIT_S = 600.0
"""A held run that nothing releases in this long raises (the run ends ``error``): the test then fails
on the run's status instead of hanging."""
POLL_S = 0.05


class _HeldStop:
    """The run's stop request as :func:`etg_drake.simulate.run` reads it, before each chunk: the first
    read says no (the run simulates its first chunk whatever came), the second marks the run held and
    returns only once the stop (or the release) came; the later ones are the stop's."""

    def __init__(self, stop: Any, gate: Path) -> None:
        self._stop = stop
        self._gate = gate
        self._reads = 0

    @property
    def signal_name(self) -> str:
        return str(self._stop.signal_name)

    @property
    def requested(self) -> bool:
        self._reads += 1
        if self._reads == 1:
            return False
        if self._reads == 2:
            _mark(self._gate, "held")
            deadline = time.monotonic() + HOLD_LIMIT_S
            while not (self._stop.requested or (self._gate / "release").exists()):
                if time.monotonic() > deadline:
                    raise RuntimeError(f"held run: neither a stop nor {self._gate / 'release'} came")
                time.sleep(POLL_S)
        return bool(self._stop.requested)


def _mark(gate: Path, prefix: str) -> None:
    for n in itertools.count():
        try:
            os.close(os.open(gate / f"{prefix}-{os.getpid()}-{n}", os.O_CREAT | os.O_EXCL))
            return
        except FileExistsError:
            continue


def _claim_free(gate: Path, free: int) -> bool:
    """True for the first ``free`` callers under ``gate`` (any process): each takes a ``free-<k>`` file."""
    for k in range(free):
        try:
            os.close(os.open(gate / f"free-{k}", os.O_CREAT | os.O_EXCL))
            return True
        except FileExistsError:
            continue
    return False


def install(gate_dir: str, free: int = 1) -> None:
    """Wrap ``etg_drake.simulate.run`` in this process (again: replace the earlier gate)."""
    from etg_drake import simulate

    real = getattr(simulate.run, "__wrapped__", simulate.run)
    gate = Path(gate_dir)

    def gated_run(scenario: Any, *, stop: Any = None, **kwargs: Any) -> Any:
        if stop is None or _claim_free(gate, free):
            return real(scenario, stop=stop, **kwargs)
        return real(scenario, stop=_HeldStop(stop, gate), **kwargs)

    gated_run.__wrapped__ = real  # type: ignore[attr-defined]
    simulate.run = gated_run


def uninstall() -> None:
    """Put ``etg_drake.simulate.run`` back (nothing to do in a process without the gate)."""
    from etg_drake import simulate

    simulate.run = getattr(simulate.run, "__wrapped__", simulate.run)


def held(gate_dir: Path) -> list[int]:
    """The worker pids of the runs held so far, in no particular order."""
    return [int(p.name.split("-")[1]) for p in gate_dir.glob("held-*")]


def wait_until(condition: Any, what: str, limit_s: float = 600.0) -> None:
    """Wait for ``condition()`` to hold; fail (AssertionError) if it has not in ``limit_s``."""
    deadline = time.monotonic() + limit_s
    while not condition():
        assert time.monotonic() < deadline, f"waited {limit_s:.0f} s for {what}"
        time.sleep(POLL_S)


def preload_env(gate_dir: Path) -> dict[str, str]:
    """The environment that makes the workers of a command started with it load this gate."""
    return {"DASK_DISTRIBUTED__WORKER__PRELOAD": str(Path(__file__).resolve()), GATE_DIR_ENV: str(gate_dir)}


def dask_setup(worker: Any) -> None:
    """Dask's preload hook, in each worker the command starts: the gate of :data:`GATE_DIR_ENV`."""
    install(os.environ[GATE_DIR_ENV])
