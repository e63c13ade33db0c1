"""FastAPI dependencies: the loaded resources (503 until ready) and the settings."""

from __future__ import annotations

import asyncio
import time
from typing import Annotated

import anyio
import anyio.to_thread
from fastapi import Depends, Request

from gesto.cancellation import Cancelled, CancelToken, cancellable
from gesto.service.problems import ProblemError
from gesto.service.resources import Loader, Resources
from gesto.service.settings import Settings


def get_loader(request: Request) -> Loader:
    return request.app.state.loader


def get_resources(loader: Annotated[Loader, Depends(get_loader)]) -> Resources:
    if loader.resources is None:
        reason = f" ({loader.error})" if loader.error else ""
        raise ProblemError(503, f"the model and robots are still loading{reason}",
                           headers={"Retry-After": "2"})
    return loader.resources


def get_settings(request: Request) -> Settings:
    return request.app.state.settings


Ready = Annotated[Resources, Depends(get_resources)]
CurrentSettings = Annotated[Settings, Depends(get_settings)]


class Admission:
    """Admission control for one worker process: at most ``threads`` computations run at once
    and at most ``queue`` more wait for a thread; a request beyond that is answered 503 with
    ``Retry-After`` at once, so a replica never accepts work it would time out on (the
    balancer sends it elsewhere)."""

    def __init__(self, threads: int, queue: int):
        self.threads = threads
        self.capacity = threads + queue
        self.admitted = 0  # running or waiting; touched only on the event loop
        self._limiter = None

    @property
    def limiter(self):
        if self._limiter is None:  # created on the event loop that uses it
            self._limiter = anyio.CapacityLimiter(self.threads)
        return self._limiter


async def compute(request: Request, resources: Resources, function, *args):
    """Run CPU-heavy ``function(*args)`` in a worker thread, admitted (``Admission``), within
    the request timeout, and stoppable.

    The deadline runs from now, queueing included. Past it the request is answered 504 and its
    computation is cancelled (``robots.cancellation``): it raises at its next check, within a
    fraction of a second. A client that goes away cancels its computation the same way.
    """
    admission: Admission = request.app.state.admission
    if admission.admitted >= admission.capacity:
        raise ProblemError(503, f"the server is busy: {admission.admitted} computations "
                                f"running or queued, the most it takes; retry shortly or "
                                f"elsewhere", "urn:gesto:problem:busy",
                           headers={"Retry-After": "1"})
    timeout = resources.settings.request_timeout
    token = CancelToken(deadline=time.monotonic() + timeout)

    def job():
        with cancellable(token):
            token.check()  # cancelled while it queued: do nothing
            return function(*args)

    admission.admitted += 1
    task = asyncio.ensure_future(
        anyio.to_thread.run_sync(job, limiter=admission.limiter))
    task.add_done_callback(_release(admission))
    try:
        while True:
            remaining = token.deadline - time.monotonic()
            done, _ = await asyncio.wait({task}, timeout=max(0.0, min(remaining, POLL)))
            if done:
                return task.result()
            if remaining <= 0:
                break
            if await request.is_disconnected():
                token.cancel()
                raise ProblemError(499, "the client closed the request")
    except Cancelled:
        pass
    except asyncio.CancelledError:
        token.cancel()
        raise
    token.cancel()
    raise ProblemError(504, f"the computation took longer than {timeout:g} s "
                            f"(GESTO_REQUEST_TIMEOUT) and was stopped",
                       "urn:gesto:problem:timeout")


POLL = 0.25  # [s]: how often a waiting request looks for its client having gone


def _release(admission: Admission):
    def done(task: asyncio.Future) -> None:
        admission.admitted -= 1
        if not task.cancelled():
            task.exception()  # retrieved: a cancelled computation's Cancelled is expected
    return done
