"""One pipeline, one document: ``gesto plan --json`` prints what ``POST /v1/trajectories``
answers for the same request (key for key, every value to the document's digits), for 20
requests across robots, goals, profile sources, modes, validation and formats."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gesto import robots
from gesto.cli.main import main

pytestmark = pytest.mark.slow
PROFILE = {"dt": 0.05, "speed": [float(v) for v in np.sin(np.linspace(0, np.pi, 40)) ** 2]}


def _hand(name: str, offset) -> list[float]:
    robot = robots.get_robot(name)
    return (robot.fk(robot.start_configuration)[:3, 3] + np.asarray(offset)).round(6).tolist()


def _start(name: str, delta: float) -> dict[str, float]:
    robot = robots.get_robot(name)
    return {n: round(float(v) + delta, 6) for n, v in zip(robot.joint_names,
                                                          robot.start_configuration,
                                                          strict=True)}


def cases():
    """(HTTP body, command-line arguments) pairs that ask for the same movement."""
    out = []
    for robot, plane, style, mode in [
        ("baxter", "frontal", "careful", "closest"), ("baxter", "sagittal", "not_careful",
                                                      "time_optimal"),
        ("icub", "oblique", "careful", "scaled"), ("icub", "frontal", "not_careful", "closest"),
        ("panda", "sagittal", "careful", "closest"), ("panda", "oblique", "not_careful",
                                                      "legible"),
        ("ur5e", "frontal", "careful", "time_optimal"), ("ur5e", "sagittal", "not_careful",
                                                         "scaled"),
    ]:
        out.append(({"robot": robot, "plane": plane, "style": style, "mode": mode,
                     "seed": 2, "validate": False},
                    ["--robot", robot, "--plane", plane, "--style", style, "--mode", mode,
                     "--seed", "2"]))
    for robot in ("baxter", "icub"):
        target = _hand(robot, [0.08, 0.0, -0.12])
        out.append(({"robot": robot, "target": target, "style": "careful", "validate": True,
                     "repetitions": 2, "seed": 1},
                    ["--robot", robot, "--target", ",".join(map(str, target)), "--style",
                     "careful", "--validate", "--repetitions", "2", "--seed", "1"]))
    for robot in ("panda", "ur5e"):
        out.append(({"robot": robot, "plane": "frontal", "carefulness": 0.3, "seed": 4,
                     "validate": True},
                    ["--robot", robot, "--plane", "frontal", "--carefulness", "0.3", "--seed",
                     "4", "--validate"]))
    for robot, fmt in (("baxter", "ros2"), ("ur5e", "ros1")):
        out.append(({"robot": robot, "plane": "oblique", "profile": PROFILE, "validate": False,
                     "format": fmt},
                    ["--robot", robot, "--plane", "oblique", "--profile", "{profile}",
                     "--format", fmt]))
    for robot in ("icub", "panda"):
        points = [_hand(robot, [0.0, 0.04, 0.03]), _hand(robot, [0.0, 0.08, 0.0])]
        out.append(({"robot": robot, "waypoints": points, "style": "not_careful",
                     "orientation": "free", "validate": False},
                    ["--robot", robot, "--waypoints", "{waypoints}", "--style", "not_careful",
                     "--orientation", "free"], points))
    for robot in ("baxter", "ur5e"):
        start = _start(robot, 0.01)
        target = (robots.get_robot(robot).fk(list(start.values()))[:3, 3]
                  + [0.0, 0.05, 0.03]).round(6).tolist()
        out.append(({"robot": robot, "start": start, "target": target, "style": "careful",
                     "mode": "legible", "validate": True},
                    ["--robot", robot, "--start", ",".join(f"{k}={v!r}" for k, v in
                                                           start.items()),
                     "--target", ",".join(map(str, target)), "--style", "careful", "--mode",
                     "legible", "--validate"]))
    for robot in ("icub", "panda"):
        out.append(({"robot": robot, "plane": "sagittal", "style": "careful", "length": 0.2,
                     "control_rate": 250, "validate": False},
                    ["--robot", robot, "--plane", "sagittal", "--style", "careful", "--length",
                     "0.2", "--control-rate", "250"]))
    return out


CASES = cases()
assert len(CASES) == 20


@pytest.mark.parametrize("index", range(len(CASES)))
def test_the_command_line_prints_the_http_document(client, capsys, tmp_path, index):
    body, argv, *points = CASES[index]
    profile = tmp_path / "profile.json"
    profile.write_text(json.dumps(PROFILE))
    waypoints = tmp_path / "waypoints.json"
    waypoints.write_text(json.dumps(points[0] if points else []))
    argv = [a.format(profile=profile, waypoints=waypoints) for a in argv]
    answer = client.post("/v1/trajectories", json=body)
    assert answer.status_code == 200, answer.text[:300]
    assert main(["plan", *argv, "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    http = answer.json()
    del printed["timings"], http["timings"]  # how long each took: not the same twice
    assert printed.keys() == http.keys()
    for key in http:
        assert printed[key] == http[key], key
