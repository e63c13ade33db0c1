"""Bad names, bad specs and bad configurations each raise a typed error that says what is wrong."""

import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from gesto import robots
from gesto.robots.robot import Robot
from gesto.robots.spec import SPEC_DIR, load_spec


def test_unknown_robot_lists_the_known_ones():
    with pytest.raises(robots.UnknownRobot) as info:
        robots.get_robot("r2d2")
    assert str(info.value) == "unknown robot 'r2d2'; known robots: baxter, icub, panda, ur5e"
    assert isinstance(info.value, robots.RobotError)


def test_unknown_plane_lists_the_known_ones():
    with pytest.raises(robots.UnknownPlane, match="known planes: frontal, sagittal, oblique"):
        robots.get_robot("baxter").plane("diagonal")


def _write_spec(tmp_path: Path, edit, robot: str = "baxter") -> Path:
    data = yaml.safe_load((SPEC_DIR / f"{robot}.yaml").read_text())
    data["name"] = "broken"
    edit(data)
    file = tmp_path / "broken.yaml"
    file.write_text(yaml.safe_dump(data))
    return file


@pytest.mark.parametrize(
    ("edit", "field", "problem"),
    [
        (lambda d: d.pop("end_effector_frame"), "end_effector_frame", "missing"),
        (lambda d: d["joints"][2].update(velocity=-1.0), "joints[2].velocity",
         "expected a positive number, got -1.0"),
        (lambda d: d["joints"][0].update(acceleration="fast"), "joints[0].acceleration",
         "expected a finite number, got 'fast'"),
        (lambda d: d["joints"][1].update(lower=2.0), "joints[1].upper", "must exceed lower"),
        (lambda d: d["joints"][3].update(start=9.0), "joints[3].start", "lies outside"),
        (lambda d: d["planes"]["frontal"].update(direction=[0, 0, 0]),
         "planes.frontal.direction", "must not be the zero vector"),
        (lambda d: d["planes"]["sagittal"].update(direction=[1, 0]),
         "planes.sagittal.direction", "expected a list of 3 finite numbers"),
        (lambda d: d["planes"].pop("oblique"), "planes.oblique", "missing"),
        (lambda d: d["urdf"].update(source="nowhere"), "urdf.source", "expected one of"),
        (lambda d: d["controller"].update(kind="magic"), "controller.kind", "expected one of"),
        (lambda d: d["simulation"].update(timestep=0.01), "simulation.timestep",
         "500 Hz or faster"),
        (lambda d: d["simulation"].update(timestep=0.0015), "simulation.timestep",
         "whole physics steps"),
        (lambda d: d.update(name="baxter"), "name", "must be the file's name"),
        (lambda d: d["joints"][0].update(jerk=0.0), "joints[0].jerk", "positive"),
        (lambda d: d["controller"].update(kind="ur_servoj"), "controller.lookahead_time",
         "missing"),
        (lambda d: d["controller"].update(kind="franka_joint_position"), "joints[0].jerk",
         "every joint needs a jerk limit"),
        (lambda d: d.update(urdf={"path": "x.urdf", "source": "icub-models"}), "urdf.path",
         "by path alone"),
    ],
)
def test_malformed_spec_names_file_and_field(tmp_path, edit, field, problem):
    file = _write_spec(tmp_path, edit)
    with pytest.raises(robots.InvalidSpec) as info:
        load_spec(file)
    message = str(info.value)
    assert message.startswith(f"{file}: {field}: ")
    assert problem in message


def test_spec_naming_a_joint_the_urdf_lacks(tmp_path):
    file = _write_spec(tmp_path, lambda d: d["joints"][4].update(name="right_w9"))
    expected = re.escape("joints[4].name: the URDF has no joint")
    with pytest.raises(robots.InvalidSpec, match=expected):
        Robot(load_spec(file))


def test_spec_that_is_not_yaml(tmp_path):
    file = tmp_path / "bad.yaml"
    file.write_text("joints: [\n")
    with pytest.raises(robots.InvalidSpec, match="not valid YAML"):
        load_spec(file)


@pytest.mark.parametrize("name", robots.list_robots())
def test_configuration_errors(name):
    robot = robots.get_robot(name)
    n = robot.dof
    with pytest.raises(robots.InvalidConfiguration, match=f"has {n} joint values"):
        robot.fk(np.zeros(n + 1))
    q = np.array(robot.start_configuration)
    q[1] = robot.limits.position_upper[1] + 0.5
    with pytest.raises(robots.InvalidConfiguration,
                       match=f"joint {robot.joint_names[1]} = .* outside its limits") as error:
        robot.fk(q)
    # The value as a user wrote it, not numpy's repr (np.float64(...)).
    assert f"= {float(q[1])!r} rad" in str(error.value) and "np." not in str(error.value)
    q[1] = np.nan
    with pytest.raises(robots.InvalidConfiguration, match="nan"):
        robot.jacobian(q)


def test_unknown_robot_suggests_the_closest_names():
    with pytest.raises(robots.UnknownRobot) as info:
        robots.get_robot("baxtr")
    assert str(info.value) == ("unknown robot 'baxtr' (did you mean 'baxter'?); known robots: "
                               "baxter, icub, panda, ur5e")
    assert info.value.suggestions == ["baxter"]
    # Several close names are all offered, best first; a name close to none gets none.
    error = robots.UnknownRobot("arm", ["arm1", "arm2", "leg"])
    assert "(did you mean 'arm1' or 'arm2'?)" in str(error)
    assert robots.UnknownRobot(3, ["baxter"]).suggestions == []


def test_robot_names_match_in_any_case():
    from gesto.robots.registry import robot_name

    assert robots.get_robot("Baxter") is robots.get_robot("baxter")
    assert robots.get_robot("ICUB").name == "icub"
    assert robot_name("PaNdA") == "panda"
    with pytest.raises(robots.UnknownRobot, match=r"did you mean 'ur5e'\?"):
        robot_name("UR5")


def test_lookup_name_prefers_an_exact_match_and_refuses_an_ambiguous_one():
    from gesto.robots.registry import lookup_name

    assert lookup_name("Arm", ["arm", "Arm"]) == "Arm"
    assert lookup_name("ARM", ["arm", "Arm"]) is None  # two match by case: neither
    assert lookup_name("ARM", ["arm", "leg"]) == "arm"
    assert lookup_name(None, ["arm"]) is None


def test_unknown_plane_suggests_the_closest_name():
    with pytest.raises(robots.UnknownPlane) as info:
        robots.get_robot("baxter").plane("frontl")
    assert str(info.value) == ("unknown plane 'frontl' for robot 'baxter' (did you mean "
                               "'frontal'?); known planes: frontal, sagittal, oblique")
    assert info.value.suggestions == ["frontal"]


def test_user_spec_names_are_suggested_and_matched_in_any_case(tmp_path, monkeypatch):
    from gesto.robots.registry import robot_name

    _write_spec(tmp_path, lambda d: d.update(name="broken"))
    (tmp_path / "broken.yaml").rename(tmp_path / "my_arm.yaml")
    data = yaml.safe_load((tmp_path / "my_arm.yaml").read_text())
    data["name"] = "my_arm"
    (tmp_path / "my_arm.yaml").write_text(yaml.safe_dump(data))
    monkeypatch.setenv(robots.ROBOTS_DIR_ENV, str(tmp_path))
    assert robot_name("My_Arm") == "my_arm"
    with pytest.raises(robots.UnknownRobot) as info:
        robot_name("my_rm")
    assert info.value.suggestions == ["my_arm"]
    assert "known robots: baxter, icub, my_arm, panda, ur5e" in str(info.value)
