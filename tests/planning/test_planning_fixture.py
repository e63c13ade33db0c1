"""Today's outputs, stored: the hot path may get faster, never different (issue 17). A failure
here means behaviour changed, or a library under it (the message says which changed since the
fixture was written); if on purpose, regenerate the fixture in that commit and say why
(``tests/planning/hot_path_cases.py``, which also argues the tolerances)."""

import numpy as np
import pytest

from tests.planning.hot_path_cases import (
    CASES,
    FIXTURE,
    check,
    grid_spacing,
    key,
    one_gain_changed,
    run,
)

STORED = np.load(FIXTURE)


@pytest.mark.parametrize("case", CASES, ids=key)
def test_the_plan_matches_the_stored_one(case):
    check(case, run(case), STORED)


# The fixture catches a change of behaviour of each stage it stores, and names the field.
@pytest.mark.parametrize("case", [CASES[0], CASES[4]], ids=key)
def test_one_servo_gain_one_percent_higher_fails_on_the_simulated_hand(case):
    with one_gain_changed(1.01):
        now = run(case)
    with pytest.raises(AssertionError, match=r"executed: \d+ of \d+ values off") as caught:
        check(case, now, STORED)
    assert "the code (or the shipped data) changed" in str(caught.value)


@pytest.mark.parametrize("case", [CASES[0], CASES[4]], ids=key)
def test_an_ik_grid_of_11_mm_fails_on_the_joint_trajectory(case):
    with grid_spacing(0.011):
        now = run(case)
    with pytest.raises(AssertionError, match=r"(time|positions): "):
        check(case, now, STORED)
