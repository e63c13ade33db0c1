"""Which exceptions are the user's to read: the domain errors of the three packages below."""

from __future__ import annotations

import sys

# Each package's error base, by the module that defines it.
_DOMAIN_ERRORS = (("gesto.robots.errors", "RobotError"), ("gesto.planning.errors", "PlanningError"),
                  ("gesto.generative.errors", "GenerativeError"))


def domain_error_types() -> tuple[type[Exception], ...]:
    from gesto.generative.errors import GenerativeError
    from gesto.planning.errors import PlanningError
    from gesto.robots.errors import RobotError

    return (RobotError, PlanningError, GenerativeError)


def _loaded_domain_error_types() -> tuple[type[Exception], ...]:
    """The domain error bases whose modules are imported: an error of a package whose errors
    were never imported cannot have been raised, and importing a package (``generative``
    pulls in torch, seconds) to say so would make a quick refusal slow."""
    return tuple(getattr(sys.modules[module], name) for module, name in _DOMAIN_ERRORS
                 if module in sys.modules)


def check_writable(path, what: str) -> None:
    """``InvalidArgument`` when no file ``what`` ("the bag", "the figure") can be written at
    ``path``: a folder, or no folder to hold it. Checked before planning, so a bad output path
    costs nothing."""
    from pathlib import Path

    from gesto.planning.errors import InvalidArgument

    path = Path(path)
    if path.is_dir():
        raise InvalidArgument(f"cannot write {what} to {path}: it is a directory")
    if not path.parent.is_dir():
        raise InvalidArgument(f"cannot write {what} to {path}: no folder {path.parent}")


def user_facing(error: Exception) -> str | None:
    """The message to show for ``error``, or None when it is a bug (let it raise)."""
    if isinstance(error, _loaded_domain_error_types()):
        return str(error)
    return None
