"""The stored-output fixtures hold with another CPU's arithmetic (``stored_outputs.OTHER_CPU``:
numpy's baseline SIMD, OpenBLAS's Sandybridge kernels, torch's default kernels), run for real
in a fresh interpreter with those settings: a plan of each robot, the draws and the
calibration refit."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.stored_outputs import OTHER_CPU

ROOT = Path(__file__).resolve().parents[1]
TESTS = [
    "tests/planning/test_planning_fixture.py::test_the_plan_matches_the_stored_one",
    "tests/generative/test_generative_sample_fixture.py::test_the_draws_match_the_stored_ones",
    "tests/generative/test_generative_amplitude.py::"
    "test_a_refit_reproduces_the_calibration_stored_in_the_shipped_checkpoint",
]


@pytest.mark.slow
def test_the_fixtures_hold_with_another_cpus_arithmetic():
    check = ("import numpy, torch; numpy.show_runtime(); "
             "print('aten', torch.backends.cpu.get_cpu_capability())")
    env = {**os.environ, **OTHER_CPU}
    shown = subprocess.run([sys.executable, "-c", check], env=env, cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout
    assert "aten DEFAULT" in shown and "Sandybridge" in shown, shown  # the switches took
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                          "-k", "baxter-target or icub-frontal or panda-oblique or ur5e-frontal "
                          "or c0.0 or c1.0-n16 or c0.5 or refit", *TESTS],
                         env=env, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert " passed" in run.stdout and "deselected" in run.stdout
