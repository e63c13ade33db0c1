"""A bare HTTP/1.1 client for the benches: one keep-alive connection, a JSON body per request,
the response read by its Content-Length; nothing else (no pool, no header objects, no
decoding).

Why: on this 2-core machine the client and the server share the cores. On validated
trajectory requests (``bench/service_bench.py``, 2026-12-18) httpx took 1.8-2.7 ms of the
client's CPU a request on one kept connection and 2.3-4.0 ms when each request opened its
own, against 0.4-0.6 ms for this client: as much as the service's own HTTP overhead, and
under load taken from the server being measured. The benches print this client beside
httpx.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import socket
from urllib.parse import urlsplit


class WireError(ConnectionError):
    """The connection closed or answered something that is not an HTTP/1.1 response."""


def _address(url: str) -> tuple[str, int]:
    parts = urlsplit(url)
    if parts.scheme != "http" or not parts.hostname:
        raise ValueError(f"an http://host:port URL, got {url!r}")
    return parts.hostname, parts.port or 80


def _request(host: str, path: str, body: dict, headers: dict | None) -> bytes:
    payload = json.dumps(body).encode()
    lines = [f"POST {path} HTTP/1.1", f"Host: {host}", "Content-Type: application/json",
             f"Content-Length: {len(payload)}",
             *(f"{k}: {v}" for k, v in (headers or {}).items())]
    return ("\r\n".join(lines) + "\r\n\r\n").encode() + payload


def _head(raw: bytes) -> tuple[int, int, bool]:
    """Status, Content-Length and whether the server closes the connection after it."""
    status_line, *fields = raw.decode("latin-1").split("\r\n")
    version, _, rest = status_line.partition(" ")
    if not version.startswith("HTTP/1."):
        raise WireError(f"not an HTTP/1.x response: {status_line!r}")
    status = int(rest.split(" ", 1)[0])
    length, close = None, False
    for field in fields:
        name, _, value = field.partition(":")
        name = name.strip().lower()
        if name == "content-length":
            length = int(value)
        elif name == "connection" and value.strip().lower() == "close":
            close = True
        elif name == "transfer-encoding":
            raise WireError("a chunked response: this client reads Content-Length only")
    if length is None:
        raise WireError("a response without Content-Length")
    return status, length, close


class WireClient:
    """``post(path, body) -> (status, body bytes)`` on one kept connection, reopened when the
    server closes it."""

    def __init__(self, url: str, timeout: float = 60.0, headers: dict | None = None):
        self.host, self.port = _address(url)
        self.timeout, self.headers = timeout, headers
        self._socket: socket.socket | None = None
        self._buffer = b""

    def post(self, path: str, body: dict) -> tuple[int, bytes]:
        if self._socket is None:
            self._socket = socket.create_connection((self.host, self.port), self.timeout)
            self._socket.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            self._buffer = b""
        self._socket.sendall(_request(self.host, path, body, self.headers))
        while b"\r\n\r\n" not in self._buffer:
            self._receive()
        head, self._buffer = self._buffer.split(b"\r\n\r\n", 1)
        status, length, close = _head(head)
        while len(self._buffer) < length:
            self._receive()
        content, self._buffer = self._buffer[:length], self._buffer[length:]
        if close:
            self.close()
        return status, content

    def _receive(self) -> None:
        chunk = self._socket.recv(1 << 16)
        if not chunk:
            self.close()
            raise WireError("the server closed the connection mid-response")
        self._buffer += chunk

    def close(self) -> None:
        if self._socket is not None:
            self._socket.close()
            self._socket = None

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

    async def post(self, path: str, body: dict) -> tuple[int, bytes]:
        if self._streams is None:
            self._streams = await asyncio.open_connection(self.host, self.port)
            self._streams[1].get_extra_info("socket").setsockopt(
                socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        reader, writer = self._streams
        writer.write(_request(self.host, path, body, self.headers))
        try:
            head = await reader.readuntil(b"\r\n\r\n")
            status, length, close = _head(head[:-4])
            content = await reader.readexactly(length)
        except (asyncio.IncompleteReadError, asyncio.LimitOverrunError) as error:
            await self.close()
            raise WireError("the server closed the connection mid-response") from error
        if close:
            await self.close()
        return status, content

    async def close(self) -> None:
        if self._streams is not None:
            writer = self._streams[1]
            self._streams = None
            writer.close()
            with contextlib.suppress(OSError):
                await writer.wait_closed()

    async def __aenter__(self) -> AsyncWireClient:
        return self

    async def __aexit__(self, *exc) -> None:
        await self.close()
