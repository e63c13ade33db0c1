"""Errors as RFC 9457 problem details (``application/problem+json``).

Domain errors carry messages that name the cause and the value; here each type gets its HTTP
status. Anything else is a bug: it is logged with its traceback and answered with a plain 500
problem that leaks nothing.
"""

from __future__ import annotations

import json
import logging
import math

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

import robots
from generative import GenerativeError
from planning import PlanningError

PROBLEM_JSON = "application/problem+json"
INVALID_REQUEST = "urn:gesto:problem:invalid-request"
log = logging.getLogger("gesto.service")
MAX_ECHO = 100  # characters of a rejected string value echoed back
MAX_QUOTE = 80  # characters of a rejected value quoted, as JSON, in a problem's detail
# Errors whose input is not the offending value: a missing field's is the object around it,
# a JSON syntax error's is nothing.
UNQUOTED = frozenset({"missing", "json_invalid"})

TITLES = {
    400: "Bad request",
    401: "Unauthorized",
    404: "Not found",
    405: "Method not allowed",
    413: "Request body too large",
    415: "Unsupported media type",
    422: "Unprocessable request",
    499: "Client closed request",
    500: "Internal server error",
    503: "Service not ready",
    504: "Computation timed out",
}


class ProblemError(Exception):
    """Raise to answer with a problem of a given status."""

    def __init__(self, status: int, detail: str, type_: str | None = None,
                 headers: dict[str, str] | None = None, **extra):
        self.status = status
        self.detail = detail
        # A request the server refuses by its own limits is as invalid as one the schema
        # refuses: the same problem type.
        self.type = type_ or (INVALID_REQUEST if status == 422 else "about:blank")
        self.headers = headers
        self.extra = extra
        super().__init__(detail)


def problem_body(status: int, detail: str, type_: str = "about:blank", **extra) -> dict:
    return {"type": type_, "title": TITLES.get(status, "Error"), "status": status,
            "detail": detail, **extra}


def problem_response(status: int, detail: str, type_: str = "about:blank", headers=None,
                     **extra) -> JSONResponse:
    return JSONResponse(problem_body(status, detail, type_, **extra), status_code=status,
                        media_type=PROBLEM_JSON, headers=headers)


def status_of(error: Exception) -> tuple[int, str]:
    """HTTP status and problem type of a domain error."""
    if isinstance(error, robots.UnknownRobot | robots.UnknownPlane):
        return 404, "urn:gesto:problem:unknown-" + ("robot" if isinstance(
            error, robots.UnknownRobot) else "plane")
    name = type(error).__name__
    kebab = "".join(f"-{c.lower()}" if c.isupper() else c for c in name).lstrip("-")
    return 422, f"urn:gesto:problem:{kebab}"


def domain_problem(error: Exception) -> dict:
    status, type_ = status_of(error)
    return problem_body(status, str(error), type_, **problem_extra(error))


def problem_extra(error: Exception) -> dict:
    """Structured fields a caller can act on, beside the sentence: where and why a path is
    unreachable."""
    from planning.errors import UnreachablePath

    if isinstance(error, UnreachablePath) and error.fraction is not None:
        return {"unreachable": {"s": error.s, "fraction": error.fraction,
                                "point": error.point, "reason": error.reason}}
    return {}


def _location(loc) -> str:
    parts = [str(p) for p in loc if p not in ("body", "query", "path")]
    out = ""
    for p in parts:
        out += f"[{p}]" if p.isdigit() else (f".{p}" if out else p)
    return out or ("query" if tuple(loc[:1]) == ("query",) else "body")


def _json_safe(value):
    """A rejected scalar as strict JSON can carry it: NaN and the infinities as the names JSON
    parsers accept for them (as a string), long strings cut; anything else null."""
    if isinstance(value, bool | int):
        return value
    if isinstance(value, float):
        if math.isfinite(value):
            return value
        return "NaN" if math.isnan(value) else ("Infinity" if value > 0 else "-Infinity")
    if isinstance(value, str):
        return value if len(value) <= MAX_ECHO else value[:MAX_ECHO] + "..."
    return None


def quote_json(value, limit: int = MAX_QUOTE) -> str:
    """``value`` as the JSON that carries it (``true``, ``"x"``, ``[1, 2]``; NaN and the
    infinities as Python's JSON names them), cut to ``limit`` characters with an ellipsis so
    that a huge value never makes a huge error."""
    if isinstance(value, str) and len(value) > limit:
        value = value[:limit]  # the cut below would drop the rest anyway
    try:
        text = json.dumps(value, ensure_ascii=False, default=str)
    except (TypeError, ValueError):  # not JSON-able (a circular object): its text, quoted
        text = json.dumps(str(value)[:limit], ensure_ascii=False)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def json_position(text: str | None, position: int) -> str:
    """Where character ``position`` of the JSON ``text`` is, as a person finds it: ``line 3,
    column 5 (character 58)``, lines and columns counted from 1 as ``json`` counts them (the
    character alone when the text is not known)."""
    if text is None or not 0 <= position <= len(text):
        return f"character {position}"
    line = text.count("\n", 0, position) + 1
    column = position - text.rfind("\n", 0, position)
    return f"line {line}, column {column} (character {position})"


def request_text(body) -> str | None:
    """A request body (bytes, or text already decoded) as the text ``json.loads`` read, or
    None when it is neither."""
    if isinstance(body, bytes | bytearray):
        body = bytes(body)
        return body.decode(json.detect_encoding(body), "surrogatepass")
    return body if isinstance(body, str) else None


def _shows_value(error: dict) -> bool:
    """Whether an error's input is the offending value: not for a missing field or a JSON
    syntax error, nor for an object a validator of its own refused (its sentence names the
    cause; the input is the whole object)."""
    kind = error.get("type")
    if kind in UNQUOTED:
        return False
    return not (isinstance(error.get("input"), dict) and kind in ("value_error", "assertion_error"))


def validation_detail(errors, body: str | None = None) -> tuple[str, list[dict]]:
    """One sentence naming each bad field and its value (quoted as JSON), and the list behind
    it. A JSON syntax error names its line, column and character in ``body`` (the request's
    text) and the decoder's reason."""
    items, sentences = [], []
    for error in errors:
        loc = tuple(error.get("loc", ()))
        message = error.get("msg", "invalid")
        if error.get("type") == "json_invalid" and loc[:1] == ("body",) and len(loc) <= 2 \
                and all(isinstance(p, int) for p in loc[1:]):  # FastAPI's: the body's text
            position = loc[1] if len(loc) == 2 else None
            reason = (error.get("ctx") or {}).get("error") or message
            where = "" if position is None else f" at {json_position(body, position)}"
            field, message = "body", f"invalid JSON{where}: {reason}"
        else:
            field = _location(loc)
        value = error.get("input")
        shown = _shows_value(error)
        items.append({"field": field, "message": message,
                      "value": _json_safe(value) if shown else None})
        if len(sentences) < 5:
            got = f" (got {quote_json(value)})" if shown and "input" in error else ""
            sentences.append(f"{field}: {message}{got}")
    more = f"; and {len(items) - 5} more" if len(items) > 5 else ""
    return "; ".join(sentences) + more, items


def install(app: FastAPI) -> None:
    @app.exception_handler(ProblemError)
    async def _problem(_: Request, error: ProblemError):
        return problem_response(error.status, error.detail, error.type, headers=error.headers,
                                **error.extra)

    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, error: RequestValidationError):
        errors = error.errors()
        body = None
        if any(e.get("type") == "json_invalid" for e in errors):
            # FastAPI hands on the text it failed to decode; else the request's own bytes
            # (read once already, and bounded by the body-size middleware).
            body = request_text(error.body)
            if body is None:
                try:
                    body = request_text(await request.body())
                except Exception:  # the body is gone (a stream): the character alone
                    body = None
        detail, items = validation_detail(errors, body)
        return problem_response(422, detail, INVALID_REQUEST, errors=items)

    @app.exception_handler(StarletteHTTPException)
    async def _http(_: Request, error: StarletteHTTPException):
        return problem_response(error.status_code, str(error.detail), headers=error.headers)

    for kind in (robots.RobotError, PlanningError, GenerativeError):
        @app.exception_handler(kind)
        async def _domain(_: Request, error: Exception):
            status, type_ = status_of(error)
            return problem_response(status, str(error), type_, **problem_extra(error))

    @app.exception_handler(Exception)
    async def _bug(request: Request, error: Exception):
        log.exception("unhandled error on %s %s", request.method, request.url.path)
        return problem_response(500, "an internal error occurred; it has been logged")
