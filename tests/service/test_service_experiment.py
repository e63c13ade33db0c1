"""The paper's experiment on a reduced grid writes every file with the right columns."""

import csv

from gesto import experiment
from gesto.cli.main import main
from gesto.generative import CarefulnessClassifier, Sampler


def test_reduced_experiment_writes_every_file(model_path, tmp_path):
    result = experiment.run(tmp_path, Sampler.load(model_path),
                            CarefulnessClassifier.load(model_path), repetitions=2, seed=0,
                            planes=["frontal"], profile_names=["ProfileC1", "ProfileNC2"])
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert len(rows) == result["rows"] == 2 * 2 * 2  # robots x profiles x repetitions
    assert tuple(rows[0]) == experiment.COLUMNS
    assert {r["robot"] for r in rows} == {"baxter", "icub"}
    assert {r["profile"] for r in rows} == {"ProfileC1", "ProfileNC2"}
    assert {r["style"] for r in rows} == {"careful", "not_careful"}
    assert {r["repetition"] for r in rows} == {"1", "2"}
    for row in rows:
        assert 0.0 < float(row["legibility"]) <= 1.0
        assert -1.0 <= float(row["pearson"]) <= 1.0
    for name in ("velocity_baxter_careful", "velocity_icub_not_careful", "peaks_baxter",
                 "pearson_icub"):
        path = tmp_path / f"{name}.png"
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    summary = (tmp_path / "summary.md").read_text()
    assert "| baxter | careful | frontal |" in summary and "departures caused by" in summary


def test_experiment_command(model_path, tmp_path, capsys):
    code = main(["experiment", "--out", str(tmp_path), "--profiles", "ProfileX9",
                 "--checkpoint", str(model_path)])
    assert code == 2
    assert "unknown profile 'ProfileX9'" in capsys.readouterr().err
    code = main(["experiment", "--out", str(tmp_path), "--repetitions", "1", "--robots", "icub",
                 "--planes", "sagittal", "--profiles", "ProfileNC1",
                 "--checkpoint", str(model_path)])
    assert code == 0
    assert "1 executions" in capsys.readouterr().out
    assert len(list(csv.DictReader((tmp_path / "results.csv").open()))) == 1
    code = main(["experiment", "--out", str(tmp_path), "--repetitions", "1", "--robots", "icub",
                 "--planes", "sagittal", "--profiles", "ProfileNC1", "--mode", "closest",
                 "legible", "--checkpoint", str(model_path)])
    assert code == 0
    out = capsys.readouterr().out
    assert "2 executions" in out and "legibility.png" in out
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert [r["mode"] for r in rows] == ["closest", "legible"]
    assert all(r["legibility_style_judge"] for r in rows)  # the CLI passes the second judge


def test_the_new_robots_run_the_experiment_with_figures_and_summary(model_path, tmp_path,
                                                                    capsys):
    code = main(["experiment", "--out", str(tmp_path), "--repetitions", "1", "--robots",
                 "panda,ur5e", "--planes", "oblique", "--profiles", "ProfileC1", "ProfileNC1",
                 "--checkpoint", str(model_path)])
    assert code == 0
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert {r["robot"] for r in rows} == {"panda", "ur5e"} and len(rows) == 4
    for row in rows:
        assert 0.9 < float(row["pearson"]) <= 1.0
    for name in ("velocity_panda_careful", "velocity_ur5e_not_careful", "peaks_panda",
                 "pearson_ur5e"):
        assert (tmp_path / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    summary = (tmp_path / "summary.md").read_text()
    assert "| panda | careful | oblique |" in summary and "not in the paper" in summary
    assert "none of its findings concerns these robots" in summary
    code = main(["experiment", "--out", str(tmp_path), "--robots", "r2d2",
                 "--checkpoint", str(model_path)])
    assert code == 2 and "unknown robot 'r2d2'" in capsys.readouterr().err


def test_modes_side_by_side(model_path, tmp_path):
    from gesto.generative.style_judge import StyleJudge

    experiment.run(tmp_path, Sampler.load(model_path), CarefulnessClassifier.load(model_path),
                   repetitions=2, seed=0, robot_names=["baxter"], planes=["oblique"],
                   profile_names=["ProfileNC1"], modes=("closest", "legible"),
                   judge=StyleJudge.shipped())
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    by_mode = {m: [r for r in rows if r["mode"] == m] for m in ("closest", "legible")}
    assert [len(v) for v in by_mode.values()] == [2, 2]
    # The same perturbed robots in both modes; only legible slows the profile down.
    assert [r["seed"] for r in by_mode["closest"]] == [r["seed"] for r in by_mode["legible"]]
    assert {r["slow_down"] for r in by_mode["closest"]} == {"1"}
    assert float(by_mode["legible"][0]["slow_down"]) > 1.0
    for row in rows:
        for column in ("legibility", "legibility_style_judge", "desired_legibility",
                       "planned_legibility_style_judge"):
            assert 0.0 <= float(row[column]) <= 1.0, column
    summary = (tmp_path / "summary.md").read_text()
    assert "## Legibility: `closest` against `legible`" in summary
    line = next(x for x in summary.splitlines() if x.startswith("| baxter | oblique | not_careful"))
    assert line.split(" | ")[-2] == "yes"
    assert (tmp_path / "legibility.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
