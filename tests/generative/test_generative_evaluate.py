"""The baselines, ``evaluate`` on a tiny dataset, ``write_report`` and ``gesto evaluate``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gesto.cli.main import main
from gesto.generative import evaluate as E
from gesto.generative import judges as J
from gesto.generative.baselines import MinimumJerkBells, Replay, Synthesizer, minimum_jerk
from gesto.generative.dataset import Dataset, write_dataset
from gesto.generative.synthesize import synthesize_dataset

DT = 1 / 22
TINY = J.JudgeConfig(
    gru=J.GRUConfig(hidden=8, max_epochs=6, patience=3, batch_size=32, learning_rate=1e-2),
    trees=J.TreesConfig(max_iter=40, min_samples_leaf=5),
)
"""Small judges: the trees still see what they must, the GRU is only exercised."""
PLUMBING = J.JudgeConfig(
    gru=J.GRUConfig(hidden=4, max_epochs=2, batch_size=64), trees=J.TreesConfig(max_iter=20)
)
"""Smallest judges, for the tests of the report's files and the command line."""
COUNTS = {"train": 40, "validation": 20, "test": 20}
"""Movements per style and split of the tiny dataset."""


@pytest.fixture(scope="module")
def tiny():
    """A tiny stand-in (synthesized with another seed) and its split ids."""
    movements = synthesize_dataset(seed=5)
    ids: dict[str, list[str]] = {part: [] for part in COUNTS}
    kept = []
    for style in ("not_careful", "careful"):
        of_style = [m for m in movements if m.style == style]
        start = 0
        for part, count in COUNTS.items():
            ids[part] += [m.movement_id for m in of_style[start : start + count]]
            kept += of_style[start : start + count]
            start += count
    return Dataset("tiny.csv", "0" * 64, tuple(kept), DT), ids


class BellModel:
    """A stand-in model with a carefulness: noisy minimum-jerk bells, slower and longer
    as c grows."""

    def __init__(self, info: dict | None = None) -> None:
        self.dt = DT
        self.info = info or {}

    def sample_arrays(self, carefulness: float, n: int, seed: int):
        rng = np.random.default_rng(seed)
        series = []
        for _ in range(n):
            duration = rng.uniform(0.9, 1.3) + 0.5 * carefulness
            bell = minimum_jerk(duration, rng.uniform(0.6, 0.8) - 0.2 * carefulness, DT)
            series.append(np.abs(bell + rng.normal(0, 0.005, bell.size)))
        speed = np.zeros((n, max(s.size for s in series)))
        for row, s in zip(speed, series, strict=True):
            row[: s.size] = s
        return speed, np.array([s.size for s in series])


def test_replay_draws_training_movements_of_the_style(tiny):
    dataset, ids = tiny
    replay = Replay(dataset, ids["train"], DT)
    speed, lengths = replay.sample_arrays(1, 30, seed=3)
    assert speed.shape[0] == lengths.shape[0] == 30 and replay.dt == DT
    assert not replay.supports_carefulness
    careful = {
        m.resampled(DT).tobytes() for m in dataset.subset(ids["train"]) if m.style == "careful"
    }
    assert all(row[:n].tobytes() in careful for row, n in zip(speed, lengths, strict=True))
    assert np.all(speed[np.arange(speed.shape[1])[None, :] >= lengths[:, None]] == 0.0)
    again, _ = replay.sample_arrays(1, 30, seed=3)
    other, _ = replay.sample_arrays(1, 30, seed=4)
    assert np.array_equal(speed, again) and not np.array_equal(speed, other)
    with pytest.raises(ValueError, match="only 0 and 1"):
        replay.sample_arrays(0.5, 3, seed=0)


def test_minimum_jerk_bells_keep_real_durations_and_peaks(tiny):
    dataset, ids = tiny
    bells = MinimumJerkBells(dataset, ids["train"], DT)
    speed, lengths = bells.sample_arrays(0, 20, seed=1)
    real = [m.resampled(DT) for m in dataset.subset(ids["train"]) if m.style == "not_careful"]
    for row, n in zip(speed, lengths, strict=True):
        # A real movement of that length whose peak the bell reaches between its samples.
        assert any(s.size == n and 0.95 * s.max() <= row.max() <= s.max() + 1e-12 for s in real)
        assert row[0] == 0.0 and row[n - 1] == pytest.approx(0.0, abs=1e-12)
        assert J.speed_peaks(row[:n]) == 1


def test_synthesizer_draws_are_fresh_and_independent():
    synthesizer = Synthesizer(seed=99)
    a, a_lengths = synthesizer.sample_arrays(1, 50, seed=0)
    b, b_lengths = synthesizer.sample_arrays(1, 50, seed=1)
    assert a.shape[0] == 50 and synthesizer.dt == DT
    rows = {row[:n].tobytes() for row, n in zip(a, a_lengths, strict=True)}
    assert len(rows) == 50  # without replacement
    assert not rows & {row[:n].tobytes() for row, n in zip(b, b_lengths, strict=True)}
    assert np.array_equal(a, synthesizer.sample_arrays(1, 50, seed=0)[0])


@pytest.fixture(scope="module")
def tiny_report(tiny):
    dataset, ids = tiny
    generators = {
        "replay": Replay(dataset, ids["train"], DT),
        "minimum_jerk": MinimumJerkBells(dataset, ids["train"], DT),
    }
    return E.evaluate(generators, dataset, ids, "validation", 0, (0,), TINY, progress=False)


def test_evaluate_tells_replay_from_minimum_jerk(tiny_report):
    replay = tiny_report["generators"]["replay"]
    bells = tiny_report["generators"]["minimum_jerk"]
    assert replay["discriminative"]["worst"] < bells["discriminative"]["worst"]
    assert replay["discriminative"]["trees"]["mean"] <= 0.2
    # Perfectly smooth bells starting at zero speed: the trees see it at once.
    assert bells["discriminative"]["trees"]["mean"] >= 0.4
    assert bells["values"]["ks_max"] == 1.0  # log dimensionless jerk, time to peak
    # Replay is all copies; the bells are copies of nothing.
    assert replay["novelty"]["ratio"] == 0.0 and replay["novelty"]["near_copy_share"] == 1.0
    assert bells["novelty"]["near_copy_share"] == 0.0
    assert replay["targets_met"]["novelty_ratio"] is False
    for metrics in (replay, bells):
        assert metrics["carefulness_sweep"] is None
        assert metrics["targets_met"]["carefulness_monotone"] is None
        assert set(metrics["targets_met"]) == set(E.TARGETS)
        assert set(metrics["style"]) == set(J.STYLE_JUDGES)
    # Replayed movements carry their style as well as held-out real ones do.
    for judge in ("trees", "logistic"):
        style = replay["style"][judge]
        assert style["fidelity"]["mean"] >= style["reference"]["mean"] - 0.1


def test_evaluate_report_is_json_with_protocol_and_reference(tiny_report):
    text = json.dumps(tiny_report)
    assert "NaN" not in text
    protocol = tiny_report["protocol"]
    assert protocol["split"] == "validation" and protocol["judge_seeds"] == [0]
    assert protocol["counts"] == {
        "train": {"not_careful": 40, "careful": 40},
        "split": {"not_careful": 20, "careful": 20},
    }
    assert set(tiny_report["reference"]["ks"]["careful"]) == set(E.KS_FEATURES)
    table = E.markdown_table(tiny_report)
    assert "| metric | replay | minimum_jerk | real (split vs train) | target |" in table
    assert "discriminative, worst judge" in table


def test_evaluate_rejects_bad_splits(tiny):
    dataset, ids = tiny
    generators = {"replay": Replay(dataset, ids["train"], DT)}
    without_validation = {"train": ids["train"], "test": ids["test"]}
    with pytest.raises(E.EvaluationError, match="no validation split"):
        E.evaluate(generators, dataset, without_validation, "validation", progress=False)
    overlapping = {"train": ids["train"], "test": ids["train"][:5] + ids["test"]}
    with pytest.raises(E.EvaluationError, match="in both train and test"):
        E.evaluate(generators, dataset, overlapping, "test", progress=False)
    assert E.split_ids_from_info({"dataset": {"train_ids": ["a"], "test_ids": ["b"]}}) == {
        "train": ["a"],
        "test": ["b"],
    }


def test_carefulness_sweep_of_a_model():
    sweep = E.carefulness_sweep(BellModel(), n=50, seed=0)
    assert sweep["carefulness"] == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert np.all(np.diff(sweep["peak_speed_median"]) < 0)
    assert np.all(np.diff(sweep["duration_median"]) > 0)
    real = np.zeros((4, len(J.KINEMATIC_FEATURES)))
    real[:, 0] = [0.8, 0.8, 0.5, 0.5]  # careful slower
    real[:, 1] = [1.0, 1.0, 1.5, 1.5]  # and longer
    assert E.sweep_monotone(sweep, real, np.array([0, 0, 1, 1]))
    assert not E.sweep_monotone(sweep, real, np.array([1, 1, 0, 0]))


@pytest.fixture(scope="module")
def written(tiny, tmp_path_factory):
    """write_report of the stand-in model with the baselines, from a dataset file."""
    dataset, ids = tiny
    folder = tmp_path_factory.mktemp("evaluate")
    data = folder / "tiny.csv"
    write_dataset(data, dataset.movements)
    model = BellModel({"dataset": {f"{part}_ids": v for part, v in ids.items()}})
    out = folder / "report"
    report = E.write_report(
        out,
        data=data,
        split="test",
        generators={"stub": model},
        judge_seeds=(0,),
        config=PLUMBING,
        sweep_samples=50,
        progress=False,
    )
    return out, report


def test_write_report_writes_the_report_and_figures(written):
    out, report = written
    assert list(report["generators"]) == ["stub", "replay", "minimum_jerk", "synthesizer"]
    assert json.loads((out / "report.json").read_text()) == report
    assert (
        "| metric | stub | replay | minimum_jerk | synthesizer |" in (out / "report.md").read_text()
    )
    assert json.loads((out / "timing.json").read_text())["total"] > 0
    assert report["protocol"]["split"] == "test" and report["warnings"] == []
    assert set(report["figures"]) == {
        "profiles.png",
        "pca.png",
        "distributions.png",
        "judges.png",
        "carefulness.png",
    }  # no losses.png: the stub has no training losses
    for name in report["figures"]:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    stub = report["generators"]["stub"]
    assert stub["carefulness_monotone"] is True and stub["targets_met"]["carefulness_monotone"]
    # The stub's bells are too smooth: caught, as the minimum-jerk baseline is.
    assert (
        stub["discriminative"]["worst"] > report["generators"]["replay"]["discriminative"]["worst"]
    )


def test_cli_evaluate_quick(written, tmp_path, monkeypatch, capsys):
    _, report = written
    calls = []

    def fake_write_report(out_dir, checkpoint, data, **kwargs):
        calls.append((out_dir, checkpoint, data, kwargs))
        return report

    monkeypatch.setattr(E, "write_report", fake_write_report)
    argv = ["evaluate", "--out", str(tmp_path), "--checkpoint", "ck.pt", "--quick", "--quiet"]
    assert main([*argv, "--split", "validation", "--seed", "4"]) == 0
    out_dir, checkpoint, data, kwargs = calls[-1]
    assert (out_dir, str(checkpoint), data) == (tmp_path, "ck.pt", None)
    assert kwargs["split"] == "validation" and kwargs["seed"] == 4
    assert kwargs["judge_seeds"] == (0,) and kwargs["config"] == J.JudgeConfig.quick()
    assert kwargs["progress"] is False
    printed = capsys.readouterr().out
    assert "| metric | stub |" in printed and "judges.png" in printed and "evaluated in" in printed

    assert main(["evaluate", "--out", str(tmp_path), "--judge-seeds", "2"]) == 0
    assert calls[-1][3]["judge_seeds"] == (0, 1) and calls[-1][3]["config"] is None
    assert calls[-1][3]["split"] == "test"
