"""The command line's names and values: a misspelt robot or plane is refused at once (from the
spec files, before any model loads) with the closest names; names match in any case; an
option's value may be a negative number as written."""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from gesto.cli.main import GestoParser, build_parser, join_negative_values, main
from gesto.robots.spec import SPEC_DIR

GESTO = Path(sys.executable).parent / "gesto"
QUICK = 2.0  # [s] a refusal that loads no model takes well under this


def _gesto(*arguments: str, cwd: Path | None = None) -> tuple[subprocess.CompletedProcess,
                                                              float]:
    started = time.perf_counter()
    done = subprocess.run([str(GESTO), *arguments], capture_output=True, text=True, timeout=60,
                          cwd=cwd, env={**os.environ, "GESTO_ROBOTS_DIR": ""})
    return done, time.perf_counter() - started


@pytest.mark.parametrize(("arguments", "words"), [
    (["plan", "--robot", "baxtr"], ["unknown robot 'baxtr' (did you mean 'baxter'?)",
                                    "known robots: baxter, icub, panda, ur5e"]),
    (["plan", "--plane", "frontl"], ["unknown plane 'frontl' for robot 'baxter' (did you mean "
                                     "'frontal'?)", "known planes: frontal, sagittal, oblique"]),
    (["plan", "--robot", "Icub", "--plane", "sagitall"], ["for robot 'icub'",
                                                          "did you mean 'sagittal'?"]),
    (["experiment", "--out", "unused", "--robots", "baxter,icb"], ["did you mean 'icub'?"]),
    (["experiment", "--out", "unused", "--planes", "frontal", "obliqe"],
     ["did you mean 'oblique'?"]),
    (["reach", "pandaa"], ["did you mean 'panda'?"]),
])
def test_a_misspelt_name_exits_2_at_once_with_the_closest_names(tmp_path, arguments, words):
    done, seconds = _gesto(*arguments, cwd=tmp_path)
    assert not (tmp_path / "unused").exists()
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith(f"gesto {arguments[0]}: unknown "), done.stderr
    for word in words:
        assert word in done.stderr
    assert seconds < QUICK, f"{' '.join(arguments)} took {seconds:.2f} s to refuse"


def test_gesto_plan_robot_baxtr_fails_in_under_two_seconds():
    done, seconds = _gesto("plan", "--robot", "baxtr")
    assert done.returncode == 2
    assert "'baxter'" in done.stderr
    assert seconds < QUICK, f"took {seconds:.2f} s"
    print(f"gesto plan --robot baxtr: exit 2 in {seconds:.2f} s")


def test_a_user_spec_name_is_suggested_too(tmp_path):
    data = yaml.safe_load((SPEC_DIR / "baxter.yaml").read_text())
    data["name"] = "left_baxter"
    (tmp_path / "left_baxter.yaml").write_text(yaml.safe_dump(data))
    done, seconds = _gesto("plan", "--robot", "left_baxtr", "--robots-dir", str(tmp_path))
    assert done.returncode == 2
    assert "did you mean 'left_baxter'" in done.stderr and "left_baxter, panda" in done.stderr
    assert seconds < QUICK


def _profile(tmp_path) -> Path:
    path = tmp_path / "profile.json"
    speed = [0.0, 0.1, 0.3, 0.5, 0.6, 0.5, 0.3, 0.1, 0.0]
    path.write_text(f'{{"dt": 0.1, "speed": {speed}}}')
    return path


def test_names_in_another_case_are_the_robot_and_plane(tmp_path, capsys):
    assert main(["plan", "--profile", str(_profile(tmp_path)), "--robot", "Baxter",
                 "--plane", "SAGITTAL", "--mode", "time_optimal"]) == 0
    assert capsys.readouterr().out.startswith("baxter, sagittal plane, 0.600 m")


def test_a_negative_target_parses_as_written():
    parser = build_parser()
    for argv, expected in [(["plan", "--target", "-0.3,0.2,0.1"], [-0.3, 0.2, 0.1]),
                           (["plan", "--target=-0.3,0.2,0.1"], [-0.3, 0.2, 0.1]),
                           (["plan", "--tar", "-0.3,0.2,0.1"], [-0.3, 0.2, 0.1]),
                           (["--robots-dir", "d", "plan", "--target", "-3e-1,-2E-1,.1"],
                            [-0.3, -0.2, 0.1])]:
        assert parser.parse_args(argv).target == pytest.approx(expected), argv
    args = parser.parse_args(["plan", "--seed", "-1", "--length", "-0.5", "--start",
                              "right_s0=-0.1,right_s1=0.2"])
    assert (args.seed, args.length, args.start) == (-1, -0.5, {"right_s0": -0.1,
                                                              "right_s1": 0.2})


def test_a_negative_seed_reaches_the_seeds_own_check(capsys):
    assert main(["sample", "--style", "careful", "--seed", "-1"]) == 2
    assert "seed -1 is outside" in capsys.readouterr().err
    assert main(["sample", "--style", "careful", "-n", "-2"]) == 2
    assert "gesto sample: " in capsys.readouterr().err


def _commands(parser: argparse.ArgumentParser):
    """Every (sub-)command parser under ``parser``, with its words."""
    stack = [((), parser)]
    while stack:
        words, current = stack.pop()
        yield words, current
        for name, child in current.commands.items():
            stack.append(((*words, name), child))


def test_every_option_of_every_command_takes_a_negative_value():
    """No option that takes a value answers "expected one argument" to ``-1`` or ``-1,2``: the
    value reaches the option's own type and checks (which may refuse it, in words of their
    own)."""
    checked = 0
    for words, parser in _commands(build_parser()):
        assert isinstance(parser, GestoParser)
        for option in sorted(parser.value_options):
            for value in ("-1", "-1,2"):
                stderr = io.StringIO()
                with contextlib.redirect_stderr(stderr), contextlib.suppress(SystemExit):
                    build_parser().parse_args([*words, option, value])
                assert "expected one argument" not in stderr.getvalue(), (words, option)
                checked += 1
    assert checked > 60  # plan, sample, train, evaluate, experiment, reach, serve, ...


def test_join_negative_values():
    values, flags = {"--target", "--seed", "-n"}, {"--json", "--validate"}
    assert join_negative_values(["--target", "-0.3,0.2,0.1", "--seed", "-1", "-n", "-2"],
                                values, flags) == ["--target=-0.3,0.2,0.1", "--seed=-1",
                                                   "-n=-2"]
    # A flag takes no value, a word is no number, and nothing after "--" changes.
    assert join_negative_values(["--json", "-1"], values, flags) == ["--json", "-1"]
    assert join_negative_values(["--target", "-x"], values, flags) == ["--target", "-x"]
    assert join_negative_values(["--", "--seed", "-1"], values, flags) == ["--", "--seed", "-1"]
    # An unambiguous abbreviation stands for its option; an ambiguous one is left to argparse.
    assert join_negative_values(["--tar", "-1,2,3"], values, flags) == ["--tar=-1,2,3"]
    assert join_negative_values(["--s", "-1"], {"--seed", "--start"}) == ["--s", "-1"]
    for number in ("-1", "-.5", "-1.", "-2e-3", "-1E+2", "-inf", "-nan", "-1, 2,-3"):
        assert join_negative_values(["--seed", number], values) == [f"--seed={number}"]
