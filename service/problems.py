"""Errors as RFC 9457 problem details (``application/problem+json``).

Domain errors carry messages that name the cause and the value; here each type gets its HTTP
status. Anything else is a bug: it is logged with its traceback and answered with a plain 500
problem that leaks nothing.
"""

from __future__ import annotations

import json
import logging
import math
import re

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from gesto import robots
from gesto.generative import GenerativeError
from gesto.planning import PlanningError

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


LONE_SURROGATE = re.compile("[\ud800-\udfff]")


def valid_text(value):
    """``value`` with every string in it valid Unicode: a lone surrogate (JSON lets a request
    carry ``"\\ud800"``, which no UTF-8 answer can) is written out as its escape, the six
    characters ``\\ud800``, instead of echoed."""
    if isinstance(value, str):
        return LONE_SURROGATE.sub(lambda m: f"\\u{ord(m[0]):04x}", value)
    if isinstance(value, dict):
        return {valid_text(k): valid_text(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [valid_text(v) for v in value]
    return value


def problem_body(status: int, detail: str, type_: str = "about:blank", **extra) -> dict:
    return valid_text({"type": type_, "title": TITLES.get(status, "Error"), "status": status,
                       "detail": detail, **extra})


def problem_response(status: int, detail: str, type_: str = "about:blank", headers=None,
                     **extra) -> JSONResponse:
    return JSONResponse(problem_body(status, detail, type_, **extra), status_code=status,
                        media_type=PROBLEM_JSON, headers=headers)


def refusal_problem(error) -> dict:
    """The problem of a ``service.pipeline.RequestRefused``: 422, its kind, its figures."""
    return problem_body(422, error.detail, f"urn:gesto:problem:{error.kind}", **error.extra)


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
    from gesto.planning.errors import UnreachablePath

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


def validation_detail(errors, body: str | None = None,
                      limit: int | None = None) -> tuple[str, list[dict], int]:
    """One sentence naming each bad field and its value (quoted as JSON), the list behind it
    (its first ``limit`` entries, ``GESTO_MAX_PROBLEMS`` by default, so that a request of many
    bad values does not get an answer larger than itself), and how many were left out of the
    list. A JSON syntax error names its line, column and character in ``body`` (the request's
    text) and the decoder's reason."""
    if limit is None:
        from gesto.service.settings import get_settings

        limit = get_settings().max_problems
    errors = list(errors)
    omitted = max(len(errors) - limit, 0)
    items, sentences = [], []
    for error in errors[:limit]:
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
    total = len(items) + omitted
    more = f"; and {total - len(sentences)} more" if total > len(sentences) else ""
    return "; ".join(sentences) + more, items, omitted


# Python's json module refuses these with a ValueError or a RecursionError that names no
# position: found again in the text, so the problem can say where.
LONG_INTEGER = re.compile(r"\d{4300,}")


def unparsable_json(text: str) -> str:
    """Why ``text`` (a body Python's json could not read) is refused, and where."""
    try:
        json.loads(text)
    except json.JSONDecodeError as error:
        return f"invalid JSON at {json_position(text, error.pos)}: {error.msg}"
    except ValueError as error:
        found = LONG_INTEGER.search(text)
        if found is not None:
            return (f"invalid JSON at {json_position(text, found.start())}: an integer of "
                    f"{len(found[0])} digits (at most 4299)")
        return f"invalid JSON: {str(error)[:MAX_QUOTE]}"
    except RecursionError:
        depth, position = _deepest(text)
        return (f"invalid JSON at {json_position(text, position)}: nested {depth} levels "
                f"deep, more than the parser follows")
    return "invalid JSON"


def _deepest(text: str, limit: int = 500) -> tuple[int, int]:
    """The nesting depth of ``text``'s arrays and objects (strings skipped) when it first
    passes ``limit``, or its deepest, and the character where."""
    depth, deepest, where, inside, escaped = 0, 0, 0, False, False
    for i, c in enumerate(text):
        if inside:
            escaped, inside = (not escaped and c == "\\"), inside and (escaped or c != '"')
            continue
        if c == '"':
            inside = True
        elif c in "[{":
            depth += 1
            if depth > deepest:
                deepest, where = depth, i
                if depth > limit:
                    break
        elif c in "]}":
            depth -= 1
    return deepest, where


def install(app: FastAPI) -> None:
    @app.exception_handler(ProblemError)
    async def _problem(_: Request, error: ProblemError):
        return problem_response(error.status, error.detail, error.type, headers=error.headers,
                                **error.extra)

    from gesto.service.pipeline import RequestRefused

    @app.exception_handler(RequestRefused)
    async def _refused(_: Request, error: RequestRefused):
        body = refusal_problem(error)
        return JSONResponse(body, status_code=422, media_type=PROBLEM_JSON)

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
        detail, items, omitted = validation_detail(errors, body)
        extra = {"errors_omitted": omitted} if omitted else {}
        return problem_response(422, detail, INVALID_REQUEST, errors=items, **extra)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, error: StarletteHTTPException):
        detail = str(error.detail)
        if error.status_code == 400 and detail == "There was an error parsing the body":
            # FastAPI's words for a body Python's json refuses without a JSONDecodeError.
            try:
                text = request_text(await request.body())
            except Exception:  # the body is gone: FastAPI's words, then
                text = None
            if text is not None:
                detail = "body: " + unparsable_json(text)
        return problem_response(error.status_code, detail, headers=error.headers)

    for kind in (robots.RobotError, PlanningError, GenerativeError):
        @app.exception_handler(kind)
        async def _domain(_: Request, error: Exception):
            status, type_ = status_of(error)
            return problem_response(status, str(error), type_, **problem_extra(error))

    @app.exception_handler(Exception)
    async def _bug(request: Request, error: Exception):
        log.exception("unhandled error on %s %s", request.method, request.url.path)
        return problem_response(500, "an internal error occurred; it has been logged")
