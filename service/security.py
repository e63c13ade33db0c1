"""Optional API keys (``GESTO_API_KEYS``): every /v1 route needs one when any is set."""

from __future__ import annotations

import hmac
from typing import Annotated

from fastapi import Depends, Request

from service.dependencies import get_settings
from service.problems import ProblemError
from service.settings import Settings


def presented_key(request: Request) -> str | None:
    """The key of ``Authorization: Bearer <key>`` or ``X-API-Key: <key>``, if any."""
    header = request.headers.get("authorization", "")
    scheme, _, value = header.partition(" ")
    if scheme.lower() == "bearer" and value.strip():
        return value.strip()
    return request.headers.get("x-api-key") or None


def key_matches(presented: str, keys) -> int | None:
    """The 1-based position of the matching key, or None; constant-time comparison against
    every configured key (no early exit)."""
    given = presented.encode()
    found = None
    for position, key in enumerate(keys, start=1):
        if hmac.compare_digest(given, key.get_secret_value().encode()):
            found = position
    return found


def require_api_key(request: Request, settings: Annotated[Settings, Depends(get_settings)]):
    if not settings.api_keys:
        return
    presented = presented_key(request)
    position = None if presented is None else key_matches(presented, settings.api_keys)
    if position is not None:
        request.state.key_id = f"key-{position}"  # the access log's identity, never the key
    if position is None:
        what = "missing" if presented is None else "not valid"
        raise ProblemError(401, f"an API key is {what}: send 'Authorization: Bearer <key>' or "
                                f"'X-API-Key: <key>'", "urn:gesto:problem:unauthorized",
                           headers={"WWW-Authenticate": "Bearer"})
