"""The lock: what is installed is what ``requirements.lock`` names, the lock keeps inside
pyproject's ranges, the service's part of it (``requirements-serve.lock``, the Docker image's)
is the same versions and files, and every install path uses it."""

from __future__ import annotations

import re
import tomllib
from importlib import metadata
from pathlib import Path

import pytest
from packaging.markers import default_environment
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

from tests.lockfile import LOCK, SERVE_LOCK, hashes, locked, pins

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
# Libraries whose internals gesto's code reaches into, with where: each needs an upper bound.
INTERNALS = {
    "toppra": ("planning/retiming/time_optimal.py", "toppra.solverwrapper.cy_seidel_solverwrapper"),
    "scikit-learn": ("generative/style_judge.py", "_predictors"),
    "uvicorn": ("service/protocol.py", "uvicorn.protocols.http.h11_impl"),
}


def requirements(extra: str | None = None) -> list[Requirement]:
    project = PYPROJECT["project"]
    listed = project["optional-dependencies"][extra] if extra else project["dependencies"]
    return [Requirement(text) for text in listed]


def test_the_installed_libraries_are_the_locked_ones():
    wrong = []
    for name, version in locked().items():
        try:
            installed = metadata.version(name)
        except metadata.PackageNotFoundError:
            installed = "not installed"
        if installed != version:
            wrong.append(f"{name}: {installed}, locked {version}")
    assert not wrong, ("the environment is not the lock (`make install` installs it): "
                       + "; ".join(wrong))


@pytest.mark.parametrize("extra", [None, "dev"])
def test_every_direct_dependency_is_locked_inside_its_range(extra):
    lock = locked()
    for requirement in requirements(extra):
        name = canonicalize_name(requirement.name)
        assert name in lock, f"{requirement} is not in {LOCK.name}: run `make lock`"
        assert requirement.specifier.contains(lock[name], prereleases=True), (
            f"{LOCK.name} has {name}=={lock[name]}, outside pyproject's {requirement}: run "
            f"`make lock`")


def test_the_service_lock_is_the_services_part_of_the_lock_at_the_same_files():
    full, serve = LOCK.read_text(), SERVE_LOCK.read_text()
    assert set(pins(serve)) < set(pins(full))
    for name, version in pins(serve).items():
        assert pins(full)[name] == version, name
        assert hashes(serve)[name] == hashes(full)[name], name
    # Everything the service's dependencies need, down the tree, is in it.
    environment = default_environment()
    needed, queue = set(), [(r, ()) for r in requirements()]
    while queue:
        requirement, extras = queue.pop()
        name = canonicalize_name(requirement.name)
        if requirement.marker and not any(
                requirement.marker.evaluate({**environment, "extra": e}) for e in extras or ("",)):
            continue
        key = (name, tuple(sorted(requirement.extras)))
        if key in needed:
            continue
        needed.add(key)
        for text in metadata.requires(name) or []:
            queue.append((Requirement(text), tuple(requirement.extras)))
    missing = sorted({name for name, _ in needed} - set(pins(serve)))
    assert not missing, f"{SERVE_LOCK.name} lacks {missing}: run `make lock`"


def test_every_pin_has_a_hash_and_every_library_a_single_version():
    full = LOCK.read_text()
    assert all(hashes(full)[name] for name in pins(full))
    names = [m[1] for m in re.finditer(r"^([A-Za-z0-9][\w.-]*)==", full, re.M)]
    assert len(names) == len({canonicalize_name(n) for n in names})


@pytest.mark.parametrize("name", sorted(INTERNALS))
def test_libraries_whose_internals_the_code_touches_have_an_upper_bound(name):
    path, internal = INTERNALS[name]
    assert internal in (ROOT / path).read_text(), f"{path} no longer uses {internal}"
    requirement = next(r for r in requirements() if canonicalize_name(r.name) == name)
    assert any(s.operator in ("<", "<=", "==", "~=") for s in requirement.specifier), (
        f"{requirement}: {path} uses {internal}, so pyproject needs an upper bound")


def test_every_install_path_installs_the_lock_and_only_it():
    makefile = (ROOT / "Makefile").read_text()
    assert "--require-hashes" in makefile and "--no-deps -r $(LOCK)" in makefile
    assert "LOCK := requirements.lock" in makefile
    assert re.search(r"^test: \$\(STAMP\)", makefile, re.M)
    assert re.search(r"^serve: \$\(STAMP\)", makefile, re.M)
    dockerfile = (ROOT / "Dockerfile").read_text()
    assert "--require-hashes --no-deps -r requirements-serve.lock" in dockerfile
    assert "make test" in (ROOT / ".ci" / "run").read_text()


def test_every_package_folder_is_installed_under_gesto():
    """pyproject maps the repository's folders into the one gesto package: every folder with
    an __init__.py is one of its packages, and nothing else is."""
    setuptools = PYPROJECT["tool"]["setuptools"]
    folders = setuptools["package-dir"]
    found = set()
    for name, folder in folders.items():
        for init in (ROOT / folder).rglob("__init__.py"):
            relative = init.parent.relative_to(ROOT / folder).parts
            if "__pycache__" not in relative:
                found.add(".".join([name, *relative]))
    assert set(setuptools["packages"]) == found
