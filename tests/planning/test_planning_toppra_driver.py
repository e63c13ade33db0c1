"""``time_optimal.parametrize_from_rest`` drives toppra's seidel solver itself (issue 17): it
must give toppra's ``compute_parameterization(0, 0)`` answer to the bit, on every robot and
plane, with and without the speed cap, and fail where toppra fails."""

from __future__ import annotations

import numpy as np
import pytest

from gesto.planning.retiming.grid import build_grid
from gesto.planning.retiming.time_optimal import (
    parametrize_from_rest,
    seidel_solver,
    toppra_instance,
)
from gesto.styles import STYLES


def _pair(case, style, cap_scale):
    grid, wanted = build_grid(case.joints, case.desired(case.profile(style)))
    limits = case.robot.limits
    cap = None if cap_scale is None else cap_scale * wanted.b
    args = (case.joints, grid, np.asarray(limits.velocity), np.asarray(limits.acceleration), cap)
    return seidel_solver(*args), toppra_instance(*args)


@pytest.mark.parametrize("cap_scale", [None, 1.0, 4.0])
@pytest.mark.parametrize("style", STYLES)
def test_the_same_answer_as_toppra_to_the_bit(case, style, cap_scale):
    ours, theirs = _pair(case, style, cap_scale)
    sd, code = parametrize_from_rest(ours)
    _, expected, _ = theirs.compute_parameterization(0.0, 0.0)
    assert code is theirs.problem_data.return_code
    assert np.array_equal(sd, expected)


def test_an_uncontrollable_instance_fails_as_toppra_does(baxter_frontal):
    # A negative cap leaves no feasible b at the nodes.
    ours, theirs = _pair(baxter_frontal, "careful", -1.0)
    sd, code = parametrize_from_rest(ours)
    _, expected, _ = theirs.compute_parameterization(0.0, 0.0)
    assert sd is None and expected is None
    assert code is theirs.problem_data.return_code
