"""The paper's robot assessment, in simulation.

Three careful and three not-careful profiles from the generator (ProfileC1..3, ProfileNC1..3,
chosen by seed), on the three planes, ten repetitions each, on both robots: 360 executions per
retiming mode. Writes ``results.csv`` (one row per execution), the paper's figures (4/5:
executed speed against the desired one per plane; 6: boxplots of executed peak speed with the
desired peaks; 7: boxplots of the Pearson correlation) for the first mode, and ``summary.md``;
with several modes (``closest`` and ``legible``), the summary compares their legibility side by
side, by both judges, and ``legibility.png`` draws it.
"""

from __future__ import annotations

import csv
import time as clock
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gesto import robots
from gesto.planning.legible import MIN_LEGIBILITY, SLOW_DOWNS
from gesto.robots.spec import PLANE_NAMES
from gesto.service import pipeline

# The paper's figures for the real robots (its Sec. "Pearson Correlation Coefficient" and
# "Maximum velocity"): median Pearson per robot and style, and what it says of the peaks.
PAPER = {
    ("baxter", "not_careful"): ("0.94-0.95", "below the desired peak, most in sagittal"),
    ("baxter", "careful"): ("above 0.98", "comparable with the desired peak"),
    ("icub", "not_careful"): ("above 0.98", "systematically below the desired peak"),
    ("icub", "careful"): ("high; ProfileC3 wider", "comparable with the desired peak"),
}
PROFILES_PER_STYLE = 3
COLUMNS = (
    "mode", "robot", "plane", "profile", "style", "repetition", "seed", "desired_duration",
    "planned_duration", "pearson", "pearson_desired", "pearson_aligned", "peak_desired",
    "peak_planned", "peak_executed", "peak_executed_over_planned", "peak_executed_over_desired",
    "delay", "speed_rmse", "path_deviation", "torque_fraction", "torque_joint",
    "limits_exceeded", "legibility", "legibility_style_judge", "desired_legibility",
    "desired_legibility_style_judge", "planned_legibility", "planned_legibility_style_judge",
    "slow_down", "legible_reached", "time_optimal_duration", "plan_pearson",
    "peak_planned_over_desired", "binding",
)
"""``results.csv``'s columns; every peak ratio is named for what it divides; ``legibility*`` is
P(requested style) of the executed movement (``desired_``/``planned_``: of the desired/planned
one) by the classifier, ``*_style_judge`` by the second judge."""
LEGIBLE_GOAL = 0.8  # the executed legibility the legible mode is meant to keep (issue 14)


class ExperimentContext:
    """What the experiment runs its requests with (``service.pipeline.Context``): the judges
    given, every robot, no limits of the service's; its profiles are given, so no sampler."""

    sampler = None

    def __init__(self, classifier=None, judge=None) -> None:
        from gesto.service.resources import unreadable_as_nan

        self.classifier = classifier
        self.judges = (None if classifier is None else unreadable_as_nan(classifier.predict_proba),
                       None if judge is None else unreadable_as_nan(judge.predict_proba))
        self.limits = pipeline.Limits(max_duration=float("inf"), max_answer_bytes=2**62)

    def robot(self, name: str):
        return robots.get_robot(name)


@dataclass(frozen=True)
class Case:
    robot: str
    plane: str
    profile_name: str
    style: str
    profile: object  # generative.SpeedProfile


def profiles(sampler, seed: int) -> dict[str, object]:
    """ProfileC1..3 and ProfileNC1..3, drawn with ``seed`` (careful) and ``seed + 1``."""
    named = {}
    for offset, (style, tag) in enumerate((("careful", "C"), ("not_careful", "NC"))):
        for i, p in enumerate(sampler.sample(style, PROFILES_PER_STYLE, seed + offset)):
            named[f"Profile{tag}{i + 1}"] = p
    return named


# The paper's two robots: the default, whose real-robot findings the summary checks. Any other
# robot (shipped or the user's) runs the same way with ``robot_names``.
PAPER_ROBOTS = ("baxter", "icub")


def cases(named: dict, robot_names=None, planes=None, profile_names=None) -> list[Case]:
    robot_names = robot_names or PAPER_ROBOTS
    for name in robot_names:
        robots.get_robot(name)  # an unknown name fails here, before any work, listing them
    planes = planes or PLANE_NAMES
    chosen = [n for n in named if profile_names is None or n in profile_names]
    return [Case(r, plane, n, named[n].style, named[n])
            for r in robot_names for plane in planes for n in chosen]


def run(out: Path, sampler, classifier=None, repetitions: int = 10, seed: int = 0,
        robot_names=None, planes=None, profile_names=None, progress=None,
        modes=("closest",), judge=None) -> dict:
    """Run the experiment in each of ``modes`` and write every file into ``out``; returns what
    it wrote. ``classifier`` and ``judge`` (objects with ``predict_proba``) give the
    legibility; the ``legible`` mode needs the classifier. Case i is validated with seeds
    ``seed + 1000 i + repetition`` in every mode, so the modes are compared on the same
    perturbed robots."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    started = clock.perf_counter()
    named = profiles(sampler, seed)
    todo = cases(named, robot_names, planes, profile_names)
    rows, curves = [], []
    context = ExperimentContext(classifier, judge)
    for mode in modes:
        for index, case in enumerate(todo):
            # The run's own seeds (case i: seed + 1000 i), the named profile with its style,
            # every repetition on a perturbed robot: the modes meet the same robots.
            outcome = pipeline.run(context, pipeline.Request(
                robot=case.robot, goal=pipeline.Goal(plane=case.plane),
                profile=pipeline.ProfileSource(speed=tuple(case.profile.speed),
                                               dt=case.profile.dt, style=case.style),
                timing=pipeline.Timing(mode=mode),
                simulation=pipeline.Simulation(validate=True, repetitions=repetitions,
                                               perturb=True),
                seed=seed + 1000 * index))
            plan, check = outcome.plan, outcome.validation
            rows.extend(case_rows(mode, case, plan, check, seed + 1000 * index))
            if mode == modes[0]:
                curves.append((case, plan, check))
            if progress is not None:
                progress(repetitions)
    files = {"results": out / "results.csv"}
    write_csv(files["results"], rows)
    from gesto.experiment import figures as experiment_figures

    first = [r for r in rows if r["mode"] == modes[0]]
    files.update(experiment_figures.draw_all(out, first, curves))
    if len(modes) > 1 and classifier is not None:
        files["legibility"] = experiment_figures.draw_legibility(out, rows, modes)
    files["summary"] = out / "summary.md"
    files["summary"].write_text(summary(rows, clock.perf_counter() - started, repetitions,
                                        seed, modes))
    return {"files": files, "rows": len(rows), "seconds": clock.perf_counter() - started}


def case_rows(mode: str, case: Case, plan, check, first_seed: int) -> list[dict]:
    """One ``results.csv`` row per repetition of ``case`` planned in ``mode``."""
    binding = plan_binding(plan)
    readings = plan.legibility
    search = readings.search if readings is not None else None
    rows = []
    for rep, metrics in enumerate(check.metrics):
        row = {
            "mode": mode,
            "robot": case.robot, "plane": case.plane, "profile": case.profile_name,
            "style": case.style, "repetition": rep + 1,
            "seed": first_seed + rep,
            "desired_duration": plan.desired.duration,
            "planned_duration": plan.trajectory.duration,
            **{k: v for k, v in metrics.as_dict().items() if k != "peak_ratio"},
            "peak_executed_over_planned": metrics.peak_ratio,
            "peak_executed_over_desired": metrics.peak_executed / metrics.peak_desired,
            "plan_pearson": plan.distortion.pearson,
            "peak_planned_over_desired": plan.distortion.peak_speed_ratio,
            "binding": binding,
            "slow_down": search.slow_down if search is not None else 1.0,
            "legible_reached": "" if search is None else str(search.reached).lower(),
            "time_optimal_duration": plan.envelope.duration,
        }
        if readings is not None:
            for stage in ("desired", "planned"):
                reading = getattr(readings, stage)
                row[f"{stage}_legibility"] = reading.classifier
                row[f"{stage}_legibility_style_judge"] = reading.style_judge
        row["limits_exceeded"] = ";".join(f"{item.joint} {item.quantity}"
                                          for item in metrics.limits_exceeded)
        rows.append(row)
    return rows


def plan_binding(plan) -> str:
    """Which limit shaped the plan: the binding joints and quantities, or 'none'."""
    names = [f"{b.joint} {b.quantity}" for b in getattr(plan, "bindings", ())]
    return ";".join(names) if names else "none"


def write_csv(path: Path, rows: list[dict]) -> None:
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _cell(row.get(k)) for k in COLUMNS})


def _cell(value):
    if isinstance(value, float):
        return f"{value:.6g}"
    return "" if value is None else value


def _group(rows, *keys):
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault(tuple(row[k] for k in keys), []).append(row)
    return groups


def shortfall_causes(group: list[dict]) -> str:
    """Why the executed movement departs from the desired one: limits that shaped the plan
    (which joint, velocity or acceleration), then the controller (lag, peak change)."""
    causes = []
    plan_peak = float(np.median([r["peak_planned_over_desired"] for r in group]))
    plan_pearson = float(np.median([r["plan_pearson"] for r in group]))
    bound = sorted({b for r in group for b in str(r["binding"]).split(";") if b and b != "none"})
    quantities = sorted({b.rsplit(" ", 1)[-1] for b in bound})
    what = " and ".join(f"joint {q}" for q in quantities) or "joint"
    where = f" ({', '.join(bound)})" if bound else ""
    if plan_peak < 0.97:
        causes.append(f"{what} limits cut the planned peak to {plan_peak:.2f} of the "
                      f"desired{where}")
    elif plan_pearson < 0.98:
        causes.append(f"{what} limits reshape the plan (planned-desired Pearson "
                      f"{plan_pearson:.3f}){where}")
    tracked = float(np.median([r["peak_executed_over_planned"] for r in group]))
    lag = float(np.median([r["delay"] for r in group]))
    if lag > 0.02 or not 0.95 <= tracked <= 1.05:
        causes.append(f"controller: executed {lag * 1000:.0f} ms late, peak {tracked:.2f} "
                      f"of the planned")
    return "; ".join(causes) if causes else "none"


def summary(rows: list[dict], seconds: float, repetitions: int, seed: int,
            modes=("closest",)) -> str:
    everything, rows = rows, [r for r in rows if r.get("mode", modes[0]) == modes[0]]
    lines = [
        "# gesto: the paper's robot assessment in simulation",
        "",
        f"{len(everything)} executions ({repetitions} repetitions each), seed {seed}, "
        f"{seconds:.0f} s. Profiles ProfileC1..3 and ProfileNC1..3 from the shipped generative "
        f"model; retiming mode{'s' if len(modes) > 1 else ''} "
        f"{', '.join(f'`{m}`' for m in modes)}; MuJoCo with each robot's controller model. "
        f"The tables up to the legibility section are mode `{modes[0]}`'s. Pearson is "
        "planned against executed speed (the paper's measure); the two peak columns are the "
        "CSV's `peak_executed_over_desired` and `peak_executed_over_planned`.",
        "",
        "| robot | style | plane | median Pearson | median peak executed / desired | "
        "median peak executed / planned | median delay [ms] | "
        "paper (real robot): Pearson; peaks | departures caused by |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for (robot, style, plane), group in sorted(_group(rows, "robot", "style", "plane").items(),
                                               key=lambda kv: (kv[0][0], kv[0][1],
                                                               PLANE_NAMES.index(kv[0][2]))):
        pearson_median = np.median([r["pearson"] for r in group])
        peak = np.median([r["peak_executed_over_desired"] for r in group])
        tracked = np.median([r["peak_executed_over_planned"] for r in group])
        lag = np.median([r["delay"] for r in group]) * 1000
        paper = "; ".join(PAPER[(robot, style)]) if (robot, style) in PAPER \
            else "not in the paper"
        lines.append(f"| {robot} | {style} | {plane} | {pearson_median:.3f} | {peak:.2f} | "
                     f"{tracked:.2f} | {lag:.0f} | {paper} | "
                     f"{shortfall_causes(group)} |")
    lines += ["", "## The paper's real-robot findings against the simulation", ""]
    findings = paper_findings(rows)
    if findings:
        lines += ["| section | finding (real robot) | simulated | verdict | reason |",
                  "|---|---|---|---|---|"]
    else:
        lines.append(f"The paper ran {' and '.join(PAPER_ROBOTS)} only: none of its findings "
                     "concerns these robots.")
    for finding in findings:
        lines.append(f"| {finding.section} | {finding.claim} | {finding.simulated} | "
                     f"{'agrees' if finding.agrees else 'disagrees'} | {finding.reason} |")
    if any(r.get("legibility") is not None for r in everything):
        lines += ["", *legibility_table(everything, modes)]
    lines += ["", "Figures: `velocity_<robot>_<style>.png` (the paper's Figures 4 and 5), "
              "`peaks_<robot>.png` (Figure 6), `pearson_<robot>.png` (Figure 7)"
              + (", `legibility.png` (the legibility table)" if len(modes) > 1 else "")
              + ".", ""]
    return "\n".join(lines)


def _median_of(rows: list[dict], column: str) -> float:
    """The median of ``column`` over ``rows``; NaN where a judge gave no reading."""
    values = [r[column] for r in rows]
    return float("nan") if any(v is None for v in values) else float(np.median(values))


def _per_profile(group: list[dict], column: str) -> dict[str, float]:
    return {name: _median_of(part, column) for (name,), part in _group(group, "profile").items()}


def legibility_table(rows: list[dict], modes) -> list[str]:
    """Executed legibility per robot, plane and style in each mode, by both judges: the
    median over every execution, and the worst profile's median; then whether the last mode
    keeps every profile at ``LEGIBLE_GOAL`` by both, and why not where it does not."""
    head = " | ".join(f"{m}: median (worst profile), classifier / style judge" for m in modes)
    lines = [
        f"## Legibility: {' against '.join(f'`{m}`' for m in modes)}",
        "",
        "P(requested style) of the executed movements, by the classifier (the one `legible` "
        "steers by) and by the independent style judge (never steered by). Kept: every "
        f"profile's median execution reads as its style with P >= {LEGIBLE_GOAL} by both "
        f"judges in mode `{modes[-1]}`.",
        "",
        f"| robot | plane | style | {head} | slow-down | kept | why not |",
        "|---|---|---|" + "---|" * len(modes) + "---|---|---|",
    ]
    groups = _group(rows, "robot", "style", "plane")
    for (robot, style, plane), _ in sorted(
            groups.items(), key=lambda kv: (kv[0][0], kv[0][1], PLANE_NAMES.index(kv[0][2]))):
        cells, worst = [], {}
        for mode in modes:
            group = [r for r in groups[(robot, style, plane)] if r["mode"] == mode]
            parts = []
            for column in ("legibility", "legibility_style_judge"):
                median = _median_of(group, column)
                worst[(mode, column)] = _per_profile(group, column)
                parts.append(f"{median:.2f} ({min(worst[(mode, column)].values()):.2f})")
            cells.append(" / ".join(parts))
        last = [r for r in groups[(robot, style, plane)] if r["mode"] == modes[-1]]
        slow = sorted({r["slow_down"] for r in last})
        slow_text = f"{slow[0]:g}" if len(slow) == 1 else f"{slow[0]:g}-{slow[-1]:g}"
        missed = _missed(last, worst, modes[-1])
        lines.append(f"| {robot} | {plane} | {style} | {' | '.join(cells)} | {slow_text} | "
                     f"{'no' if missed else 'yes'} | {'; '.join(missed)} |")
    return lines


def _missed(rows: list[dict], worst: dict, mode: str) -> list[str]:
    """Why each profile that misses ``LEGIBLE_GOAL`` misses it, from what the rows show."""
    reasons = []
    for name in sorted({r["profile"] for r in rows}):
        first = next(r for r in rows if r["profile"] == name)
        clf = worst[(mode, "legibility")][name]
        judge = worst[(mode, "legibility_style_judge")][name]
        if clf >= LEGIBLE_GOAL and not judge < LEGIBLE_GOAL:  # a missing judge counts as met
            continue
        desired = [(judge_name, first[column]) for judge_name, column in
                   (("classifier", "desired_legibility"),
                    ("style judge", "desired_legibility_style_judge"))
                   if first.get(column) is not None and first[column] < LEGIBLE_GOAL]
        if desired:
            reasons.append(
                f"{name}: the desired profile itself does not read as its style ("
                + ", ".join(f"{j} {p:.2f}" for j, p in desired)
                + "): the generator's sample is ambiguous, and no retiming of it is expected "
                  "to read better")
        elif first["legible_reached"] == "false":
            reasons.append(
                f"{name}: no slow-down up to {SLOW_DOWNS[-1]:g} reads as the style on the "
                f"predicted executions (the desired profile itself reads "
                f"{first['desired_legibility']:.2f} by the classifier; the arm's time-optimal "
                f"movement takes {first['time_optimal_duration']:.2f} s, the desired "
                f"{first['desired_duration']:.2f} s)")
        elif clf >= LEGIBLE_GOAL:
            planned = first.get("planned_legibility_style_judge")
            where = (f"the planned movement reads {planned:.2f} by the style judge, so the "
                     f"execution through the controller lost it; "
                     if planned is not None and planned >= LEGIBLE_GOAL else "")
            reasons.append(f"{name}: the classifier reads the execution as the style "
                           f"({clf:.2f}), the style judge does not ({judge:.2f}): {where}the "
                           f"style is not kept, and `legible` does not see it (it steers by the "
                           f"classifier only)")
        elif first["legible_reached"] == "true":
            reasons.append(f"{name}: the search's predicted executions read P >= "
                           f"{MIN_LEGIBILITY:g}, the perturbed ones here {clf:.2f} by the "
                           f"classifier (style judge {judge:.2f}): the classifier's reading "
                           f"of this execution is unstable under the perturbations")
        else:
            reasons.append(f"{name}: {clf:.2f} by the classifier, {judge:.2f} by the style "
                           f"judge, without a legibility floor in mode `{mode}`")
    return reasons


@dataclass(frozen=True)
class Finding:
    key: str
    section: str  # the paper's section
    claim: str  # what the paper reports on the real robot
    simulated: str  # the same quantity in the simulation
    agrees: bool

    @property
    def reason(self) -> str:
        """Why the simulation departs from the paper, where a cause can be named."""
        return "" if self.agrees else DISAGREEMENT_REASONS.get(self.key, "no cause identified")


# Causes of the disagreements found when the models were built, written from what the
# simulation shows (the plans' binding limits, the controller models' lag); they name a
# cause, they do not excuse it. See the README's "Predictions against the paper".
DISAGREEMENT_REASONS = {
    "baxter-plane-order": "the start configuration and the planes are gesto's own (`gesto "
    "reach`), not the paper's, which it does not give; which joint limits bind on which "
    "plane follows from them (oblique is cut by right_s0, the sagittal plan is hardly cut)",
    "baxter-c-pearson": "the controller model lags: the servo gains are Rethink's for its "
    "rigid Gazebo arm, here in series with unpublished springs (right_s0: kp 700 N m/rad "
    "behind an 843 N m/rad spring); the sensitivity figure shows the lag falling with "
    "stiffer servos or springs",
    "baxter-c-delay": "same cause as the careful Pearson: the servo-spring chain of the model "
    "lags by 40-110 ms whatever the speed",
    "baxter-nc-delay": "the model is linear below its effort limits, so its lag does not grow "
    "with acceleration; on the real robot the paper saw the actuators fall behind the "
    "acceleration of the not-careful plans, which gesto's retiming keeps within the spec's "
    "acceleration limits before they reach the controller",
    "baxter-c-peak": "see the careful Pearson: the lagging chain lowers or raises the peak",
    "icub-nc-pearson": "the Cartesian controller's minimum-jerk loop lags by about 60 ms at its "
    "0.1 s minimum trajectory time; a fixed lag costs a short, fast movement more correlation "
    "than a long one",
    "icub-nc-better": "the same fixed 60 ms lag costs the shorter not-careful movements more "
    "than the careful ones, so the simulation ranks them the other way round; the paper's "
    "real iCub seems to have lagged less on fast movements than this model does",
}


def _median(rows, column, **where) -> float:
    values = [r[column] for r in rows if all(r[k] == v for k, v in where.items())]
    return float(np.median(values)) if values else float("nan")


def paper_findings(rows: list[dict]) -> list[Finding]:
    """Each real-robot finding of the paper's Sections "Maximum velocity", "Pearson
    Correlation Coefficient" and its discussion of delays, checked on the simulated rows.

    A finding is judged by a fixed criterion on medians (written beside it), chosen from the
    paper's wording before the simulation ran; nothing here is fitted to the outcome.
    """
    robots_in = {r["robot"] for r in rows}
    out: list[Finding] = []

    def peak(robot, **where):
        return _median(rows, "peak_executed_over_desired", robot=robot, **where)

    def pearson(robot, **where):
        return _median(rows, "pearson", robot=robot, **where)

    def delay(robot, **where):
        return 1000 * _median(rows, "delay", robot=robot, **where)

    if "baxter" in robots_in:
        nc, c = peak("baxter", style="not_careful"), peak("baxter", style="careful")
        out.append(Finding(
            "baxter-nc-peak", "Maximum velocity",
            "Baxter, not careful: most executed peaks stay "
            "below the desired one (median executed / desired < 0.95)",
            f"median {nc:.2f}", nc < 0.95))
        out.append(Finding(
            "baxter-c-peak", "Maximum velocity",
            "Baxter, careful: executed peaks comparable with "
            "the desired one (median within 0.90-1.10)", f"median {c:.2f}",
            0.90 <= c <= 1.10))
        by_plane = {p: peak("baxter", plane=p) for p in PLANE_NAMES}
        order = sorted(PLANE_NAMES, key=by_plane.get)
        out.append(Finding(
            "baxter-plane-order", "Maximum velocity",
            "Baxter: peaks lowest on sagittal, then oblique, "
            "frontal closest to the desired, for both classes",
            ", ".join(f"{p} {by_plane[p]:.2f}" for p in order),
            order == ["sagittal", "oblique", "frontal"]))
        nc_r, c_r = pearson("baxter", style="not_careful"), pearson("baxter", style="careful")
        out.append(Finding(
            "baxter-nc-pearson", "Pearson",
            "Baxter, not careful: median 0.94-0.95 (simulated within "
            "0.93-0.96)", f"{nc_r:.3f}", 0.93 <= nc_r <= 0.96))
        out.append(Finding(
            "baxter-c-pearson", "Pearson",
            "Baxter, careful: median above 0.98", f"{c_r:.3f}",
            c_r > 0.98))
        out.append(Finding(
            "baxter-c-better", "Pearson",
            "Baxter follows careful profiles better than not careful "
            "ones", f"careful {c_r:.3f}, not careful {nc_r:.3f}", c_r > nc_r))
        c_d, nc_d = delay("baxter", style="careful"), delay("baxter", style="not_careful")
        out.append(Finding(
            "baxter-c-delay", "Delay",
            "Baxter, careful: no delay behind the planned speed "
            "(median delay <= 20 ms, two controller ticks)", f"{c_d:.0f} ms",
            c_d <= 20))
        out.append(Finding(
            "baxter-nc-delay", "Delay",
            "Baxter, not careful: cannot keep up with the acceleration, "
            "the peak comes late (median delay longer than careful's)",
            f"{nc_d:.0f} ms vs careful {c_d:.0f} ms", nc_d > c_d))
    if "icub" in robots_in:
        nc, c = peak("icub", style="not_careful"), peak("icub", style="careful")
        out.append(Finding(
            "icub-nc-peak", "Maximum velocity",
            "iCub, not careful: executed peaks "
            "systematically below the desired (median < 0.95)",
            f"median {nc:.2f}", nc < 0.95))
        out.append(Finding(
            "icub-c-peak", "Maximum velocity",
            "iCub, careful: executed peaks comparable with "
            "the desired on each plane (every plane's median within 0.90-1.10)",
            ", ".join(f"{p} {peak('icub', style='careful', plane=p):.2f}"
                      for p in PLANE_NAMES),
            all(0.90 <= peak("icub", style="careful", plane=p) <= 1.10
                for p in PLANE_NAMES)))
        nc_r, c_r = pearson("icub", style="not_careful"), pearson("icub", style="careful")
        out.append(Finding(
            "icub-nc-pearson", "Pearson",
            "iCub, not careful: median above 0.98", f"{nc_r:.3f}",
            nc_r > 0.98))
        out.append(Finding(
            "icub-nc-better", "Pearson",
            "iCub follows not careful profiles better than careful "
            "ones (the opposite of Baxter)",
            f"not careful {nc_r:.3f}, careful {c_r:.3f}", nc_r > c_r))
        lags = {p: delay("icub", style="careful", plane=p) for p in PLANE_NAMES}
        out.append(Finding(
            "icub-c-delay", "Delay",
            "iCub, careful: a small delay on the oblique and sagittal "
            "planes (median delay > 0 there)",
            ", ".join(f"{p} {v:.0f} ms" for p, v in lags.items()),
            lags["oblique"] > 0 and lags["sagittal"] > 0))
    return out
