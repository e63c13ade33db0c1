"""The shipped model's draws, stored: sampling may get faster, never different (issue 17). A
failure here means the profiles changed; if on purpose (a retrained model), regenerate the
fixture in that commit and say why (``tests/generative/sample_cases.py``)."""

import numpy as np
import pytest
from sample_cases import CASES, FIXTURE, checkpoint_digest, key, run

STORED = np.load(FIXTURE)


def test_the_fixture_is_of_the_shipped_checkpoint():
    assert str(STORED["checkpoint_sha256"]) == checkpoint_digest(), (
        "the shipped checkpoint changed: regenerate tests/fixtures/samples.npz in this commit")


@pytest.mark.parametrize("case", CASES, ids=key)
def test_the_draws_match_the_stored_ones(case):
    speed, lengths = run(case)
    np.testing.assert_array_equal(lengths, STORED[f"{key(case)}/lengths"])
    np.testing.assert_allclose(speed, STORED[f"{key(case)}/speed"], rtol=0, atol=1e-6)
