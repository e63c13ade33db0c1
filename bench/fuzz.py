"""A longer schemathesis run than the suite's: every check, every phase, more examples.

    .venv/bin/python -m bench.fuzz [--max-examples 200] [--seed 0]

Starts a real `gesto serve` (with an API key, so authentication is fuzzed too) on a free port
and runs the schemathesis CLI against its spec; exits with schemathesis's status.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from gesto.generative.checkpoint import DEFAULT_CHECKPOINT
from tests.localserver import serve

KEY = "fuzz-bench-key"
# The suite's one exception (a 422 accepted where the arm's geometry decides, and only then):
# see the two files.
FOLDER = Path(__file__).resolve().parents[1] / "tests" / "service"
CONFIG = FOLDER / "schemathesis.toml"
HOOKS = {"SCHEMATHESIS_HOOKS": "tests.service.schemathesis_hooks",
         "PYTHONPATH": str(FOLDER.parents[1])}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-examples", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    tool = Path(sys.executable).with_name("schemathesis")
    with serve(DEFAULT_CHECKPOINT, env={"GESTO_API_KEYS": KEY}) as (url, _), \
            tempfile.TemporaryDirectory() as reports:
        return subprocess.run(
            [str(tool), "--config-file", str(CONFIG), "run", f"{url}/openapi.json",
             "--checks", "all",
             "--phases", "examples,coverage,fuzzing,stateful",
             "--max-examples", str(args.max_examples), "--seed", str(args.seed),
             "--request-timeout", "120", "--report-dir", reports, "-H", f"X-API-Key: {KEY}"],
            cwd=reports, env={**os.environ, **HOOKS}).returncode


if __name__ == "__main__":
    sys.exit(main())
