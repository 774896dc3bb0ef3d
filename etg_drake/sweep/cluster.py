"""A sweep's Dask cluster: the ``sweep`` extra, a loopback LocalCluster, the workers' warm-up, the dashboard.

A sweep runs on a LocalCluster of single-threaded worker processes on 127.0.0.1
(:func:`local_cluster`), or on a running cluster by its scheduler's address; on
either, every worker loads the compiled numba kernels once, when it starts
(:class:`~etg_drake.sweep.worker.WarmUpPlugin`, registered by :func:`ensure_warm_up`).
"""

from __future__ import annotations

import logging
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from etg_drake.sweep.worker import WarmUpPlugin

_log = logging.getLogger(__name__)

EXTRA_HINT = "etg-drake sweep needs the 'sweep' extra (dask[distributed]): pip install 'etg-drake[sweep]'"

ALLOWED_FAILURES = 1
"""Times a task may be on a worker that dies and still be retried (the scheduler's allowed-failures)."""


class MissingExtraError(RuntimeError):
    """dask[distributed] is not installed."""


def require_distributed() -> None:
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise MissingExtraError(EXTRA_HINT) from None


def ensure_warm_up(client: Any) -> None:
    """Register :class:`WarmUpPlugin` unless the scheduler already has it (registering again re-runs it)."""
    try:
        names = client.run_on_scheduler(lambda dask_scheduler: list(dask_scheduler.worker_plugins))
    except Exception:
        _log.warning(
            "sweep: could not list the scheduler's worker plugins; registering the warm-up", exc_info=True
        )
        names = []
    if WarmUpPlugin.name not in names:
        client.register_plugin(WarmUpPlugin(), name=WarmUpPlugin.name)


@contextmanager
def _sigint_ignored() -> Iterator[None]:
    """Worker processes started here inherit SIG_IGN for SIGINT: Ctrl-C reaches only this process."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def local_cluster(workers: int) -> Any:
    """A LocalCluster of ``workers`` single-threaded worker processes, on 127.0.0.1 only.

    The scheduler's HTTP server (its dashboard when bokeh is installed, else only /health and
    metrics) listens on a free loopback port, so that two sweeps on one machine do not collide.
    """
    require_distributed()
    import dask
    from distributed import LocalCluster

    with (
        dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}),
        _sigint_ignored(),
    ):
        return LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0",
            silence_logs=logging.ERROR,
        )


def dashboard_link(client: Any, local: bool) -> str:
    """The cluster's dashboard URL, or "" when it has none (a local one needs bokeh, not a dependency)."""
    if local:
        try:
            import bokeh  # noqa: F401
        except ImportError:
            return ""
    try:
        services = client.scheduler_info().get("services", {})
    except Exception:
        _log.warning("sweep: could not ask the scheduler for its dashboard; none is shown", exc_info=True)
        return ""
    return str(client.dashboard_link) if "dashboard" in services else ""


__all__ = [
    "ALLOWED_FAILURES",
    "EXTRA_HINT",
    "MissingExtraError",
    "dashboard_link",
    "ensure_warm_up",
    "local_cluster",
    "require_distributed",
]
