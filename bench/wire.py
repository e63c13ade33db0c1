"""A lean HTTP/1.1 client for the benches: h11's protocol state machine (the one uvicorn and
httpcore are built on) over one kept socket, a JSON body per request; no pool, no header
objects, no decoding.

Why: on this 2-core machine the client and the server share the cores. On validated
trajectory requests (``bench/service_bench.py``, three runs on 2026-12-18) httpx took
1.2-2.7 ms of the client's CPU a request on one kept connection and 1.9-4.0 ms when each
request opened its own, against 0.4-0.6 ms for this client: as much as the service's own
HTTP overhead, and under load taken from the server being measured. The benches print this
client beside httpx.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import socket
from urllib.parse import urlsplit

import h11


class WireError(ConnectionError):
    """The connection closed mid-response, or the server broke HTTP/1.1."""


def _address(url: str) -> tuple[str, int]:
    parts = urlsplit(url)
    if parts.scheme != "http" or not parts.hostname:
        raise ValueError(f"an http://host:port URL, got {url!r}")
    return parts.hostname, parts.port or 80


class _Exchange:
    """One connection's h11 state: the bytes of a request, then the response from the bytes
    received; ``reusable`` once a response is complete and neither side closes."""

    def __init__(self, host: str, headers: dict | None):
        self.host, self.headers = host, list((headers or {}).items())
        self.connection = h11.Connection(h11.CLIENT)
        self.status: int | None = None
        self.parts: list[bytes] = []

    def request(self, path: str, body: dict) -> bytes:
        payload = json.dumps(body).encode()
        head = h11.Request(method="POST", target=path, headers=[
            ("Host", self.host), ("Content-Type", "application/json"),
            ("Content-Length", str(len(payload))), *self.headers])
        send = self.connection.send
        self.status, self.parts = None, []
        return send(head) + send(h11.Data(data=payload)) + send(h11.EndOfMessage())

    def take(self, data: bytes) -> tuple[int, bytes] | None:
        """Feed the bytes received (b"" when the server closed): the status and body once
        the response is complete, else None."""
        self.connection.receive_data(data)
        try:
            while True:
                event = self.connection.next_event()
                if event is h11.NEED_DATA:
                    return None
                if isinstance(event, h11.Response):
                    self.status = event.status_code
                elif isinstance(event, h11.Data):
                    self.parts.append(event.data)
                elif isinstance(event, h11.EndOfMessage):
                    return self.status, b"".join(self.parts)
                elif isinstance(event, h11.ConnectionClosed):
                    raise WireError("the server closed the connection mid-response")
        except h11.RemoteProtocolError as error:
            raise WireError(f"the server closed the connection mid-response ({error})") \
                from error

    def reusable(self) -> bool:
        if self.connection.our_state is h11.DONE and self.connection.their_state is h11.DONE:
            self.connection.start_next_cycle()
            return True
        return False


class WireClient:
    """``post(path, body) -> (status, body bytes)`` on one kept connection, reopened when the
    server closes it."""

    def __init__(self, url: str, timeout: float = 60.0, headers: dict | None = None):
        self.host, self.port = _address(url)
        self.timeout, self.headers = timeout, headers
        self._socket: socket.socket | None = None
        self._exchange: _Exchange | None = None

    def post(self, path: str, body: dict) -> tuple[int, bytes]:
        if self._socket is None:
            self._socket = socket.create_connection((self.host, self.port), self.timeout)
            self._socket.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            self._exchange = _Exchange(self.host, self.headers)
        try:
            self._socket.sendall(self._exchange.request(path, body))
            answer = None
            while answer is None:
                answer = self._exchange.take(self._socket.recv(1 << 16))
        except BaseException:
            self.close()
            raise
        if not self._exchange.reusable():
            self.close()
        return answer

    def close(self) -> None:
        if self._socket is not None:
            self._socket.close()
            self._socket = self._exchange = None

    def __enter__(self) -> WireClient:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class AsyncWireClient:
    """``WireClient`` on asyncio streams, for concurrent load."""

    def __init__(self, url: str, headers: dict | None = None):
        self.host, self.port = _address(url)
        self.headers = headers
        self._streams: tuple[asyncio.StreamReader, asyncio.StreamWriter] | None = None
        self._exchange: _Exchange | None = None

    async def post(self, path: str, body: dict) -> tuple[int, bytes]:
        if self._streams is None:
            self._streams = await asyncio.open_connection(self.host, self.port)
            self._streams[1].get_extra_info("socket").setsockopt(
                socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            self._exchange = _Exchange(self.host, self.headers)
        reader, writer = self._streams
        exchange = self._exchange
        writer.write(exchange.request(path, body))
        try:
            answer = None
            while answer is None:
                answer = exchange.take(await reader.read(1 << 16))
        except BaseException:
            await self.close()
            raise
        if not exchange.reusable():
            await self.close()
        return answer

    async def close(self) -> None:
        if self._streams is not None:
            writer = self._streams[1]
            self._streams = self._exchange = None
            writer.close()
            with contextlib.suppress(OSError):
                await writer.wait_closed()

    async def __aenter__(self) -> AsyncWireClient:
        return self

    async def __aexit__(self, *exc) -> None:
        await self.close()
