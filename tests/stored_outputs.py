"""Writing the stored-output fixtures (``tests/fixtures/*.npz``) that pin today's behaviour for
work on the hot path (issue 17): one way for each of them, planning's and sampling's."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np


def save(path: Path, arrays: dict[str, np.ndarray], cases: int) -> None:
    path.parent.mkdir(exist_ok=True)
    np.savez_compressed(path, **arrays)
    print(f"wrote {path} ({path.stat().st_size / 1000:.0f} kB, {cases} cases)")


def command(doc: str, write) -> None:
    """The fixture module run as a script: ``--write`` regenerates it, anything else shows
    ``doc``."""
    if sys.argv[1:] != ["--write"]:
        sys.exit(doc)
    write()
