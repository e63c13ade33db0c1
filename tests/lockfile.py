"""The lock (``requirements.lock``, written by ``make lock`` with pip-compile): reading it, and
what changed in it.

    .venv/bin/python tests/lockfile.py --changes [REV]

prints each package whose locked version differs between git revision ``REV`` (default
``HEAD``) and the working tree's lock: what ``make lock-upgrade`` just did, before
``make test`` says what it changed in gesto's answers.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements.lock"
SERVE_LOCK = ROOT / "requirements-serve.lock"
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s\\;]+)")


def pins(text: str) -> dict[str, str]:
    """{canonical name: version} of a pip-compile lock's text."""
    return {canonicalize_name(m[1]): m[2] for m in map(PIN.match, text.splitlines()) if m}


def hashes(text: str) -> dict[str, set[str]]:
    """{canonical name: its sha256 hashes} of a lock with ``--generate-hashes``."""
    out: dict[str, set[str]] = {}
    name = None
    for line in text.splitlines():
        match = PIN.match(line)
        if match:
            name = canonicalize_name(match[1])
            out[name] = set()
        elif name and "--hash=sha256:" in line:
            out[name].add(line.split("--hash=sha256:")[1].split()[0].rstrip("\\"))
        elif not line.startswith("    "):
            name = None
    return out


def locked(path: Path = LOCK) -> dict[str, str]:
    return pins(path.read_text())


def changes(before: dict[str, str], after: dict[str, str]) -> list[str]:
    out = []
    for name in sorted(before.keys() | after.keys()):
        old, new = before.get(name), after.get(name)
        if old != new:
            out.append(f"{name}: {old or 'not locked'} -> {new or 'removed'}")
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--changes", nargs="?", const="HEAD", metavar="REV", required=True,
                        help="compare the lock with the one at git revision REV (HEAD)")
    args = parser.parse_args()
    shown = subprocess.run(["git", "show", f"{args.changes}:requirements.lock"], cwd=ROOT,
                           capture_output=True, text=True)
    before = pins(shown.stdout) if shown.returncode == 0 else {}
    found = changes(before, locked())
    print("\n".join(found) if found else f"the lock's versions are those of {args.changes}")
    if found:
        print(f"{len(found)} package(s) changed: `make test` reinstalls them and says which "
              f"stored answers moved", file=sys.stderr)


if __name__ == "__main__":
    main()
