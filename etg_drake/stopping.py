"""Stopping and watching a run: the stop flag SIGINT/SIGTERM set, and the progress line on stderr."""

from __future__ import annotations

import signal
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType


class StopRequest:
    """A flag set by SIGINT/SIGTERM (or by the caller) and read between simulation chunks."""

    def __init__(self) -> None:
        self.requested = False
        self.signal_name = ""

    def __call__(self, signum: int, frame: FrameType | None) -> None:
        self.requested = True
        self.signal_name = signal.Signals(signum).name


@contextmanager
def stop_on_signals(stop: StopRequest) -> Iterator[StopRequest]:
    """Route SIGINT and SIGTERM to ``stop`` while the block runs (main thread only)."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield stop
        return
    old = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def terminal_progress(label: str) -> Callable[[float, float], None]:
    """A one-line progress bar on stderr."""
    start = time.perf_counter()
    tty = sys.stderr.isatty()
    last = [-1]

    def show(t: float, total: float) -> None:
        frac = t / total
        tenth = int(frac * 10)
        if not tty and tenth == last[0]:
            return
        last[0] = tenth
        bar = "#" * int(frac * 30)
        msg = f"{label} [{bar:<30}] {t:5.2f}/{total:.2f} s sim, {time.perf_counter() - start:5.1f} s wall"
        print(("\r" + msg) if tty else msg, end="" if tty else "\n", file=sys.stderr, flush=True)
        if tty and t >= total - 1e-9:
            print(file=sys.stderr)

    return show
