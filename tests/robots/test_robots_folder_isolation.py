"""A user's robot folder (GESTO_ROBOTS_DIR) is read file by file, in isolation: a file is opened
only if it is a regular file of bounded size inside the folder, parsed with at most a few YAML
aliases, and the URDF it names must be inside the folder too. A bad file is listed with its
reason, quickly; every other robot, shipped or the user's, is served."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest
import yaml

from gesto import robots
from gesto.robots.spec import MAX_ALIASES, MAX_SPEC_BYTES, load_spec
from gesto.service.robot_check import check_spec_file

EXAMPLE = Path(__file__).parent / "specs" / "ur5.yaml"
SHIPPED = ["baxter", "icub", "panda", "ur5e"]


@pytest.fixture
def folder(user_dir):
    return user_dir


def _problems(folder: Path) -> dict[str, str]:
    started = time.perf_counter()
    found = {Path(p.file).name: p.problem for p in robots.spec_problems()}
    assert time.perf_counter() - started < 5.0
    assert robots.list_robots() == sorted([*SHIPPED, "ur5"])  # everyone else is served
    return found


def _spec(edit=None) -> str:
    data = yaml.safe_load(EXAMPLE.read_text())
    if edit:
        edit(data)
    return yaml.safe_dump(data, sort_keys=False)


def test_a_spec_that_is_not_utf8_is_refused(folder):
    (folder / "latin.yaml").write_bytes("name: latin\ndescription: caf\xe9\n".encode("latin-1"))
    assert "not UTF-8 text (byte" in _problems(folder)["latin.yaml"]


def test_a_link_loop_a_folder_and_a_device_are_never_opened(folder):
    os.symlink(folder / "loop.yaml", folder / "loop.yaml")
    (folder / "dir.yaml").mkdir()
    os.symlink("/dev/zero", folder / "zero.yaml")
    os.mkfifo(folder / "fifo.yaml")  # opened, it would block until a writer comes
    problems = _problems(folder)
    assert "cannot follow its path" in problems["loop.yaml"]
    assert "not a regular file" in problems["dir.yaml"]
    assert "outside the spec folder" in problems["zero.yaml"] or \
        "not a regular file" in problems["zero.yaml"]
    assert "not a regular file" in problems["fifo.yaml"]


def test_a_link_to_a_file_outside_the_folder_is_refused(folder, tmp_path):
    outside = tmp_path / "elsewhere.yaml"
    outside.write_text(_spec(lambda d: d.update(name="away")))
    os.symlink(outside, folder / "away.yaml")
    assert "outside the spec folder" in _problems(folder)["away.yaml"]


def test_a_spec_too_large_is_refused_unread(folder):
    (folder / "big.yaml").write_text("#" * (MAX_SPEC_BYTES + 1))
    assert "more than the" in _problems(folder)["big.yaml"]


def test_a_yaml_alias_bomb_is_refused_before_it_is_built(folder):
    lines = ['a0: &a0 ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    for i in range(1, 10):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    (folder / "bomb.yaml").write_text("\n".join(lines) + "\n")
    assert f"more than the {MAX_ALIASES}" in _problems(folder)["bomb.yaml"]


@pytest.mark.parametrize("target", ["/etc/passwd", "../outside.urdf", "/proc/self/environ"])
def test_the_urdf_a_spec_names_stays_inside_its_folder(folder, tmp_path, target):
    (tmp_path / "outside.urdf").write_text("<robot name='x'/>")
    (folder / "escape.yaml").write_text(
        _spec(lambda d: d.update(name="escape", urdf={"path": target})))
    assert "outside the spec folder" in _problems(folder)["escape.yaml"]


def test_a_number_written_without_a_dot_is_a_number(folder):
    def edit(data):
        data["name"] = "tiny"
        data["joints"][0]["damping"] = "1e-300"  # YAML 1.1 reads this as text
    (folder / "tiny.yaml").write_text(_spec(edit).replace("'1e-300'", "1e-300"))
    assert load_spec(folder / "tiny.yaml", folder).joints[0].damping == 1e-300


def test_robots_check_reports_a_bad_file_with_its_reason(folder):
    os.mkfifo(folder / "pipe.yaml")
    report = check_spec_file(folder / "pipe.yaml")
    assert not report.ok and "not a regular file" in report.problems[0].problem
