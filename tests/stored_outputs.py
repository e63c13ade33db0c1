"""The stored-output fixtures (``tests/fixtures/*.npz``) that pin today's behaviour: writing
them, with the versions of the numerical libraries they were written under, and comparing a
run with them so that a failure says which values moved, by how much, and which libraries
changed since the fixture was written (after ``make lock-upgrade``, the likely cause).

Each family states its tolerances beside its cases (``tests/planning/hot_path_cases.py``,
``tests/generative/sample_cases.py``), argued from what is compared and measured by
``bench/fixture_tolerances.py``; each family also has a test that changes a behaviour on
purpose and checks that the comparison fails.
"""

from __future__ import annotations

import json
import sys
from importlib import metadata
from pathlib import Path

import numpy as np

# The libraries whose arithmetic reaches a stored value: the fixture remembers their versions.
LIBRARIES = ("numpy", "scipy", "torch", "mujoco", "pin", "coal", "toppra", "casadi",
             "scikit-learn", "example-robot-data", "icub-models")
VERSIONS = "__versions__"
# Another CPU's arithmetic, as far as one machine can show it: numpy's baseline SIMD only,
# OpenBLAS's Sandybridge kernels, torch's default ATen kernels (each library's own switch).
OTHER_CPU = {"NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL",
             "OPENBLAS_CORETYPE": "Sandybridge", "ATEN_CPU_CAPABILITY": "default"}


def installed_versions() -> dict[str, str]:
    out = {}
    for name in LIBRARIES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def save(path: Path, arrays: dict[str, np.ndarray], cases: int) -> None:
    path.parent.mkdir(exist_ok=True)
    arrays = {**arrays, VERSIONS: np.array(json.dumps(installed_versions()))}
    np.savez_compressed(path, **arrays)
    print(f"wrote {path} ({path.stat().st_size / 1000:.0f} kB, {cases} cases)")


def version_changes(stored) -> str:
    """What differs between the libraries a fixture was written under and those installed."""
    if VERSIONS not in stored:
        return "the fixture does not say which library versions wrote it"
    then = json.loads(str(stored[VERSIONS]))
    now = installed_versions()
    changed = [f"{name} {then.get(name, '?')} -> {now[name]}" for name in LIBRARIES
               if then.get(name) != now[name]]
    if not changed:
        return ("the libraries are those the fixture was written under, so the code (or the "
                "shipped data) changed")
    return "libraries changed since the fixture was written: " + ", ".join(changed)


def compare(now: np.ndarray, stored: np.ndarray, atol: float, what: str, fixture) -> None:
    """``now`` equals ``stored`` within ``atol`` (NaN where both are NaN), or an
    AssertionError naming ``what``, the largest difference, where, and the version changes."""
    now, stored = np.asarray(now, dtype=float), np.asarray(stored, dtype=float)
    if now.shape != stored.shape:
        raise AssertionError(f"{what}: shape {now.shape}, stored {stored.shape}; "
                             f"{version_changes(fixture)}")
    both_nan = np.isnan(now) & np.isnan(stored)
    error = np.where(both_nan, 0.0, np.abs(now - stored))
    error = np.where(np.isnan(error), np.inf, error)
    if error.size and error.max() > atol:
        worst = np.unravel_index(int(np.argmax(error)), error.shape)
        raise AssertionError(
            f"{what}: {int((error > atol).sum())} of {error.size} values off by more than "
            f"{atol:g}, the most {error.max():.3g} at {tuple(int(i) for i in worst)} "
            f"({now[worst]!r} against the stored {stored[worst]!r}); {version_changes(fixture)}")


def command(doc: str, write) -> None:
    """The fixture module run as a script: ``--write`` regenerates it, anything else shows
    ``doc``."""
    if sys.argv[1:] != ["--write"]:
        sys.exit(doc)
    write()
