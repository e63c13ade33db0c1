"""Optional API keys (``GESTO_API_KEYS``): every /v1 route needs one when any is set.

The check itself runs before the body is parsed (``middleware.RequestGate``); the dependencies
here only declare the two ways of sending a key, so the OpenAPI spec has its security schemes
(``/docs`` can send a key, generated clients know of it).
"""

from __future__ import annotations

import hmac

from fastapi.security import APIKeyHeader, HTTPBearer

bearer = HTTPBearer(auto_error=False, description="Authorization: Bearer <key>; required when "
                    "the server has GESTO_API_KEYS")
api_key_header = APIKeyHeader(name="X-API-Key", auto_error=False,
                              description="the key in X-API-Key; the same keys as bearer")


def key_matches(presented: str, keys) -> int | None:
    """The 1-based position of the matching key, or None; constant-time comparison against
    every configured key (no early exit)."""
    given = presented.encode()
    found = None
    for position, key in enumerate(keys, start=1):
        if hmac.compare_digest(given, key.get_secret_value().encode()):
            found = position
    return found
