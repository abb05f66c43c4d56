"""
A one-slot "latest item" mailbox between the executor thread and the inference worker.

The producer never blocks: `put` replaces whatever is waiting and reports it, so when
inference is slower than the input the newest frame wins and memory stays bounded
(one pending item, whatever the input rate). queue.Queue(maxsize=1) cannot do this: it
either blocks the producer or refuses the newest item.
"""
from __future__ import annotations

import threading
from typing import Generic, TypeVar

T = TypeVar("T")


class LatestMailbox(Generic[T]):
    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._item: T | None = None
        self._full = False
        self._closed = False

    def put(self, item: T) -> T | None:
        """Leave `item`; returns the item it replaced (dropped unread), or None."""
        with self._cond:
            replaced = self._item if self._full else None
            self._item, self._full = item, True
            self._cond.notify()
            return replaced

    def take(self, timeout: float | None = None) -> T | None:
        """Return the waiting item (emptying the slot), or None after timeout or once closed."""
        with self._cond:
            if not self._full and not self._closed:
                self._cond.wait(timeout)
            if not self._full:
                return None
            item, self._item, self._full = self._item, None, False
            return item

    def close(self) -> None:
        """Wake the consumer for good (take returns None from now on when empty)."""
        with self._cond:
            self._closed = True
            self._cond.notify_all()

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def pending(self) -> bool:
        """Whether an item waits to be taken."""
        return self._full
