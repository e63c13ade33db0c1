"""Held-out evaluation of speed-profile generators, the model and its baselines side by side.

Protocol. The real movements are split into *train* (what the model learned from),
*validation* (for choosing models and recipes) and *test* (scored once per configuration
and reported); the checkpoint stores the ids. For each generator, two independent synthetic
draws are made, per style:

* the *fit* draw, as many movements as the real *train* movements of that style;
* the *score* draw, as many as the real movements of the chosen *split* (validation or test).

Every judge (``generative.judges``) is fitted on real *train* movements and/or the fit draw
and scored on the real *split* movements and/or the score draw, never on what it was
fitted on. Every metric below is computed by the same code for every generator:

* ``discriminative``: GRU and gradient-boosted trees, one per judge seed, tell real train
  from the fit draw and are scored on real split against the score draw (balanced):
  ``|accuracy - 0.5|``, mean and std over seeds per judge, and the worst judge's mean.
* ``style``: per style judge (GRU, trees, logistic regression) trained on real train:
  ``fidelity``, its accuracy on the score draw (labelled with the style asked for);
  ``reference``, its accuracy on the real split (TRTR); ``tstr``, the same kind of judge
  trained on the fit draw and scored on the real split; ``tstr_gap`` = reference - tstr.
* ``ks``: per style, two-sample Kolmogorov-Smirnov statistics of peak speed, duration,
  time-to-peak fraction and log dimensionless jerk, every real movement (train and split,
  ~400 per style) against a third draw of ``DISTRIBUTION_SAMPLES`` per style; and
  ``ks_split_only``, the real split against the two judges' draws (noisier: see below).
* ``spread``: per style, the standard deviation of peak speed and of duration, that third
  draw over every real movement.
* ``novelty``: median Euclidean nearest-neighbour distance of zero-padded series [m/s]
  from both draws to real train, over the same from the real split to real train; and
  ``near_copies``: the share of synthetic series closer to a train movement than the
  ``NEAR_COPY_PERCENTILE``-th percentile of the split-to-train distances (real held-out
  movements: that percentile's share by construction).
* ``carefulness_sweep``: median peak speed and duration at c = 0, .25, .5, .75, 1 (the
  same seed at every c), for generators that take a fractional carefulness (those without
  ``supports_carefulness = False``); they must move monotonically from the not-careful to
  the careful real medians.

The reference column of the report is real against real (train against split): the noise
floor of a comparison with ~100 held-out movements per style. It reaches KS 0.14 and a
spread ratio of 1.19 on the shipped data, which is why ``ks`` and ``spread`` compare with
every real movement instead (with ~400 real and 2000 synthetic per style a perfect model's
largest KS statistic over the eight is about 0.08; the ``replay`` baseline shows it).
Targets are in ``TARGETS``; ``targets_met`` holds one verdict per target and generator.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict
from pathlib import Path

import numpy as np

from gesto.generative import judges as J
from gesto.generative.dataset import Dataset
from gesto.generative.errors import GenerativeError
from gesto.generative.profile import STYLES
from gesto.generative.splits import PARTS

SPLITS = ("validation", "test")
KS_FEATURES = ("peak_speed", "duration", "time_to_peak_fraction", "log_dimensionless_jerk")
SPREAD_FEATURES = ("peak_speed", "duration")
SWEEP_GRID = (0.0, 0.25, 0.5, 0.75, 1.0)
DISTRIBUTION_SAMPLES = 2000
"""Synthetic movements per style drawn for the KS statistics and spreads."""
NEAR_COPY_PERCENTILE = 5.0
"""A synthetic series is a near copy when it is closer to a training movement than this
percentile of the held-out real movements' distances to their nearest training movement.
(The 5th rather than the 1st: with 100 to 200 held-out movements the 1st percentile is one
or two distances and too noisy a threshold.)"""
LOSS_KEYS = (
    "autoencoder",
    "discriminator",
    "generator_adversarial",
    "generator_l2",
    "selection_epochs",
    "selection_scores",
)
"""The training-loss series ``figures.losses`` draws; checkpoints without them get no
``losses.png``."""

TARGETS: dict[str, tuple[str, object, str]] = {
    "discriminative_worst": ("<=", 0.15, "discriminative score of the worst judge"),
    "style_fidelity_min": (">=", 0.95, "style fidelity of the worst style judge"),
    "tstr_gap_max": ("<=", 0.05, "TSTR gap of the worst style judge"),
    "ks_max": ("<=", 0.1, "largest KS statistic over styles and features"),
    "spread_ratio_worst": ("in", (0.9, 1.1), "std ratio synthetic/real farthest from 1"),
    "novelty_ratio": ("in", (0.8, 1.2), "median NN distance synthetic/held-out real"),
    "near_copy_share": ("<=", 2 * NEAR_COPY_PERCENTILE / 100, "share of near copies"),
    "carefulness_monotone": ("is", True, "sweep medians monotone between the styles"),
}
"""Per metric: (operator, bound, what it is). ``in`` bounds are closed intervals;
``near_copy_share``'s bound is twice the share real held-out movements have by definition."""


class EvaluationError(GenerativeError):
    """The evaluation cannot run as asked: a split that the checkpoint lacks, overlapping
    splits, generators with different sample periods."""


# --------------------------------------------------------------------------- inputs


def split_ids_from_info(info: Mapping) -> dict[str, list[str]]:
    """The ``train`` / ``validation`` / ``test`` ids a checkpoint's ``info["dataset"]``
    stores (``validation`` absent when the checkpoint has none)."""
    stored = info["dataset"]
    return {part: list(stored[f"{part}_ids"]) for part in PARTS if f"{part}_ids" in stored}


def _resolve_split(split_ids: Mapping[str, Sequence[str]], split: str) -> tuple[list, list]:
    """(train ids, ids of ``split``), checked: the split exists and shares no id with train."""
    if split not in SPLITS:
        raise EvaluationError(f"split {split!r}: expected one of {', '.join(SPLITS)}")
    if "train" not in split_ids:
        raise EvaluationError("the split ids have no 'train' entry")
    if not split_ids.get(split):
        raise EvaluationError(
            f"no {split} split: the checkpoint stores no {split}_ids "
            f"(it has {', '.join(sorted(split_ids))}); evaluate on another split or pass "
            "split ids explicitly"
        )
    train, held_out = list(split_ids["train"]), list(split_ids[split])
    shared = set(train) & set(held_out)
    if shared:
        raise EvaluationError(
            f"{len(shared)} movement(s) are in both train and {split}, e.g. {min(shared)!r}"
        )
    return train, held_out


def _common_dt(generators: Mapping[str, object]) -> float:
    """The generators' shared sample period [s]."""
    periods = {name: float(g.dt) for name, g in generators.items()}
    first = next(iter(periods.values()))
    if any(abs(p - first) > 1e-9 * first for p in periods.values()):
        raise EvaluationError(f"generators sample at different periods: {periods}")
    return first


def draw_seed(seed: int, purpose: str, style_index: int) -> int:
    """A 32-bit seed for one synthetic draw, independent across (seed, purpose, style)."""
    code = {"fit": 0, "score": 1, "sweep": 2, "distribution": 3}[purpose]
    return int(np.random.SeedSequence([seed, code, style_index]).generate_state(1)[0])


def draw(
    generator, counts: Mapping[str, int], seed: int, purpose: str
) -> tuple[list[np.ndarray], np.ndarray]:
    """``counts[style]`` samples of each style (carefulness 0 and 1) from ``generator``:
    (series, labels (N,) with 1 careful)."""
    series: list[np.ndarray] = []
    labels: list[int] = []
    for index, style in enumerate(STYLES):
        if counts[style] == 0:
            continue
        speed, lengths = generator.sample_arrays(
            float(index), counts[style], draw_seed(seed, purpose, index)
        )
        series += J.unpad(speed, lengths)
        labels += [index] * counts[style]
    return series, np.array(labels, dtype=int)


def _real(dataset: Dataset, ids: Sequence[str], dt: float) -> tuple[list[np.ndarray], np.ndarray]:
    """Real movements with ``ids`` resampled to ``dt``, and their labels (1 careful)."""
    movements = dataset.subset(list(ids))
    series = [m.resampled(dt) for m in movements]
    return series, np.array([STYLES.index(m.style) for m in movements], dtype=int)


def _counts(labels: np.ndarray) -> dict[str, int]:
    return {style: int(np.sum(labels == i)) for i, style in enumerate(STYLES)}


# --------------------------------------------------------------------------- judge tasks


def _real_style_task(
    name, seed, real_fit, real_fit_labels, real_score, real_score_labels, fakes, dt, config
):
    """A style judge fitted on real train: (its accuracy on the real split, {generator:
    its accuracy on that generator's score draw})."""
    judge = J.make_judge(name, dt, seed, config).fit(real_fit, real_fit_labels)
    reference = judge.score(real_score, real_score_labels)
    return reference, {g: judge.score(series, labels) for g, (series, labels) in fakes.items()}


def _judge_tasks(real, draws, seeds, dt, config) -> list[tuple[tuple, Callable, tuple]]:
    """Every judge fit of the evaluation as (key, function, arguments); GRU fits first,
    the longest, so that parallel workers finish together."""
    (train, y_train), (split, y_split) = real["train"], real["split"]
    tasks = []
    scored = {g: d["score"] for g, d in draws.items()}
    for judge in J.STYLE_JUDGES:
        for s in J.seeds_of(judge, seeds):
            args = (judge, s, train, y_train, split, y_split, scored, dt, config)
            tasks.append((("style", judge, s), _real_style_task, args))
    for g, d in draws.items():
        for judge in J.DISCRIMINATIVE_JUDGES:
            for s in seeds:
                args = (judge, s, train, d["fit"][0], split, d["score"][0], dt, config)
                tasks.append((("discriminative", g, judge, s), J.discriminative_score, args))
        for judge in J.STYLE_JUDGES:
            for s in J.seeds_of(judge, seeds):
                args = (judge, s, *d["fit"], split, y_split, dt, config)
                tasks.append((("tstr", g, judge, s), J.tstr_accuracy, args))
    return sorted(tasks, key=lambda task: task[0][-2] != "gru")


def _run_tasks(tasks, jobs: int, progress: bool) -> dict:
    """Results by key. Each fit is deterministic and self-contained, so ``jobs`` (worker
    processes) changes the wall time only, never a result."""
    from tqdm import tqdm

    bar = tqdm(total=len(tasks), desc="judges", unit="fit", disable=not progress)
    if jobs == 1:
        results = (function(*args) for _, function, args in tasks)
    else:
        from joblib import Parallel, delayed

        results = Parallel(n_jobs=jobs, return_as="generator")(
            delayed(function)(*args) for _, function, args in tasks
        )
    out = {}
    for (key, _, _), result in zip(tasks, results, strict=True):
        out[key] = result
        bar.update()
    bar.close()
    return out


def _assemble_judges(results: dict, generators: Sequence[str], seeds) -> dict[str, dict]:
    """Per generator, the ``discriminative`` and ``style`` blocks from the task results."""
    out: dict[str, dict] = {}
    for g in generators:
        discriminative = J.summarize_discriminative(
            {
                judge: [results["discriminative", g, judge, s] for s in seeds]
                for judge in J.DISCRIMINATIVE_JUDGES
            }
        )
        style = {}
        for judge in J.STYLE_JUDGES:
            judge_seeds = J.seeds_of(judge, seeds)
            real_fits = [results["style", judge, s] for s in judge_seeds]
            style[judge] = J.summarize_style(
                fidelity=[fidelities[g] for _, fidelities in real_fits],
                reference=[reference for reference, _ in real_fits],
                tstr=[results["tstr", g, judge, s] for s in judge_seeds],
            )
        out[g] = {"discriminative": discriminative, "style": style}
    return out


# --------------------------------------------------------------------------- distributions


def _column(features: np.ndarray, name: str) -> np.ndarray:
    return features[:, J.KINEMATIC_FEATURES.index(name)]


def ks_statistics(real_f, real_y, fake_f, fake_y) -> dict[str, dict[str, float]]:
    """Per style and ``KS_FEATURES`` feature, the two-sample KS statistic between the
    feature rows (N, 12) of real and synthetic movements of that style."""
    from scipy.stats import ks_2samp

    return {
        style: {
            name: float(
                ks_2samp(
                    _column(real_f[real_y == i], name), _column(fake_f[fake_y == i], name)
                ).statistic
            )
            for name in KS_FEATURES
        }
        for i, style in enumerate(STYLES)
    }


def spread_ratios(real_f, real_y, fake_f, fake_y) -> dict[str, dict[str, float]]:
    """Per style and ``SPREAD_FEATURES`` feature, std of the synthetic over std of the real."""
    return {
        style: {
            name: float(
                np.std(_column(fake_f[fake_y == i], name))
                / max(np.std(_column(real_f[real_y == i], name)), 1e-12)
            )
            for name in SPREAD_FEATURES
        }
        for i, style in enumerate(STYLES)
    }


def nearest_distances(queries: Sequence[np.ndarray], references: Sequence[np.ndarray]):
    """Euclidean distance [m/s] from each zero-padded query series to its nearest
    zero-padded reference series: (Q,). Padding both to one length T >= every length does
    not change a distance, so T is simply the longest."""
    from sklearn.neighbors import NearestNeighbors

    length = max(len(s) for s in [*queries, *references])
    index = NearestNeighbors(n_neighbors=1).fit(J.pad(references, length))
    distances, _ = index.kneighbors(J.pad(queries, length))
    return distances[:, 0]


def novelty(train, split, synthetic) -> dict:
    """Novelty ratio and near copies of ``synthetic`` with respect to ``train``, against
    the held-out ``split`` (lists of series)."""
    split_nn = nearest_distances(split, train)
    synthetic_nn = nearest_distances(synthetic, train)
    threshold = float(np.percentile(split_nn, NEAR_COPY_PERCENTILE))
    copies = int(np.sum(synthetic_nn < threshold))
    return {
        "median_nn_synthetic_to_train": float(np.median(synthetic_nn)),
        "median_nn_split_to_train": float(np.median(split_nn)),
        "ratio": float(np.median(synthetic_nn) / max(np.median(split_nn), 1e-12)),
        "near_copy_threshold": threshold,
        "near_copies": copies,
        "near_copy_share": copies / len(synthetic),
        "near_copy_share_split": float(np.mean(split_nn < threshold)),
    }


# --------------------------------------------------------------------------- carefulness


def supports_carefulness(generator) -> bool:
    """Whether ``generator`` takes a fractional carefulness (unless it says it does not)."""
    return bool(getattr(generator, "supports_carefulness", True))


def carefulness_sweep(
    generator, n: int = 500, seed: int = 0, grid: Sequence[float] = SWEEP_GRID
) -> dict[str, list[float]]:
    """Median and quartiles of peak speed [m/s] and duration [s] of ``n`` samples at each
    carefulness of ``grid``, with the same seed at every c."""
    result: dict[str, list[float]] = {"carefulness": [float(c) for c in grid]}
    for c in grid:
        speed, lengths = generator.sample_arrays(float(c), n, draw_seed(seed, "sweep", 0))
        values = {"peak_speed": speed.max(1), "duration": (lengths - 1) * generator.dt}
        for key, v in values.items():
            for name, q in (("median", 50), ("q25", 25), ("q75", 75)):
                result.setdefault(f"{key}_{name}", []).append(float(np.percentile(v, q)))
    return result


def sweep_monotone(sweep: dict, real_f: np.ndarray, real_y: np.ndarray) -> bool:
    """Whether the sweep's median peak speed and duration move monotonically (ties
    allowed) in the direction the real medians take from not careful to careful."""
    for key in SPREAD_FEATURES:
        direction = np.sign(
            np.median(_column(real_f[real_y == 1], key))
            - np.median(_column(real_f[real_y == 0], key))
        )
        if np.any(np.diff(sweep[f"{key}_median"]) * direction < 0):
            return False
    return True


# --------------------------------------------------------------------------- targets


def meets(value, target: tuple[str, object, str]) -> bool | None:
    """Whether ``value`` meets ``target`` (None when the metric does not apply)."""
    if value is None:
        return None
    op, bound, _ = target
    if op == "<=":
        return bool(value <= bound)
    if op == ">=":
        return bool(value >= bound)
    if op == "in":
        low, high = bound
        return bool(low <= value <= high)
    return bool(value is bound or value == bound)


def target_text(name: str) -> str:
    """``TARGETS[name]`` as text, e.g. ``<= 0.15`` or ``in [0.8, 1.2]``."""
    op, bound, _ = TARGETS[name]
    if op == "in":
        return f"in [{bound[0]:g}, {bound[1]:g}]"
    if op == "is":
        return "yes"
    return f"{op} {bound:g}"


def summary_values(metrics: dict) -> dict:
    """The scalar compared with each target, from one generator's metrics."""
    style = metrics["style"]
    ratios = [r for per_style in metrics["spread"].values() for r in per_style.values()]
    return {
        "discriminative_worst": metrics["discriminative"]["worst"],
        "style_fidelity_min": min(v["fidelity"]["mean"] for v in style.values()),
        "tstr_gap_max": max(v["tstr_gap"]["mean"] for v in style.values()),
        "ks_max": max(v for per_style in metrics["ks"].values() for v in per_style.values()),
        "spread_ratio_worst": max(ratios, key=lambda r: abs(r - 1.0)),
        "novelty_ratio": metrics["novelty"]["ratio"],
        "near_copy_share": metrics["novelty"]["near_copy_share"],
        "carefulness_monotone": metrics["carefulness_monotone"],
    }


# --------------------------------------------------------------------------- evaluate


def evaluate(
    generators: Mapping[str, object],
    dataset: Dataset,
    split_ids: Mapping[str, Sequence[str]],
    split: str = "validation",
    seed: int = 0,
    judge_seeds: Sequence[int] = (0, 1, 2),
    config: J.JudgeConfig | None = None,
    sweep_samples: int = 500,
    jobs: int = 1,
    progress: bool = True,
    keep_samples: bool = False,
    timings: dict | None = None,
) -> dict:
    """Every metric of every generator on the held-out protocol (module docstring).

    Args:
        generators: by name, objects with ``dt`` [s] and ``sample_arrays(carefulness, n,
            seed) -> (speed (n, T) [m/s] zero-padded, lengths (n,))``; all the same ``dt``.
        dataset: the real movements.
        split_ids: ``train`` and at least the ``split`` entry: movement ids.
        split: ``validation`` (choosing models) or ``test`` (the reported figures).
        seed: of the synthetic draws (``draw_seed``).
        judge_seeds: one fit of each seeded judge per seed.
        config: the judges' settings (``JudgeConfig()``; ``JudgeConfig.quick()`` for tests).
        sweep_samples: samples per carefulness of the sweep.
        jobs: worker processes for the judge fits (results do not depend on it).
        progress: a tqdm bar over the judge fits on stderr.
        keep_samples: also return, under ``"_samples"`` (not JSON), the real split and
            each generator's synthetic series per style, for the figures.
        timings: if given, filled with the wall time [s] of each phase.

    Returns:
        A JSON-ready dict: ``protocol``, ``targets``, ``reference`` (real against real) and
        ``generators``: per name its metrics, ``values`` and ``targets_met``.
    """
    config = config or J.JudgeConfig()
    seeds = [int(s) for s in judge_seeds]
    timings = {} if timings is None else timings
    clock = time.perf_counter()
    train_ids, split_ids_ = _resolve_split(split_ids, split)
    dt = _common_dt(generators)
    real = {"train": _real(dataset, train_ids, dt), "split": _real(dataset, split_ids_, dt)}
    counts = {part: _counts(labels) for part, (_, labels) in real.items()}
    for part, per_style in counts.items():
        if min(per_style.values()) < 2:
            raise EvaluationError(f"{part} needs at least two movements of each style: {per_style}")
    draws = {
        name: {
            "fit": draw(g, counts["train"], seed, "fit"),
            "score": draw(g, counts["split"], seed, "score"),
            "distribution": draw(
                g, {style: DISTRIBUTION_SAMPLES for style in STYLES}, seed, "distribution"
            ),
        }
        for name, g in generators.items()
    }
    timings["draws"] = time.perf_counter() - clock

    clock = time.perf_counter()
    results = _run_tasks(_judge_tasks(real, draws, seeds, dt, config), jobs, progress)
    per_generator = _assemble_judges(results, list(generators), seeds)
    timings["judges"] = time.perf_counter() - clock

    clock = time.perf_counter()
    features = {part: J.feature_matrix(series, dt) for part, (series, _) in real.items()}
    (train, y_train), (held_out, y_split) = real["train"], real["split"]
    features["real"] = np.concatenate([features["train"], features["split"]])
    y_real = np.concatenate([y_train, y_split])
    for name, g in generators.items():
        series = draws[name]["fit"][0] + draws[name]["score"][0]
        labels = np.concatenate([draws[name]["fit"][1], draws[name]["score"][1]])
        fake_f = J.feature_matrix(series, dt)
        metrics = per_generator[name]
        # Distributions against every real movement the judges may see (train and split):
        # against the ~100 split movements per style alone, real train itself misses KS 0.1
        # and a 10 % spread (the reference column), so the targets could not tell a good
        # model from a bad one. A separate large draw keeps the synthetic side's noise small.
        wide_f = J.feature_matrix(draws[name]["distribution"][0], dt)
        wide_y = draws[name]["distribution"][1]
        metrics["ks"] = ks_statistics(features["real"], y_real, wide_f, wide_y)
        metrics["spread"] = spread_ratios(features["real"], y_real, wide_f, wide_y)
        metrics["ks_split_only"] = ks_statistics(features["split"], y_split, fake_f, labels)
        metrics["novelty"] = novelty(train, held_out, series)
        metrics["carefulness_sweep"] = None
        metrics["carefulness_monotone"] = None
        if supports_carefulness(g):
            sweep = carefulness_sweep(g, sweep_samples, seed)
            metrics["carefulness_sweep"] = sweep
            metrics["carefulness_monotone"] = sweep_monotone(sweep, features["train"], y_train)
        metrics["values"] = summary_values(metrics)
        metrics["targets_met"] = {
            key: meets(metrics["values"][key], target) for key, target in TARGETS.items()
        }
        verdicts = [v for v in metrics["targets_met"].values() if v is not None]
        metrics["all_targets_met"] = all(verdicts)
    timings["distributions"] = time.perf_counter() - clock

    report = {
        "protocol": {
            "split": split,
            "seed": int(seed),
            "judge_seeds": seeds,
            "counts": counts,
            "judge_config": asdict(config),
            "sweep_samples": int(sweep_samples),
        },
        "dataset": {
            "file": Path(dataset.path).name,
            "sha256": dataset.sha256,
            "movements": len(dataset),
        },
        "targets": {key: target_text(key) for key in TARGETS},
        "reference": {
            "ks": ks_statistics(features["split"], y_split, features["train"], y_train),
            "spread": spread_ratios(features["split"], y_split, features["train"], y_train),
            "near_copy_share": NEAR_COPY_PERCENTILE / 100,
        },
        "generators": per_generator,
    }
    if keep_samples:
        report["_samples"] = {
            "real": {
                s: [x for x, y in zip(held_out, y_split, strict=True) if y == i]
                for i, s in enumerate(STYLES)
            },
            "synthetic": {
                name: {
                    s: [x for x, y in zip(*d["score"], strict=True) if y == i]
                    + [x for x, y in zip(*d["fit"], strict=True) if y == i]
                    for i, s in enumerate(STYLES)
                }
                for name, d in draws.items()
            },
        }
    return report


# --------------------------------------------------------------------------- report


def _mean_std(block: dict) -> str:
    return f"{block['mean']:.3f} ± {block['std']:.3f}" if block["std"] else f"{block['mean']:.3f}"


def _mark(text: str, verdict: bool | None) -> str:
    return f"{text} ✗" if verdict is False else text


def markdown_table(report: dict) -> str:
    """The report as one markdown table: a row per metric, a column per generator, then
    real against real (``reference``) and the target."""
    names = list(report["generators"])
    gens = report["generators"]
    reference = report["reference"]
    rows: list[list[str]] = []

    def row(label: str, cell: Callable[[dict], str], ref: str = "", target: str = "") -> None:
        rows.append([label, *(cell(gens[n]) for n in names), ref, target])

    for judge in J.DISCRIMINATIVE_JUDGES:
        row(f"discriminative, {judge}", lambda g, j=judge: _mean_std(g["discriminative"][j]))
    row(
        "discriminative, worst judge",
        lambda g: _mark(
            f"{g['values']['discriminative_worst']:.3f}", g["targets_met"]["discriminative_worst"]
        ),
        target=target_text("discriminative_worst"),
    )
    for judge in J.STYLE_JUDGES:
        row(
            f"style fidelity, {judge}",
            lambda g, j=judge: _mark(
                _mean_std(g["style"][j]["fidelity"]),
                meets(g["style"][j]["fidelity"]["mean"], TARGETS["style_fidelity_min"]),
            ),
            ref=_mean_std(gens[names[0]]["style"][judge]["reference"]),
            target=target_text("style_fidelity_min"),
        )
    for judge in J.STYLE_JUDGES:
        row(
            f"TSTR gap, {judge} (TSTR accuracy)",
            lambda g, j=judge: _mark(
                f"{_mean_std(g['style'][j]['tstr_gap'])} ({g['style'][j]['tstr']['mean']:.3f})",
                meets(g["style"][j]["tstr_gap"]["mean"], TARGETS["tstr_gap_max"]),
            ),
            target=target_text("tstr_gap_max"),
        )
    for style in STYLES:
        for name in KS_FEATURES:
            row(
                f"KS {style}, {name}",
                lambda g, s=style, k=name: _mark(
                    f"{g['ks'][s][k]:.3f}", meets(g["ks"][s][k], TARGETS["ks_max"])
                ),
                ref=f"{reference['ks'][style][name]:.3f}",
                target=target_text("ks_max"),
            )
    for style in STYLES:
        for name in SPREAD_FEATURES:
            row(
                f"spread {style}, std {name} ratio",
                lambda g, s=style, k=name: _mark(
                    f"{g['spread'][s][k]:.3f}",
                    meets(g["spread"][s][k], TARGETS["spread_ratio_worst"]),
                ),
                ref=f"{reference['spread'][style][name]:.3f}",
                target=target_text("spread_ratio_worst"),
            )
    row(
        "novelty ratio",
        lambda g: _mark(f"{g['novelty']['ratio']:.3f}", g["targets_met"]["novelty_ratio"]),
        ref="1",
        target=target_text("novelty_ratio"),
    )
    row(
        "near-copy share",
        lambda g: _mark(
            f"{g['novelty']['near_copy_share']:.3f}", g["targets_met"]["near_copy_share"]
        ),
        ref=f"{reference['near_copy_share']:.3f}",
        target=target_text("near_copy_share"),
    )

    def sweep_cell(g: dict, key: str) -> str:
        sweep = g["carefulness_sweep"]
        if sweep is None:
            return "n/a"
        return " → ".join(f"{v:.2f}" for v in sweep[f"{key}_median"])

    row("sweep: median peak speed [m/s], c = 0 … 1", lambda g: sweep_cell(g, "peak_speed"))
    row("sweep: median duration [s], c = 0 … 1", lambda g: sweep_cell(g, "duration"))
    row(
        "sweep monotone",
        lambda g: (
            "n/a"
            if g["carefulness_monotone"] is None
            else _mark("yes" if g["carefulness_monotone"] else "no", g["carefulness_monotone"])
        ),
        target="yes",
    )

    def met(g: dict) -> str:
        verdicts = [v for v in g["targets_met"].values() if v is not None]
        return f"{sum(verdicts)} / {len(verdicts)}"

    row("targets met", met)
    header = ["metric", *names, "real (split vs train)", "target"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cells) + " |" for cells in rows]
    protocol = report["protocol"]
    counts = ", ".join(
        f"{part} {' + '.join(str(protocol['counts'][part][s]) for s in STYLES)}"
        for part in ("train", "split")
    )
    caption = (
        f"Split **{protocol['split']}**; movements (not careful + careful): {counts}; "
        f"draw seed {protocol['seed']}, judge seeds {protocol['judge_seeds']}. "
        "Mean ± std over judge seeds; ✗ misses its target."
    )
    return caption + "\n\n" + "\n".join(lines) + "\n"


def _figures(report: dict, samples: dict, model: str, info: dict, dt: float, out_dir: Path):
    """The PNG figures of ``model`` (and of the judges over all generators): paths."""
    from gesto.generative import figures

    real, synthetic = samples["real"], samples["synthetic"][model]
    metrics = report["generators"][model]
    seed = report["protocol"]["seed"]
    length = max(len(s) for group in (real, synthetic) for v in group.values() for s in v)
    paths = [
        figures.profiles(real, synthetic, dt, out_dir / "profiles.png", seed=seed),
        figures.pca(
            {s: J.pad(v, length) for s, v in real.items()},
            {s: J.pad(v, length) for s, v in synthetic.items()},
            out_dir / "pca.png",
        ),
        figures.distributions(real, synthetic, dt, metrics["ks"], out_dir / "distributions.png"),
        figures.judges(report, out_dir / "judges.png"),
    ]
    if metrics["carefulness_sweep"] is not None:
        paths.append(
            figures.carefulness_sweep(metrics["carefulness_sweep"], out_dir / "carefulness.png")
        )
    losses = info.get("losses") or {}
    if all(len(losses.get(key) or []) > 0 for key in LOSS_KEYS):
        paths.append(figures.losses(losses, out_dir / "losses.png"))
    return paths


def write_report(
    out_dir: str | Path,
    checkpoint: str | Path | None = None,
    data: str | Path | None = None,
    split: str = "test",
    seed: int = 0,
    judge_seeds: Sequence[int] = (0, 1, 2),
    generators: Mapping[str, object] | None = None,
    split_ids: Mapping[str, Sequence[str]] | None = None,
    config: J.JudgeConfig | None = None,
    sweep_samples: int = 500,
    with_baselines: bool = True,
    jobs: int = 1,
    progress: bool = True,
) -> dict:
    """Evaluate a checkpoint (the shipped one by default) and the baselines on a dataset
    (the shipped one by default); write into ``out_dir``: ``report.json`` (deterministic:
    the same inputs give the same bytes), ``report.md`` (the side-by-side table),
    ``timing.json`` (wall time per phase [s]) and the PNG figures of the model.

    Args:
        generators: instead of a checkpoint, generator objects by name (the first is the
            one the figures show); then ``split_ids`` must be given, unless the first has a
            checkpoint-like ``info`` with the ids.
        split_ids: ``train``, ``validation``, ``test`` movement ids; by default the
            checkpoint's (see ``split_ids_from_info``).
        with_baselines: add ``replay``, ``minimum_jerk`` and ``synthesizer``
            (``generative.baselines``), built from the train ids.
        Other arguments: as for ``evaluate``.

    Returns:
        The report as written to ``report.json``.
    """
    from gesto.generative.baselines import baselines
    from gesto.generative.dataset import load_dataset
    from gesto.generative.sample import Sampler

    started = time.perf_counter()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    dataset = load_dataset(data)
    if generators is None:
        sampler = Sampler.load(checkpoint)
        generators = {"model": sampler}
    generators = dict(generators)
    model = next(iter(generators))
    info = getattr(generators[model], "info", None) or {}
    if split_ids is None:
        if "dataset" not in info:
            raise EvaluationError("give split_ids: the generators carry no checkpoint info")
        split_ids = split_ids_from_info(info)
    warnings = []
    trained_on = info.get("dataset", {}).get("sha256")
    if trained_on and trained_on != dataset.sha256:
        warnings.append(
            f"dataset {Path(dataset.path).name} differs from the one the model was trained "
            f"on (sha256 {dataset.sha256[:12]} against {trained_on[:12]})"
        )
    dt = _common_dt(generators)
    if with_baselines:
        for name, baseline in baselines(dataset, split_ids["train"], dt).items():
            generators.setdefault(name, baseline)
    timings: dict = {}
    report = evaluate(
        generators,
        dataset,
        split_ids,
        split,
        seed,
        judge_seeds,
        config,
        sweep_samples,
        jobs=jobs,
        progress=progress,
        keep_samples=True,
        timings=timings,
    )
    samples = report.pop("_samples")
    clock = time.perf_counter()
    paths = _figures(report, samples, model, info, dt, out_dir)
    timings["figures"] = time.perf_counter() - clock
    report["model"] = {
        "name": model,
        "checkpoint": Path(getattr(generators[model], "checkpoint_path", "")).name or None,
        "train_seconds": info.get("train_seconds"),
    }
    report["figures"] = [path.name for path in paths]
    report["warnings"] = warnings
    (out_dir / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    (out_dir / "report.md").write_text(markdown_table(report))
    timings["total"] = time.perf_counter() - started
    (out_dir / "timing.json").write_text(json.dumps(timings, indent=2) + "\n")
    return report
