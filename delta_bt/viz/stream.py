"""The coalescing hub between the executive and the viewer's pages.

The executive publishes one message per tick; each page's connection waits for a message newer
than the last it sent and sends only the newest one. Publishing never waits on a page: a slow or
stalled browser skips intermediate messages, and the executive runs as if nobody watched.
"""

from __future__ import annotations

import json
import threading


class LatestMessage:
    """The newest message and its version; readers wait for a newer one.

    ``publish`` takes the lock only to swap a reference; messages are encoded (once per version)
    by the readers, outside the lock. A published message must not be changed afterwards.
    """

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._version = 0
        self._message: dict | None = None
        self._encoded: tuple[int, bytes] | None = None
        self._closed = False

    @property
    def version(self) -> int:
        """How many messages were published."""
        return self._version

    @property
    def closed(self) -> bool:
        """Whether the stream has ended (no message will follow)."""
        return self._closed

    def publish(self, message: dict) -> None:
        """Make ``message`` the newest; wakes the waiting readers."""
        with self._cond:
            self._version += 1
            self._message = message
            self._cond.notify_all()

    def close(self) -> None:
        """End the stream: readers get the last message, then ``None``."""
        with self._cond:
            self._closed = True
            self._cond.notify_all()

    def latest(self) -> tuple[int, dict | None]:
        """(version, message) of the newest message, without waiting."""
        with self._cond:
            return self._version, self._message

    def wait_newer(self, seen: int, timeout: float) -> tuple[int, bytes] | None:
        """The newest message, JSON-encoded, once its version is past ``seen``; ``None`` when
        ``timeout`` (s) passed first or the stream ended with nothing newer."""
        with self._cond:
            self._cond.wait_for(lambda: self._version > seen or self._closed, timeout)
            if self._version <= seen:
                return None
            version, message, encoded = self._version, self._message, self._encoded
        if encoded is not None and encoded[0] == version:
            return encoded
        data = json.dumps(message, separators=(",", ":")).encode("utf-8")
        with self._cond:
            if self._version == version:
                self._encoded = (version, data)
        return version, data
