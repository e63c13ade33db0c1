"""Fixtures of the planning tests (helpers live in ``planning_cases``)."""

from __future__ import annotations

import pytest

from tests.planning.planning_cases import PLANES, ROBOTS, Case, case_for


@pytest.fixture(params=[(r, p) for r in ROBOTS for p in PLANES],
                ids=[f"{r}-{p}" for r in ROBOTS for p in PLANES])
def case(request) -> Case:
    """Every robot and plane, IK solved once per session."""
    return case_for(*request.param)


@pytest.fixture
def baxter_frontal() -> Case:
    return case_for("baxter", "frontal")
