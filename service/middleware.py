"""ASGI middleware: what a request must pass before any parsing, in this order.

1. **Authentication** (``GESTO_API_KEYS``): a /v1 request without a valid key is answered 401
   before its body is read, so a client learns it is not allowed before it learns its body
   is wrong. The key's identity (its position in the list) goes to the access log.
2. **Size**: a body over ``GESTO_MAX_BODY_BYTES``, declared or streamed (chunked), is 413.
3. **Time**: a body not received whole within ``GESTO_BODY_TIMEOUT`` seconds of its head is
   answered 408 and its connection closed, so a client trickling a body cannot hold a
   connection (and a computation slot's worth of memory) for long.
4. **Type and encoding**: a POST body must be JSON (``application/json`` or ``+json``): 415
   otherwise, naming the type sent; and UTF-8: 400 otherwise, naming the byte.

The body is read whole here (it is bounded) and handed on as one message.
"""

from __future__ import annotations

import asyncio
import time

from gesto.service.problems import problem_response
from gesto.service.security import key_matches

JSON_TYPES = ("application/json",)
CREDENTIALS = ("authorization", "x-api-key")


class RequestGate:
    def __init__(self, app, max_bytes: int, api_keys=(), body_timeout: float = 10.0):
        self.app = app
        self.max_bytes = max_bytes
        self.api_keys = list(api_keys)
        self.body_timeout = body_timeout

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        raw = [(k.decode("latin-1").lower(), v.decode("latin-1"))
               for k, v in scope.get("headers") or []]
        headers = dict(raw)
        if self.api_keys and scope["path"].startswith("/v1"):
            repeated = [name for name in CREDENTIALS if sum(k == name for k, _ in raw) > 1]
            if repeated:
                return await problem_response(
                    401, f"send one {repeated[0]} header, not "
                    f"{sum(k == repeated[0] for k, _ in raw)}: which key is meant is not "
                    f"guessed", "urn:gesto:problem:unauthorized",
                    headers={"WWW-Authenticate": "Bearer"})(scope, receive, send)
            position = _key_position(headers, self.api_keys)
            if position is None:
                what = "missing" if _presented(headers) is None else "not valid"
                return await problem_response(
                    401, f"an API key is {what}: send 'Authorization: Bearer <key>' or "
                    f"'X-API-Key: <key>'", "urn:gesto:problem:unauthorized",
                    headers={"WWW-Authenticate": "Bearer"})(scope, receive, send)
            scope.setdefault("state", {})["key_id"] = f"key-{position}"
        if scope["method"] not in ("POST", "PUT", "PATCH"):
            return await self.app(scope, receive, send)
        declared = headers.get("content-length")
        if declared is not None and declared.isdigit() and int(declared) > self.max_bytes:
            return await _too_large(self.max_bytes)(scope, receive, send)
        media = headers.get("content-type", "").split(";")[0].strip().lower()
        if scope["path"].startswith("/v1") and not (media in JSON_TYPES
                                                    or media.endswith("+json")):
            shown = media[:100] or "none"
            return await problem_response(
                415, f"the request body must be JSON (Content-Type: application/json), got "
                f"Content-Type {shown}", "urn:gesto:problem:unsupported-media-type",
            )(scope, receive, send)
        body = bytearray()
        deadline = time.monotonic() + self.body_timeout
        while True:
            try:
                message = await asyncio.wait_for(receive(), deadline - time.monotonic())
            except TimeoutError:
                return await problem_response(
                    408, f"the request body did not arrive within {self.body_timeout:g} s "
                    f"(GESTO_BODY_TIMEOUT): {len(body)} bytes came", "urn:gesto:problem:"
                    "body-timeout", headers={"Connection": "close"})(scope, receive, send)
            if message["type"] == "http.disconnect":
                return
            body += message.get("body", b"")
            if len(body) > self.max_bytes:
                return await _too_large(self.max_bytes)(scope, receive, send)
            if not message.get("more_body", False):
                break
        try:
            bytes(body).decode("utf-8")
        except UnicodeDecodeError as error:
            return await problem_response(
                400, f"the request body is not UTF-8 (byte {error.start}): JSON text must be",
                "urn:gesto:problem:bad-encoding")(scope, receive, send)
        delivered = False

        async def replay():
            nonlocal delivered
            if not delivered:
                delivered = True
                return {"type": "http.request", "body": bytes(body), "more_body": False}
            return await receive()

        return await self.app(scope, replay, send)


def _presented(headers: dict) -> list[str] | None:
    """Every credential the request presents (an Authorization header that is not a bearer
    key is presented, and invalid), or None when it presents none."""
    found = []
    if "authorization" in headers:
        scheme, _, value = headers["authorization"].partition(" ")
        found.append(value.strip() if scheme.lower() == "bearer" else "")
    if "x-api-key" in headers:
        found.append(headers["x-api-key"])
    return found or None


def _key_position(headers: dict, keys) -> int | None:
    """The position of the presented key when every credential presented is valid (a
    valid key beside an invalid one is refused); None otherwise."""
    presented = _presented(headers)
    if presented is None:
        return None
    positions = [key_matches(value, keys) if value else None for value in presented]
    return None if None in positions else positions[0]


def _too_large(max_bytes: int):
    return problem_response(413, f"the request body exceeds {max_bytes} bytes "
                            f"(GESTO_MAX_BODY_BYTES)", "urn:gesto:problem:body-too-large")
