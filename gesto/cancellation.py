"""Cooperative cancellation of long computations: a deadline and a stop flag that the long
loops (the MuJoCo roll-out, the retiming's solves, the planning stages, a batch) check between
their steps.

The service runs each request's computation in a worker thread, which Python cannot stop from
outside; instead it sets a ``CancelToken`` for the thread (``cancellable``), cancels it when the
request times out or its client goes away, and the computation raises ``Cancelled`` at its next
``check()``, well under a second later. Outside a ``cancellable`` block ``check()`` does
nothing, so the libraries and the CLI pay one context-variable lookup per check.
"""

from __future__ import annotations

import contextvars
import threading
import time
from contextlib import contextmanager


class Cancelled(Exception):
    """The computation was stopped: its deadline passed or its caller gave up."""


class CancelToken:
    """A deadline (``time.monotonic()`` seconds, or None) and a flag any thread may set."""

    def __init__(self, deadline: float | None = None):
        self.deadline = deadline
        self._stop = threading.Event()

    def cancel(self) -> None:
        self._stop.set()

    @property
    def cancelled(self) -> bool:
        return self._stop.is_set() or (self.deadline is not None
                                       and time.monotonic() >= self.deadline)

    def check(self) -> None:
        if self.cancelled:
            raise Cancelled("the computation was cancelled (deadline passed or caller gone)")


_current: contextvars.ContextVar[CancelToken | None] = contextvars.ContextVar(
    "gesto_cancel_token", default=None)


@contextmanager
def cancellable(token: CancelToken):
    """Make ``token`` the one ``check()`` consults in this thread (context)."""
    reset = _current.set(token)
    try:
        yield token
    finally:
        _current.reset(reset)


def check() -> None:
    """Raise ``Cancelled`` if the current computation has been cancelled."""
    token = _current.get()
    if token is not None:
        token.check()
