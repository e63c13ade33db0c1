"""uvicorn's HTTP/1.1 protocol with the connection limits of ``gesto serve``.

**Caps.** At ``GESTO_MAX_CONNECTIONS`` open connections (uvicorn's ``limit_concurrency``) a
request is answered 503 as every other refusal is, ``application/problem+json`` with
``Retry-After`` (uvicorn's own answer there is plain text without it). One client address may
hold at most ``GESTO_MAX_CLIENT_CONNECTIONS`` of them: the requests on any more are answered
503 and the connection closed, so one client's idle or slow connections cannot take every
slot. Behind a balancer every connection comes from its address: set the cap there instead
(``deploy/nginx/gesto-server.conf``, ``limit_conn``) and 0 here.

**Header timeout.** A connection that has not sent a whole request head within
``GESTO_HEADER_TIMEOUT`` seconds of opening (or of its last response) is closed. uvicorn
closes idle keep-alive connections (``timeout_keep_alive``) but waits forever for a request
that never arrives or arrives half-sent, so a few hundred such connections would hold a
replica's connection slots (``GESTO_MAX_CONNECTIONS``). (The body's own time limit,
``GESTO_BODY_TIMEOUT``, is the request gate's: ``service.middleware``.) Behind nginx the
balancer cuts slow clients itself (``deploy/nginx/gesto-server.conf``); this covers a bare
``gesto serve``.

Each response also leaves in one write, head and body together (``OneWritePerResponse``).
uvicorn writes the head when the app starts the response and the body when it sends it;
a replica killed between the two hands nginx a started response, which nginx cannot retry
on another replica, and the client's connection is cut.
"""

from __future__ import annotations

import json

from uvicorn.protocols.http import h11_impl
from uvicorn.protocols.http.h11_impl import H11Protocol

from gesto.service.problems import PROBLEM_JSON, problem_body
from gesto.service.settings import get_settings


def _refusal(detail: str, type_: str):
    """An ASGI app answering every request 503 with ``detail``, Retry-After 1, and closing."""
    body = json.dumps(problem_body(503, detail, type_)).encode()
    headers = [(b"content-type", PROBLEM_JSON.encode()), (b"content-length",
               str(len(body)).encode()), (b"retry-after", b"1"), (b"connection", b"close")]

    async def app(scope, receive, send):
        await send({"type": "http.response.start", "status": 503, "headers": headers})
        await send({"type": "http.response.body", "body": body, "more_body": False})

    return app


# uvicorn answers a request past its connection limit with this module-level app.
h11_impl.service_unavailable = _refusal(
    "the server holds as many connections as it takes (GESTO_MAX_CONNECTIONS); retry "
    "shortly", "urn:gesto:problem:too-many-connections")
CLIENT_CAP = _refusal(
    "this address holds as many connections to the server as one client may "
    "(GESTO_MAX_CLIENT_CONNECTIONS); reuse one, or close some", "urn:gesto:problem:"
    "too-many-connections")


class OneWritePerResponse:
    """A connection's transport that holds each response's head (what h11 writes when the
    response starts: a status line of a final response) and writes it with the next bytes,
    the body's first, in one call. Everything else is the transport's own. A head held when
    the connection closes is dropped: the client then sees a closed connection, which nginx
    retries, rather than a response cut after its head, which it cannot."""

    def __init__(self, transport) -> None:
        self._transport = transport
        self._head: bytes | None = None

    def write(self, data: bytes) -> None:
        if self._head is not None:
            data, self._head = self._head + data, None
        elif data.startswith(b"HTTP/1.1 ") and not data.startswith(b"HTTP/1.1 1"):
            self._head = bytes(data)  # 1xx (100 Continue) goes out at once: the client waits
            return
        self._transport.write(data)

    def __getattr__(self, name):
        return getattr(self._transport, name)


class GestoH11Protocol(H11Protocol):
    def connection_made(self, transport) -> None:
        super().connection_made(OneWritePerResponse(transport))
        cap = get_settings().max_client_connections
        if cap and self.client is not None:
            host = self.client[0]
            held = sum(1 for c in self.connections if getattr(c, "client", None)
                       and c.client[0] == host)
            if held > cap:
                self.app = CLIENT_CAP  # this connection's requests only
        self._arm()

    def on_response_complete(self) -> None:
        super().on_response_complete()
        if not self.transport.is_closing():
            self._arm()

    def _arm(self) -> None:
        # The request the connection is on now; a new one replaces self.cycle.
        self.loop.call_later(get_settings().header_timeout, self._expire, self.cycle)

    def _expire(self, cycle) -> None:
        waiting = self.cycle is cycle and (cycle is None or cycle.response_complete)
        if waiting and not self.transport.is_closing():
            self.transport.close()
