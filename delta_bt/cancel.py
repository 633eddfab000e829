"""Cooperative cancellation: one token per piece of work, checked by every layer that loops.

A halted tree leaf sets its skill's :class:`CancelToken`. Setting it runs its callbacks at once, in
the setting thread (the arm's ``stop()``, so a running motion ends at its next state); the planner,
IK and tracker check the token between iterations and raise :class:`delta_bt.errors.CancelledError`.
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from delta_bt.errors import CancelledError


class CancelToken:
    """A once-only cancel signal with callbacks, safe to set from any thread."""

    def __init__(self) -> None:
        self._event = threading.Event()
        self._lock = threading.Lock()
        self._callbacks: list[Callable[[], None]] = []

    def set(self) -> None:
        """Cancel: the callbacks run now (once each, in the calling thread)."""
        with self._lock:
            if self._event.is_set():
                return
            self._event.set()
            callbacks, self._callbacks = self._callbacks, []
        for callback in callbacks:
            callback()

    def is_set(self) -> bool:
        """Whether the work was cancelled."""
        return self._event.is_set()

    def wait(self, timeout: float | None = None) -> bool:
        """Block until cancelled or ``timeout`` (s) passed; whether it was cancelled."""
        return self._event.wait(timeout)

    def on_cancel(self, callback: Callable[[], None]) -> Callable[[], None]:
        """Call ``callback`` when cancelled (now, if already); returns a function that unregisters it."""
        with self._lock:
            if not self._event.is_set():
                self._callbacks.append(callback)
                return lambda: self._forget(callback)
        callback()
        return lambda: None

    def _forget(self, callback: Callable[[], None]) -> None:
        with self._lock:
            if callback in self._callbacks:
                self._callbacks.remove(callback)

    def check(self, what: str = "work") -> None:
        """Raise :class:`CancelledError` (naming ``what``) if cancelled."""
        if self._event.is_set():
            raise CancelledError(f"{what}: cancelled")


def check(token: CancelToken | None, what: str = "work") -> None:
    """:meth:`CancelToken.check` of ``token``; nothing when there is none."""
    if token is not None:
        token.check(what)


class StopRequest(CancelToken):
    """A request to stop a whole run, set by a signal (:func:`on_signals`) or by a caller;
    ``signal`` names what set it (``SIGINT``, ``SIGTERM``, or ``request``) and ``at`` when
    (``time.perf_counter()``, s)."""

    def __init__(self) -> None:
        super().__init__()
        self.signal = ""
        self.at: float | None = None

    def request(self, source: str = "request") -> None:
        """Ask the run to stop (the first request counts; later ones change nothing)."""
        if not self.is_set():
            self.signal, self.at = source, time.perf_counter()
        self.set()

    @property
    def exit_code(self) -> int:
        """The shell's exit status for a process ended by this signal: 128 + its number (130 for
        SIGINT, 143 for SIGTERM); 1 for a request that was not a signal."""
        number = getattr(signal.Signals, self.signal, None) if self.signal.startswith("SIG") else None
        return 128 + int(number) if number is not None else 1


@contextmanager
def on_signals(stop: StopRequest, signals=(signal.SIGINT, signal.SIGTERM)) -> Iterator[StopRequest]:
    """Within the block, ``signals`` set ``stop`` instead of raising or ending the process (the
    run notices at its next tick and halts); the previous handlers come back after it. Only the
    main thread can install handlers: elsewhere the block changes nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return

    def handle(signum, frame) -> None:
        stop.request(signal.Signals(signum).name)

    previous = {s: signal.signal(s, handle) for s in signals}
    try:
        yield stop
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
