"""Checking a robot spec file the way ``gesto robots check`` and the service's loading do.

A spec passes when it reads (schema, finite positive limits, start within limits:
``robots.spec.load_spec``), matches its URDF (every joint there, one axis each, the
end-effector frame there: ``robots.Robot``), builds in MuJoCo with the hand where Pinocchio
puts it, and draws each of its planes' lines from its start configuration with the hand's
orientation held (``planning.workspace.plane_reach``). Every problem names the file, the field
and the value.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gesto.robots import InvalidSpec, Robot, SpecProblem
from gesto.robots.spec import load_spec

HAND_AGREEMENT = 1e-6  # [m], Pinocchio and MuJoCo on the hand at the start configuration
# What building a robot from a spec raises on a bad one: the spec or its URDF
# (``InvalidSpec``), a missing URDF file, or MuJoCo refusing the model (``ValueError``).
BUILD_ERRORS = (InvalidSpec, FileNotFoundError, ValueError)


def build_problem(error: Exception, file: Path) -> SpecProblem:
    """One of ``BUILD_ERRORS`` raised building the robot of spec ``file``, as a problem."""
    if isinstance(error, InvalidSpec):
        return SpecProblem(Path(error.file), error.field, error.problem)
    field = "urdf" if isinstance(error, FileNotFoundError) else "joints"
    return SpecProblem(Path(file), field, str(error))


@dataclass
class SpecReport:
    file: Path
    name: str | None = None
    dof: int | None = None
    planes: list = field(default_factory=list)  # planning.workspace.PlaneReach
    problems: list[SpecProblem] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems

    def text(self) -> str:
        lines = [f"{self.file}: " + (f"{self.name}, {self.dof} joints" if self.name else "")]
        for p in self.planes:
            mark = "ok" if p.ok else "NOT REACHABLE"
            lines.append(f"  plane {p.name:<9} length {p.length:.3f} m, reachable "
                         f"{p.reachable:.3f} m: {mark}")
        lines += [f"  problem: {p.field}: {p.problem}" for p in self.problems]
        lines.append("  spec ok" if self.ok else f"  {len(self.problems)} problem(s)")
        return "\n".join(lines)


def check_spec_file(path: str | Path) -> SpecReport:
    """Every check, in order; the report lists what failed (a failed step stops the ones that
    need it: no URDF checks without a readable spec, no reach without a model)."""
    path = Path(path)
    report = SpecReport(path)
    try:
        robot = Robot(load_spec(path, path.parent))  # what it names stays in its folder
    except BUILD_ERRORS as error:
        report.problems.append(build_problem(error, path))
        return report
    report.name, report.dof = robot.name, robot.dof
    return check_robot(robot, report)


def check_robot(robot: Robot, report: SpecReport | None = None) -> SpecReport:
    """The model and reach checks of a built robot."""
    import mujoco

    from gesto.planning.workspace import plane_reach

    report = report or SpecReport(robot.spec.file, robot.name, robot.dof)
    try:
        model = robot.mujoco_model()
    except (ValueError, mujoco.FatalError) as error:
        report.problems.append(SpecProblem(robot.spec.file, "joints", f"MuJoCo: {error}"))
        return report
    data = mujoco.MjData(model)
    data.qpos[:robot.dof] = robot.start_configuration
    mujoco.mj_forward(model, data)
    gap = float(np.linalg.norm(data.site("end_effector").xpos
                               - robot.fk(robot.start_configuration)[:3, 3]))
    if gap > HAND_AGREEMENT:
        report.problems.append(SpecProblem(robot.spec.file, "end_effector_frame",
                                           f"MuJoCo and Pinocchio put the hand {gap:.2e} m "
                                           "apart at the start configuration"))
    for name in robot.planes:
        reach = plane_reach(robot, name)
        report.planes.append(reach)
        if not reach.ok:
            report.problems.append(SpecProblem(
                robot.spec.file, f"planes.{name}.length",
                f"{reach.length:g} m is not reachable from the start configuration with the "
                f"hand's orientation held (reachable: {reach.reachable:.3f} m; {reach.reason})"))
    return report
