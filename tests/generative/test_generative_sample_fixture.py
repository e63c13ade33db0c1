"""The shipped model's draws, stored: sampling may get faster, never different (issue 17). A
failure here means the profiles changed; if on purpose (a retrained model), regenerate the
fixture in that commit and say why (``tests/generative/sample_cases.py``, which also argues
the tolerance)."""

import numpy as np
import pytest

from tests.generative.sample_cases import (
    CASES,
    FIXTURE,
    check,
    checkpoint_digest,
    key,
    run,
    with_guidance,
)

STORED = np.load(FIXTURE)


def test_the_fixture_is_of_the_shipped_checkpoint():
    assert str(STORED["checkpoint_sha256"]) == checkpoint_digest(), (
        "the shipped checkpoint changed: regenerate tests/fixtures/samples.npz in this commit")


@pytest.mark.parametrize("case", CASES, ids=key)
def test_the_draws_match_the_stored_ones(case):
    check(case, run(case), STORED)


def test_a_guidance_five_percent_stronger_fails_on_the_speeds():
    case = CASES[0]
    with pytest.raises(AssertionError, match=r"(lengths|speed): \d+ of \d+ values off"):
        check(case, run(case, with_guidance(1.05)), STORED)
