"""A fixed set of validated plans whose outputs are stored (``tests/fixtures/hot_path.npz``),
so that work on the hot path (issue 17) is checked to change no behaviour.

The profiles are the tests' synthetic shapes, not the generator's, so a retrained model does
not move the fixture. Regenerate it only in a commit that changes behaviour on purpose (or
upgrades the lock), and say why in that commit:

    .venv/bin/python tests/planning/hot_path_cases.py --write

Tolerances (``TOLERANCES``), measured by ``bench/fixture_tolerances.py`` over every case
(``results/fixture_tolerances.txt``):

- Under the lock the stored values come back to the bit on this machine, and within 4.4e-10
  (rad/s^2; 3.4e-12 rad, 1.7e-12 m of simulated hand, 4.8e-12 on a metric) with another CPU's
  arithmetic: numpy's baseline SIMD, OpenBLAS's Sandybridge kernels, torch's default kernels.
  The physics does not amplify a small difference: every start moved by 1e-9 rad moves the
  simulated hand by at most 2.4e-9 m and a metric by 1.1e-7.
- A change of behaviour moves every case far more: one servo gain 1 % higher moves each
  case's simulated hand or metrics by 1.6e-5 or more (the hand by up to 1.3e-4 m); an IK grid
  of 1.1 cm instead of 1 cm changes each case's trajectory (its length, or its values by
  3.6e-3 or more). Both are tested to fail (``test_planning_fixture.py``).
- 1e-6 (rad, rad/s, rad/s^2, s, m, and each metric) lies between: over 2000 times the other
  CPU's difference and 9 times the metrics' response to a 1e-9 rad start, 16 times under the
  smallest change of behaviour. A micrometre of hand position is far below what the
  validation predicts (the sensor noise alone is 0.5 mm).

A library upgrade can move them more than that (mujoco 3.14 to 4.2 moved Baxter's simulated
hand by up to 0.7 mm): the failure names the libraries that changed since the fixture was
written.
"""

from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np

# The repository first (its packages, not tests/' folders of the same names), then tests/.
from tests.planning.planning_cases import lognormal, minimum_jerk
from tests.stored_outputs import command, compare, save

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
TOLERANCES = {"time": 1e-6, "positions": 1e-6, "velocities": 1e-6, "accelerations": 1e-6,
              "executed": 1e-6, "metrics": 1e-6}
METRICS = ("pearson", "pearson_desired", "pearson_aligned", "peak_desired", "peak_planned",
           "peak_executed", "peak_ratio", "delay", "speed_rmse", "path_deviation",
           "torque_fraction")


def profile(name: str):
    return {"careful": minimum_jerk(2.0), "not_careful": lognormal(1.4),
            "fast": lognormal(0.6)}[name]


def run(case) -> dict[str, np.ndarray]:
    """The plan of one case, validated with two perturbed repetitions: what is stored."""
    from gesto import robots
    from gesto.planning import plan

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


def check(case, now: dict[str, np.ndarray], stored) -> None:
    """``now`` (``run(case)``) is the stored plan within ``TOLERANCES``, or an AssertionError
    naming the field, the difference and what changed."""
    for field, atol in TOLERANCES.items():
        compare(now[field], stored[f"{key(case)}/{field}"], atol, f"{key(case)} {field}", stored)


@contextlib.contextmanager
def one_gain_changed(factor: float = 1.01):
    """The first joint's servo (kp and kv) ``factor`` times its spec's, on every robot: a
    change of the simulated controller that the plan does not see."""
    import gesto.robots.simulation as simulation
    original = simulation._perturbed

    def perturbed(nominal, p, model):
        model = original(nominal, p, model)
        model.actuator_gainprm[0, 0] *= factor
        model.actuator_biasprm[0, 1:3] *= factor
        return model

    simulation._perturbed = perturbed
    try:
        yield
    finally:
        simulation._perturbed = original


@contextlib.contextmanager
def grid_spacing(step: float = 0.011):
    """The IK along the path on a grid of ``step`` [m] instead of the paper's 1 cm."""
    from gesto.planning import ik

    defaults = ik.joint_path.__defaults__
    ik.joint_path.__defaults__ = (ik.IKOptions(grid_step=step), *defaults[1:])
    try:
        yield
    finally:
        ik.joint_path.__defaults__ = defaults


def write() -> None:
    arrays = {}
    for case in CASES:
        for name, value in run(case).items():
            arrays[f"{key(case)}/{name}"] = value
    save(FIXTURE, arrays, len(CASES))


if __name__ == "__main__":
    command(__doc__, write)
