"""Errors of the robots package. Each message names the cause and the offending value."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def close_names(name: object, known: Iterable[str], n: int = 3) -> list[str]:
    """The names of ``known`` closest to ``name`` (ignoring case), best first: at most ``n``,
    none when nothing is close (``difflib.get_close_matches``) or ``name`` is not a string."""
    if not isinstance(name, str):
        return []
    folded: dict[str, str] = {}
    for k in known:
        folded.setdefault(k.casefold(), k)
    wanted = name.casefold()
    matches = difflib.get_close_matches(wanted, list(folded), n=n)
    order = list(folded)  # equally close names in the order they were given, not reversed

    def closeness(match: str) -> tuple[float, int]:
        return -difflib.SequenceMatcher(None, wanted, match).ratio(), order.index(match)

    return [folded[m] for m in sorted(matches, key=closeness)]


def did_you_mean(name: object, known: Iterable[str]) -> str:
    """`` (did you mean 'baxter'?)`` for the names of ``known`` close to ``name``, or ``""``."""
    close = [repr(c) for c in close_names(name, known)]
    if not close:
        return ""
    listed = close[0] if len(close) == 1 else f"{', '.join(close[:-1])} or {close[-1]}"
    return f" (did you mean {listed}?)"


class RobotError(ValueError):
    """Base of every error the robots package raises on bad input."""


class UnknownRobot(RobotError, LookupError):
    """No spec of that name; the message suggests the closest names (``suggestions``) and
    lists the known robots."""

    def __init__(self, name: object, known: Iterable[str]):
        self.name = name
        self.known = list(known)
        self.suggestions = close_names(name, self.known)
        super().__init__(f"unknown robot {name!r}{did_you_mean(name, self.known)}; known "
                         f"robots: {', '.join(self.known)}")


class UnknownPlane(RobotError, LookupError):
    """The robot defines no plane of that name; the message suggests the closest names
    (``suggestions``) and lists the known planes."""

    def __init__(self, robot: str, plane: object, known: Iterable[str]):
        self.robot = robot
        self.plane = plane
        self.known = list(known)
        self.suggestions = close_names(plane, self.known)
        super().__init__(
            f"unknown plane {plane!r} for robot {robot!r}{did_you_mean(plane, self.known)}; "
            f"known planes: {', '.join(self.known)}"
        )


class InvalidSpec(RobotError):
    """A robot spec file is malformed; the message names the file and the field."""

    def __init__(self, file: object, field: str, problem: str):
        self.file = str(file)
        self.field = field
        self.problem = problem
        super().__init__(f"{self.file}: {field}: {problem}")


class InvalidConfiguration(RobotError):
    """A joint configuration has the wrong length, is not finite or lies outside the limits."""
