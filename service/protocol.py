"""uvicorn's HTTP/1.1 protocol with a header timeout: a connection that has not sent a whole
request head within ``GESTO_HEADER_TIMEOUT`` seconds of opening (or of its last response) is
closed. uvicorn closes idle keep-alive connections (``timeout_keep_alive``) but waits forever
for a request that never arrives or arrives half-sent, so a few hundred such connections would
hold a replica's connection slots (``GESTO_MAX_CONNECTIONS``). Behind nginx the balancer cuts
slow clients itself (``deploy/nginx/gesto-server.conf``); this covers a bare ``gesto serve``.

Each response also leaves in one write, head and body together (``OneWritePerResponse``).
uvicorn writes the head when the app starts the response and the body when it sends it;
a replica killed between the two hands nginx a started response, which nginx cannot retry
on another replica, and the client's connection is cut.
"""

from __future__ import annotations

from uvicorn.protocols.http.h11_impl import H11Protocol

from service.settings import get_settings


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


class HeaderTimeoutH11Protocol(H11Protocol):
    def connection_made(self, transport) -> None:
        super().connection_made(OneWritePerResponse(transport))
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
