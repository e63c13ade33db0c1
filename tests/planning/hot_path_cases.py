"""A fixed set of validated plans whose outputs are stored (``tests/fixtures/hot_path.npz``),
so that work on the hot path (issue 17) is checked to change no behaviour: trajectories within
1e-6 rad, tracking metrics within 1e-6.

The profiles are the tests' synthetic shapes, not the generator's, so a retrained model does
not move the fixture. Regenerate it only in a commit that changes behaviour on purpose, and say
why in that commit:

    .venv/bin/python tests/planning/hot_path_cases.py --write
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

# The repository first (its packages, not tests/' folders of the same names), then tests/.
sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parents[1]))
sys.path.insert(0, str(Path(__file__).parents[2]))
from planning_cases import lognormal, minimum_jerk
from stored_outputs import command, save

FIXTURE = Path(__file__).parents[1] / "fixtures" / "hot_path.npz"
# (robot, goal, profile, mode): every robot, both styles' shapes, plane and target goals, and
# a profile too fast for every arm so that closest really cuts it.
CASES = [
    ("baxter", "frontal", "careful", "closest"),
    ("baxter", "oblique", "fast", "closest"),
    ("icub", "sagittal", "careful", "closest"),
    ("icub", "frontal", "not_careful", "closest"),
    ("panda", "oblique", "careful", "closest"),
    ("panda", "frontal", "fast", "closest"),
    ("panda", "sagittal", "fast", "time_optimal"),
    ("ur5e", "frontal", "not_careful", "closest"),
    ("ur5e", "sagittal", "fast", "scaled"),
    ("baxter", "target", "not_careful", "closest"),
    ("icub", "target", "careful", "closest"),
]
METRICS = ("pearson", "pearson_desired", "pearson_aligned", "peak_desired", "peak_planned",
           "peak_executed", "peak_ratio", "delay", "speed_rmse", "path_deviation",
           "torque_fraction")


def profile(name: str):
    return {"careful": minimum_jerk(2.0), "not_careful": lognormal(1.4),
            "fast": lognormal(0.6)}[name]


def run(case) -> dict[str, np.ndarray]:
    """The plan of one case, validated with two perturbed repetitions: what is stored."""
    import robots
    from planning import plan

    robot, goal, shape, mode = case
    arm = robots.get_robot(robot)
    kwargs = {}
    if goal == "target":  # 0.15 m below and in front of the hand at the start configuration
        hand = arm.fk(arm.start_configuration)[:3, 3]
        kwargs["target"] = (hand + np.array([0.08, 0.0, -0.12])).tolist()
        goal = None
    result = plan(arm, goal, profile(shape), mode=mode, validate=True, repetitions=2, seed=3,
                  **kwargs)
    trajectory = result.trajectory
    median = result.validation.median
    return {
        "time": np.asarray(trajectory.time),
        "positions": np.asarray(trajectory.positions),
        "velocities": np.asarray(trajectory.velocities),
        "accelerations": np.asarray(trajectory.accelerations),
        "metrics": np.array([np.nan if median[m] is None else median[m] for m in METRICS]),
        "executed": np.asarray(result.validation.executions[0].hand_positions),
    }


def key(case) -> str:
    return "-".join(case)


def write() -> None:
    arrays = {}
    for case in CASES:
        for name, value in run(case).items():
            arrays[f"{key(case)}/{name}"] = value
    save(FIXTURE, arrays, len(CASES))


if __name__ == "__main__":
    command(__doc__, write)
