"""The gesto dataset / train / sample commands, through ``gesto.cli.main`` (``gesto
evaluate``: tests/generative/test_generative_evaluate.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gesto.cli.main import main
from gesto.generative import Sampler
from gesto.generative.dataset import load_dataset, write_dataset


@pytest.fixture(scope="module")
def tiny_data(tmp_path_factory):
    full = load_dataset()
    ids = [m.movement_id for m in full if m.style == "careful"][:12]
    ids += [m.movement_id for m in full if m.style == "not_careful"][:12]
    path = tmp_path_factory.mktemp("data") / "tiny.csv"
    write_dataset(path, full.subset(ids).movements)
    return path


def test_dataset_command_writes_the_stand_in(tmp_path, capsys):
    out = tmp_path / "human.csv.gz"
    assert main(["dataset", "--out", str(out), "--seed", "4"]) == 0
    assert "1001 movements at 22 Hz" in capsys.readouterr().out
    dataset = load_dataset(out)
    assert len(dataset) == 1001 and dataset.counts()[("careful", "light")] == 254


def test_sample_json(capsys):
    assert main(["sample", "--style", "careful", "-n", "3", "--seed", "0", "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert document["dt"] == pytest.approx(1 / 22) and document["style"] == "careful"
    assert len(document["profiles"]) == 3
    expected = Sampler.load().sample("careful", 3, seed=0)
    for listed, profile in zip(document["profiles"], expected, strict=True):
        np.testing.assert_allclose(listed, profile.speed, atol=1e-6)


def test_sample_gives_the_services_profile_at_any_thread_count():
    """``gesto sample`` runs torch with the service's one thread per kernel whatever the
    machine's default: at two threads, float32 rounding moves seed 2's not-careful profile
    in its sixth decimal (a real process, without the test session's OMP_NUM_THREADS)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    env = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "MKL_NUM_THREADS")}
    argv = ["sample", "--style", "not_careful", "-n", "1", "--seed", "2", "--json"]
    done = subprocess.run([sys.executable, "-m", "gesto.cli", *argv], env=env, check=True,
                          capture_output=True, text=True, cwd=Path(__file__).parents[2])
    listed = json.loads(done.stdout)["profiles"][0]
    # This session runs one thread (tests/conftest.py), as the service does.
    expected = [round(float(v), 6) for v in Sampler.load().sample("not_careful", 1, 2)[0].speed]
    assert listed == expected


def test_sample_with_carefulness_and_as_a_table(capsys):
    assert main(["sample", "--carefulness", "0.3", "-n", "2", "--seed", "1"]) == 0
    out = capsys.readouterr().out
    assert "2 not_careful profile(s), carefulness 0.3" in out
    assert len(out.strip().splitlines()) == 4  # title, header, two rows


@pytest.mark.parametrize(
    ("argv", "text"),
    [
        (["sample", "-n", "2"], "give --style"),
        (["sample", "--carefulness", "1.5"], "carefulness 1.5"),
        (["sample", "--style", "careful", "-n", "0"], "n 0"),
        (["sample", "--style", "careful", "--checkpoint", "/nonexistent/ck.pt"], "no such file"),
    ],
)
def test_sample_errors_exit_2_with_a_message(argv, text, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("gesto sample: ") and text in err


def test_train_then_sample(tmp_path, tiny_data, capsys):
    checkpoint = tmp_path / "tiny.pt"
    argv = [
        "train",
        "--model",
        "cgan",
        "--data",
        str(tiny_data),
        "--out",
        str(checkpoint),
        "--ae-epochs",
        "3",
        "--gan-epochs",
        "2",
        "--batch-size",
        "8",
        "--quiet",
    ]
    assert main(argv) == 0
    assert f"wrote {checkpoint}" in capsys.readouterr().out
    assert len(Sampler.load(checkpoint).info["losses"]["generator_l2"]) == 2

    assert (
        main(["sample", "--style", "not_careful", "--checkpoint", str(checkpoint), "--json"]) == 0
    )
    assert len(json.loads(capsys.readouterr().out)["profiles"]) == 1


def test_train_rejects_a_broken_dataset(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("movement_id,participant,style,weight,time,speed\nm,p,hasty,light,0,0\n")
    assert main(["train", "--data", str(bad), "--out", str(tmp_path / "x.pt"), "--quiet"]) == 2
    assert "gesto train: " in capsys.readouterr().err
    assert not (tmp_path / "x.pt").exists()
