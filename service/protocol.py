"""uvicorn's HTTP/1.1 protocol with a header timeout: a connection that has not sent a whole
request head within ``GESTO_HEADER_TIMEOUT`` seconds of opening (or of its last response) is
closed. uvicorn closes idle keep-alive connections (``timeout_keep_alive``) but waits forever
for a request that never arrives or arrives half-sent, so a few hundred such connections would
hold a replica's connection slots (``GESTO_MAX_CONNECTIONS``). Behind nginx the balancer cuts
slow clients itself (``deploy/nginx/gesto-server.conf``); this covers a bare ``gesto serve``.
"""

from __future__ import annotations

from uvicorn.protocols.http.h11_impl import H11Protocol

from service.settings import get_settings


class HeaderTimeoutH11Protocol(H11Protocol):
    def connection_made(self, transport) -> None:
        super().connection_made(transport)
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
