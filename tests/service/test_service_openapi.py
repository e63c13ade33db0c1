"""The committed OpenAPI spec is the running app's, with stable readable operation ids."""

import json
from pathlib import Path

from gesto.cli.commands.serve import openapi_text

SPEC = Path(__file__).parents[2] / "openapi" / "openapi.json"


def test_committed_spec_matches_the_app():
    assert SPEC.read_text() == openapi_text(), (
        "openapi/openapi.json is stale: run `gesto openapi --out openapi/openapi.json`")


def test_operation_ids_are_readable_and_errors_are_problems():
    spec = json.loads(SPEC.read_text())
    ids = {op["operationId"] for path in spec["paths"].values() for op in path.values()}
    assert ids == {"healthz", "readyz", "list_robots", "get_robot", "forward_kinematics",
                   "sample_profiles",
                   "plan_trajectory", "plan_trajectories_batch", "plot_trajectory",
                   "plan_trajectory_bag", "get_trajectory_bag"}
    trajectories = spec["paths"]["/v1/trajectories"]["post"]
    for code in ("404", "413", "422", "503"):
        assert "application/problem+json" in trajectories["responses"][code]["content"]
    request = spec["components"]["schemas"]["TrajectoryRequest"]
    assert request["examples"][0] == {"robot": "baxter", "plane": "frontal",
                                      "style": "careful", "seed": 0}
