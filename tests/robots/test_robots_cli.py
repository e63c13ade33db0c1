"""`gesto robots` prints each robot with its joints, limits and planes; --json the same."""

import json

from gesto import robots
from gesto.cli.main import main


def test_robots_json(capsys):
    assert main(["robots", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)["robots"]
    assert [r["name"] for r in data] == robots.list_robots()
    baxter = data[0]
    assert [j["name"] for j in baxter["joints"]] == list(robots.get_robot("baxter").joint_names)
    for joint in baxter["joints"]:
        assert joint["position_lower"] < joint["start"] < joint["position_upper"]
        assert joint["velocity"] > 0 and joint["acceleration"] > 0 and joint["effort"] > 0
    assert set(baxter["planes"]) == {"frontal", "sagittal", "oblique"}
    assert baxter["controller"]["kind"] == "rsdk_joint_trajectory_action"


def test_robots_text(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    for name in ("baxter:", "icub:", "right_w2", "r_wrist_yaw", "frontal",
                 "icub_cartesian_controller",
                 "bezier"):
        assert name in out
