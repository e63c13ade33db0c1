"""The robots: the shipped specs, and the user's own from ``GESTO_ROBOTS_DIR``, each robot
built once per process.

Names are matched ignoring case (``Baxter`` is ``baxter``); an unknown one raises
``UnknownRobot`` suggesting the closest names. ``robot_name`` checks a name without building
anything, so a command line can refuse a typo before it loads a model.

A user folder adds robots beside the shipped ones; it never replaces one (a user spec named
like a shipped robot is a problem, reported), and a spec that does not load is left out and
reported by ``spec_problems``, so one bad file never stops the others.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from gesto.robots.errors import InvalidSpec, UnknownRobot
from gesto.robots.robot import Robot
from gesto.robots.spec import SPEC_DIR, load_spec, spec_files

ROBOTS_DIR_ENV = "GESTO_ROBOTS_DIR"

_cache: dict[Path, Robot] = {}  # by resolved spec file
_named: dict[tuple[Path | None, str], Robot] = {}  # by (user folder, name): the fast path
_lock = threading.Lock()


@dataclass(frozen=True)
class SpecProblem:
    """Why a user spec file was left out: its file, the field and the problem."""

    file: Path
    field: str
    problem: str

    def __str__(self) -> str:
        return f"{self.file}: {self.field}: {self.problem}"


def robots_dir() -> Path | None:
    """The user's spec folder, from ``GESTO_ROBOTS_DIR`` (None when unset or empty)."""
    value = os.environ.get(ROBOTS_DIR_ENV, "").strip()
    return Path(value).expanduser() if value else None


def _scan() -> tuple[dict[str, Path], list[SpecProblem]]:
    files = spec_files()
    problems: list[SpecProblem] = []
    folder = robots_dir()
    if folder is None:
        return files, problems
    if not folder.is_dir():
        return files, [SpecProblem(folder, ROBOTS_DIR_ENV, "no such folder")]
    for name, path in spec_files(folder).items():
        if name in files:
            problems.append(SpecProblem(path, "name", f"{name!r} is a shipped robot; a user "
                                        "spec cannot replace it (rename the file and name)"))
            continue
        try:
            load_spec(path, folder)
        except InvalidSpec as error:
            problems.append(SpecProblem(Path(error.file), error.field, error.problem))
            continue
        files[name] = path
    return files, problems


def list_robots() -> list[str]:
    """Names of the shipped robots and of the user's specs that load, sorted."""
    return sorted(_scan()[0])


def spec_problems() -> list[SpecProblem]:
    """The user spec files left out of ``list_robots``, with the reason for each."""
    return _scan()[1]


def lookup_name(name: object, known: Iterable[str]) -> str | None:
    """The name of ``known`` that ``name`` is, ignoring case (``Baxter``: ``baxter``), or None.

    An exact match wins; a name that matches several only by case (``Arm`` among ``arm`` and
    ``ARM``) matches none.
    """
    if not isinstance(name, str):
        return None
    known = list(known)
    if name in known:
        return name
    folded = [k for k in known if k.casefold() == name.casefold()]
    return folded[0] if len(folded) == 1 else None


def robot_name(name: object) -> str:
    """The robot's own name for ``name`` (see ``lookup_name``), from the spec files alone:
    nothing is built. Raises ``UnknownRobot`` suggesting the closest names."""
    files = _scan()[0]
    found = lookup_name(name, files)
    if found is None:
        raise UnknownRobot(name, sorted(files))
    return found


def get_robot(name: str) -> Robot:
    """The robot called ``name`` (in any case), with its Pinocchio and MuJoCo models built on
    first use.

    Raises ``UnknownRobot`` suggesting the closest names and listing the known ones,
    ``InvalidSpec`` for a user spec whose URDF does not match it.
    """
    folder = robots_dir()
    robot = _named.get((folder, name)) if isinstance(name, str) else None
    if robot is not None:
        return robot
    files = _scan()[0]
    found = lookup_name(name, files)
    if found is None:
        raise UnknownRobot(name, sorted(files))
    name = found
    shipped = files[name].parent.resolve() == SPEC_DIR.resolve()
    path = files[name].resolve()
    with _lock:
        if path not in _cache:
            # A user's spec is read confined to its folder (robots.spec.read_confined).
            robot = Robot(load_spec(files[name], None if shipped else folder))
            robot.mujoco_model()
            _cache[path] = robot
        _named[(folder, name)] = _cache[path]
    return _cache[path]
