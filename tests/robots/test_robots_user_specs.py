"""The user's own robots: GESTO_ROBOTS_DIR, `gesto robots check`, `--robots-dir`, and the
README's worked example (tests/robots/specs/ur5.yaml, the UR5 that example-robot-data ships)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from gesto import robots
from gesto.cli.main import main
from gesto.robots.spec import load_spec
from gesto.service.robot_check import check_spec_file

EXAMPLE = Path(__file__).parent / "specs" / "ur5.yaml"


def _write(folder: Path, name: str, edit) -> Path:
    data = yaml.safe_load(EXAMPLE.read_text())
    data["name"] = name
    edit(data)
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_the_python_api_sees_a_user_robot_beside_the_shipped_ones(user_dir):
    assert robots.list_robots() == ["baxter", "icub", "panda", "ur5", "ur5e"]
    arm = robots.get_robot("ur5")
    assert arm.dof == 6 and arm.spec.file.parent == user_dir
    assert robots.spec_problems() == []


def test_without_the_folder_the_user_robot_is_unknown(monkeypatch):
    monkeypatch.delenv(robots.ROBOTS_DIR_ENV, raising=False)
    with pytest.raises(robots.UnknownRobot, match="ur5"):
        robots.get_robot("ur5")


def test_a_bad_user_spec_is_left_out_and_reported_and_the_others_load(user_dir):
    _write(user_dir, "broken", lambda d: d["joints"][1].update(velocity=-1.0))
    _write(user_dir, "baxter", lambda d: None)  # may not replace a shipped robot
    assert "broken" not in robots.list_robots()
    assert "ur5" in robots.list_robots() and "baxter" in robots.list_robots()
    problems = {p.file.name: p for p in robots.spec_problems()}
    assert problems["broken.yaml"].field == "joints[1].velocity"
    assert "-1.0" in problems["broken.yaml"].problem
    assert "shipped robot" in problems["baxter.yaml"].problem
    assert robots.get_robot("baxter").spec.file.parent.name == "specs"


def test_a_missing_folder_is_a_problem_not_a_crash(tmp_path, monkeypatch):
    monkeypatch.setenv(robots.ROBOTS_DIR_ENV, str(tmp_path / "nowhere"))
    assert robots.list_robots() == ["baxter", "icub", "panda", "ur5e"]
    assert "no such folder" in robots.spec_problems()[0].problem


def test_a_spec_may_point_at_a_urdf_file_next_to_it(tmp_path):
    shutil.copy(Path(robots.spec.SPEC_DIR) / "ur5e.urdf", tmp_path / "arm.urdf")
    path = _write(tmp_path, "mine", lambda d: d.update(urdf={"path": "arm.urdf"}))
    spec = load_spec(path)
    assert spec.urdf.source == "file" and Path(spec.urdf.model) == (tmp_path / "arm.urdf")
    missing = _write(tmp_path, "other", lambda d: d.update(urdf={"path": "gone.urdf"}))
    with pytest.raises(robots.InvalidSpec, match=r"urdf\.path: no such file"):
        load_spec(missing)


def test_the_worked_example_passes_every_check():
    report = check_spec_file(EXAMPLE)
    assert report.ok, report.text()
    assert [p.name for p in report.planes] == ["frontal", "sagittal", "oblique"]
    for plane in report.planes:
        assert plane.ok and plane.reachable >= plane.length


@pytest.mark.parametrize("edit, field, value", [
    (lambda d: d["joints"][2].update(name="no_such_joint"), "joints[2].name", "no_such_joint"),
    (lambda d: d.update(end_effector_frame="hand_9"), "end_effector_frame", "hand_9"),
    (lambda d: d["joints"][0].update(acceleration=float("inf")), "joints[0].acceleration",
     "inf"),
    (lambda d: d["joints"][0].update(start=7.0), "joints[0].start", "7.0"),
    (lambda d: d["planes"]["sagittal"].update(length=2.5), "planes.sagittal.length", "2.5"),
])
def test_robots_check_names_the_file_the_field_and_the_value(tmp_path, capsys, edit, field,
                                                             value):
    path = _write(tmp_path, "bad", edit)
    assert main(["robots", "check", str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and field in err and value in err


def test_robots_check_reports_each_planes_reachable_length(capsys):
    assert main(["robots", "check", str(EXAMPLE)]) == 0
    out = capsys.readouterr().out
    for name in ("frontal", "sagittal", "oblique"):
        assert f"plane {name}" in out
    assert "reachable" in out and "spec ok" in out


def test_the_cli_takes_the_folder_as_an_option(tmp_path, capsys, monkeypatch):
    # The CLI sets the variable for its worker processes: restored after the test.
    monkeypatch.setenv(robots.ROBOTS_DIR_ENV, "")
    folder = tmp_path / "mine"
    folder.mkdir()
    shutil.copy(EXAMPLE, folder / "ur5.yaml")
    assert main(["robots", "--json", "--robots-dir", str(folder)]) == 0
    names = [r["name"] for r in json.loads(capsys.readouterr().out)["robots"]]
    assert "ur5" in names and "panda" in names


def test_gesto_plan_plans_for_a_user_robot_in_a_fresh_process(tmp_path):
    folder = tmp_path / "mine"
    folder.mkdir()
    shutil.copy(EXAMPLE, folder / "ur5.yaml")
    done = subprocess.run(
        [sys.executable, "-m", "gesto.cli", "plan", "--robot", "ur5", "--plane", "frontal",
         "--robots-dir", str(folder), "--style", "careful", "--json"],
        capture_output=True, text=True, timeout=240, cwd=Path(__file__).parents[2])
    assert done.returncode == 0, done.stderr
    body = json.loads(done.stdout)
    assert body["robot"] == "ur5"
    positions = np.array(body["trajectory"]["positions"])
    assert positions.shape[1] == 6 and np.isfinite(positions).all()


@pytest.mark.parametrize("name", ["baxter", "icub", "panda", "ur5e"])
def test_every_shipped_spec_passes_the_checks_a_user_spec_must(name):
    report = check_spec_file(Path(robots.spec.SPEC_DIR) / f"{name}.yaml")
    assert report.ok, report.text()
    assert all(p.reachable > p.length for p in report.planes)
