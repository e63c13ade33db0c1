"""``gesto plan`` on profile files, and on the generative model once it ships a checkpoint."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gesto import planning
from gesto.cli.commands import plan as command
from gesto.cli.main import main
from tests.planning.planning_cases import lognormal, minimum_jerk


def _json_file(tmp_path, profile, name="profile.json"):
    path = tmp_path / name
    path.write_text(json.dumps({"dt": profile.dt, "speed": profile.speed.tolist()}))
    return path


def _csv_file(tmp_path, profile, name="profile.csv"):
    path = tmp_path / name
    t = np.arange(profile.speed.size) * profile.dt
    lines = ["# a recorded hand speed", "time,speed"]
    lines += [f"{a:.9f},{v:.9f}" for a, v in zip(t, profile.speed, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_summary_from_a_json_profile(tmp_path, capsys):
    path = _json_file(tmp_path, lognormal(1.0))
    assert main(["plan", "--profile", str(path), "--robot", "baxter", "--plane", "sagittal"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("baxter, sagittal plane, 0.600 m, mode closest (limited); profile "
                          f"from file {path}")
    for word in ("duration   desired", "peak speed desired", "Pearson", "right_e1",
                 "note: the limits cut the profile between", "timings: path"):
        assert word in out, word


@pytest.mark.parametrize("robot", ["panda", "ur5e"])
def test_the_new_robots_plan_and_validate_from_the_command_line(tmp_path, capsys, robot):
    path = _json_file(tmp_path, minimum_jerk(1.0))
    assert main(["plan", "--profile", str(path), "--robot", robot, "--plane", "oblique",
                 "--mode", "time_optimal", "--validate"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{robot}, oblique plane")
    assert "Pearson planned-executed" in out and "MuJoCo, 1 execution" in out
    # The Panda has jerk limits: a column for them, and the slow-down they cost said.
    assert ("peak jerk/limit" in out) == (robot == "panda")
    assert ("note: then slowed uniformly" in out) == (robot == "panda")


def test_json_output_from_a_csv_profile(tmp_path, capsys):
    path = _csv_file(tmp_path, minimum_jerk(3.0))
    assert main(["plan", "--profile", str(path), "--robot", "icub", "--plane", "oblique",
                 "--mode", "scaled", "--control-rate", "50", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)  # the HTTP answer's document
    assert (data["robot"], data["plane"], data["mode"]) == ("icub", "oblique", "scaled")
    trajectory = data["trajectory"]
    ticks = len(trajectory["time"])
    assert trajectory["format"] == "columnar"
    assert np.allclose(np.diff(trajectory["time"]), 0.02)  # 50 Hz
    assert np.array(trajectory["positions"]).shape == (ticks, len(trajectory["joint_names"]))
    for column in ("velocities", "accelerations"):
        assert len(trajectory[column]) == ticks
    assert len(data["path"]["hand"]) == ticks
    assert data["profile"]["dt"] == pytest.approx(3.0 / 66)
    assert {"pearson", "peak_speed_ratio", "duration_ratio", "joints"} <= set(data["distortion"])
    assert data["status"] in ("unchanged", "limited") and data["time_scale"] >= 1.0
    assert isinstance(data["warnings"], list) and "ik" in data["timings"]


def test_plot(tmp_path, capsys):
    path = _json_file(tmp_path, minimum_jerk(2.0))
    figure = tmp_path / "plan.png"
    assert main(["plan", "--profile", str(path), "--plot", str(figure)]) == 0
    assert f"figure: {figure}" in capsys.readouterr().out
    assert figure.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(("name", "magic"), [("plan.svg", b"<?xml"), ("plan.PDF", b"%PDF")])
def test_plot_writes_the_format_its_suffix_names(tmp_path, capsys, name, magic):
    path = _json_file(tmp_path, minimum_jerk(2.0))
    figure = tmp_path / name
    assert main(["plan", "--profile", str(path), "--plot", str(figure)]) == 0
    assert figure.read_bytes().startswith(magic)


@pytest.mark.parametrize(("name", "words"), [
    ("plan.txt", "it ends in '.txt'; the file name must end in one of .png, .svg, .pdf"),
    ("plan", "it has no suffix; the file name must end in one of .png, .svg, .pdf"),
    ("missing/plan.png", "no folder"),
])
def test_plot_to_a_file_no_figure_fits_is_refused_before_planning(tmp_path, capsys,
                                                                   monkeypatch, name, words):
    def never(*args, **kwargs):
        raise AssertionError("planned before the figure's file name was checked")

    monkeypatch.setattr(planning, "plan", never)
    path = _json_file(tmp_path, minimum_jerk(2.0))
    figure = tmp_path / name
    assert main(["plan", "--profile", str(path), "--plot", str(figure)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"gesto plan: cannot write the figure to {figure}: {words}"), err
    assert not figure.exists()


def test_repetitions_imply_validate(tmp_path, capsys):
    path = _json_file(tmp_path, minimum_jerk(2.0))
    assert main(["plan", "--profile", str(path), "--repetitions", "2"]) == 0
    assert "MuJoCo, 2 executions (median)" in capsys.readouterr().out
    assert main(["plan", "--profile", str(path), "--repetitions", "1", "--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["validation"]["repetitions"]) == 1
    assert main(["plan", "--profile", str(path), "--json"]) == 0  # no --repetitions: none
    assert json.loads(capsys.readouterr().out)["validation"] is None


@pytest.mark.parametrize("value", ["0", "-3", "two"])
def test_repetitions_below_one_are_refused(capsys, value):
    with pytest.raises(SystemExit) as info:
        main(["plan", "--repetitions", value])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "gesto plan: error: argument --repetitions: " in err
    assert ("at least 1 repetition" if value != "two" else "1 or more, got 'two'") in err


def test_repetitions_help_says_they_imply_validate(capsys):
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    assert "implies --validate" in " ".join(capsys.readouterr().out.split())


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--mode", "exact"], "gesto plan: the profile needs joint "),
        (["--length", "3"], "gesto plan: baxter cannot reach the path at arc length s = "),
        (["--control-rate", "5"], "gesto plan: control_rate must be between 10 and 1000 Hz"),
        (["--plane", "transverse"], "gesto plan: "),
    ],
)
def test_domain_errors_exit_2_with_a_message(tmp_path, capsys, arguments, message):
    path = _json_file(tmp_path, lognormal(0.8))
    assert main(["plan", "--profile", str(path), *arguments]) == 2
    assert capsys.readouterr().err.startswith(message)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ('{"dt": 0.05}', 'JSON needs "dt" [s] and "speed" [m/s]'),
        ('{"dt": 0.05, "speed": [0, ', "is not valid JSON"),
        ('{"dt": 0.05, "speed": [0, NaN, 0, 0]}', "speeds must be finite"),
        ("time,speed\n0,0\n0.1,0.2\n0.3,0.0\n", "times must increase in equal steps"),
        ("0,0,1\n0.1,0.2,1\n", "expected 2 columns"),
        ("time,speed\n0,0\n0.1,fast\n", "line 3: ['0.1', 'fast'] is not two numbers"),
        ("time,speed\n", "has 0 samples"),
    ],
)
def test_bad_profile_files(tmp_path, capsys, content, message):
    path = tmp_path / "bad.txt"
    path.write_text(content)
    assert main(["plan", "--profile", str(path)]) == 2
    assert message in capsys.readouterr().err


def test_missing_profile_file(tmp_path, capsys):
    assert main(["plan", "--profile", str(tmp_path / "nope.json")]) == 2
    assert "cannot read profile file" in capsys.readouterr().err


def test_the_cli_modes_are_the_planner_modes():
    assert command.MODES == planning.MODES


@pytest.fixture(scope="module")
def sampler():
    try:
        from gesto.generative import Sampler

        return Sampler.load()
    except Exception as error:  # not there yet: another engineer's part, landing separately
        pytest.skip(f"the generative model is not available yet ({type(error).__name__}: "
                    f"{error}); gesto plan without --profile needs it")


@pytest.mark.parametrize("style", ["careful", "not_careful"])
def test_sampled_from_the_generative_model(sampler, capsys, style):
    assert main(["plan", "--style", style, "--seed", "3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    expected = sampler.sample(style, 1, 3)[0]
    # The document holds the profile as drawn (the planned one is brought to rest and scaled
    # to the path, which the warnings say).
    assert data["profile"]["dt"] == pytest.approx(expected.dt)
    assert data["profile"]["style"] == style
    np.testing.assert_allclose(data["profile"]["speed"], expected.speed, atol=5e-7)
    assert any("brought to rest by linear ramps" in note for note in data["warnings"])


def test_without_the_generative_model_it_says_to_pass_a_profile(capsys, monkeypatch, tmp_path):
    from gesto.generative import sample

    monkeypatch.setattr(sample, "DEFAULT_CHECKPOINT", tmp_path / "missing.pt")
    assert main(["plan", "--style", "careful"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gesto plan: the generative model")
    assert "pass --profile FILE" in err


def test_legible_mode_says_how_the_style_reads(sampler, capsys):
    """Baxter's oblique line loses this not-careful profile's style under closest."""
    arguments = ["plan", "--robot", "baxter", "--plane", "oblique", "--style", "not_careful",
                 "--seed", "1", "--validate", "--repetitions", "2"]
    assert main([*arguments, "--mode", "legible", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    legibility = data["legibility"]
    assert data["mode"] == "legible" and legibility["slow_down"] > 1.0
    assert legibility["reached"] is True and legibility["min_legibility"] == 0.9
    assert legibility["executed"]["classifier"] >= 0.8
    assert main([*arguments, "--mode", "legible"]) == 0
    text = capsys.readouterr().out
    assert "legibility P(not careful) by classifier/style judge: desired" in text
    assert "note: legible: the profile is slowed by" in text
    assert main([*arguments, "--mode", "exact", "--min-legibility", "0.9"]) == 2
    assert "min_legibility applies to modes closest and legible" in capsys.readouterr().err


def test_a_target_and_waypoints_from_a_given_start(tmp_path, capsys):
    from gesto import robots
    robot = robots.get_robot("icub")
    q0 = np.asarray(robot.start_configuration) + 0.01
    start = ",".join(f"{n}={float(v)!r}" for n, v in zip(robot.joint_names, q0, strict=True))
    hand = robot.fk(q0)[:3, 3]
    target = ",".join(f"{v:.6f}" for v in hand + np.array([0.0, 0.1, 0.05]))
    profile = tmp_path / "p.json"
    profile.write_text(json.dumps({"dt": 0.05, "speed": list(np.sin(np.linspace(0, np.pi, 40))
                                                             ** 2)}))
    # iCub's hand is behind its base: the point starts with a minus sign, written as is
    assert target.startswith("-")
    assert main(["plan", "--robot", "icub", "--profile", str(profile), "--start", start,
                 "--target", target, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(data["trajectory"]["positions"][0], q0, atol=1e-9)
    assert data["path"]["orientation"] == "hold" and data["path"]["tilt"] < 1.0
    points = tmp_path / "w.csv"
    points.write_text("# x, y, z\n" + "\n".join(",".join(f"{v:.6f}" for v in hand + d)
                                              for d in ([0.04, 0.05, 0.0], [0.02, 0.1, 0.05])))
    assert main(["plan", "--robot", "icub", "--profile", str(profile), "--waypoints",
                 str(points), "--orientation", "free"]) == 0
    assert "icub, through the waypoints" in capsys.readouterr().out
    assert main(["plan", "--robot", "icub", "--profile", str(profile), "--start",
                 "torso_yaw=0.0", f"--target={target}"]) == 2
    assert "start: joint torso_pitch is missing" in capsys.readouterr().err


def test_a_limit_the_execution_passes_is_printed_and_in_the_json(tmp_path, capsys):
    """Time-optimal on Baxter's sagittal line holds the planned velocity at its limit; the
    simulated servo overshoots it: the summary says so, and --json lists it."""
    path = _json_file(tmp_path, minimum_jerk(2.0))
    arguments = ["plan", "--profile", str(path), "--robot", "baxter", "--plane", "sagittal",
                 "--mode", "time_optimal", "--validate"]
    assert main(arguments) == 0
    out = capsys.readouterr().out
    assert "LIMIT PASSED: " in out and "velocity reaches" in out
    assert "note: in simulation, " in out and "clips or stops" in out
    assert main([*arguments, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    passed = data["validation"]["median"]["limits_exceeded"]
    assert any(item["quantity"] == "velocity" and item["ratio"] > 1 for item in passed)
    assert any(note.startswith("in simulation, ") for note in data["warnings"])
