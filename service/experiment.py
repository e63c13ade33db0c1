"""The paper's robot assessment, in simulation.

Three careful and three not-careful profiles from the generator (ProfileC1..3, ProfileNC1..3,
chosen by seed), on the three planes, ten repetitions each, on both robots: 360 executions.
Writes ``results.csv`` (one row per execution), the paper's figures (4/5: executed speed
against the desired one per plane; 6: boxplots of executed peak speed with the desired peaks;
7: boxplots of the Pearson correlation) and ``summary.md``.
"""

from __future__ import annotations

import csv
import time as clock
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import planning
import robots
from planning.validation import validate
from robots.spec import PLANE_NAMES

# The paper's figures for the real robots (its Sec. "Pearson Correlation Coefficient" and
# "Maximum velocity"): median Pearson per robot and style, and what it says of the peaks.
PAPER = {
    ("baxter", "not_careful"): ("0.94-0.95", "below the desired peak, most in sagittal"),
    ("baxter", "careful"): ("above 0.98", "comparable with the desired peak"),
    ("icub", "not_careful"): ("above 0.98", "systematically below the desired peak"),
    ("icub", "careful"): ("high; ProfileC3 wider", "comparable with the desired peak"),
}
STYLES = ("careful", "not_careful")
PROFILES_PER_STYLE = 3
COLUMNS = (
    "robot", "plane", "profile", "style", "repetition", "seed", "desired_duration",
    "planned_duration", "pearson", "pearson_desired", "pearson_aligned", "peak_desired",
    "peak_planned", "peak_executed", "peak_executed_over_planned", "peak_executed_over_desired",
    "delay", "speed_rmse", "path_deviation", "torque_fraction", "torque_joint",
    "limits_exceeded", "legibility", "plan_pearson", "peak_planned_over_desired", "binding",
)
"""``results.csv``'s columns; every peak ratio is named for what it divides."""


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


def cases(named: dict, robot_names=None, planes=None, profile_names=None) -> list[Case]:
    robot_names = robot_names or robots.list_robots()
    planes = planes or PLANE_NAMES
    chosen = [n for n in named if profile_names is None or n in profile_names]
    return [Case(r, plane, n, named[n].style, named[n])
            for r in robot_names for plane in planes for n in chosen]


def run(out: Path, sampler, classifier=None, repetitions: int = 10, seed: int = 0,
        robot_names=None, planes=None, profile_names=None, progress=None) -> dict:
    """Run the experiment and write every file into ``out``; returns what it wrote."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    started = clock.perf_counter()
    named = profiles(sampler, seed)
    todo = cases(named, robot_names, planes, profile_names)
    rows, curves = [], []
    predict = classifier.predict_proba if classifier is not None else None
    for index, case in enumerate(todo):
        robot = robots.get_robot(case.robot)
        plan = planning.plan(robot, case.plane, case.profile)
        check = validate(robot, plan.desired, plan.trajectory, repetitions,
                         seed=seed + 1000 * index, classifier=predict, style=case.style,
                         perturb=True)
        binding = plan_binding(plan)
        for rep, metrics in enumerate(check.metrics):
            row = {
                "robot": case.robot, "plane": case.plane, "profile": case.profile_name,
                "style": case.style, "repetition": rep + 1,
                "seed": seed + 1000 * index + rep,
                "desired_duration": plan.desired.duration,
                "planned_duration": plan.trajectory.duration,
                **{k: v for k, v in metrics.as_dict().items() if k != "peak_ratio"},
                "peak_executed_over_planned": metrics.peak_ratio,
                "peak_executed_over_desired": metrics.peak_executed / metrics.peak_desired,
                "plan_pearson": plan.distortion.pearson,
                "peak_planned_over_desired": plan.distortion.peak_speed_ratio,
                "binding": binding,
            }
            row["limits_exceeded"] = ";".join(metrics.limits_exceeded)
            rows.append(row)
        curves.append((case, plan, check))
        if progress is not None:
            progress(repetitions)
    files = {"results": out / "results.csv"}
    write_csv(files["results"], rows)
    from service import experiment_figures

    files.update(experiment_figures.draw_all(out, rows, curves))
    files["summary"] = out / "summary.md"
    files["summary"].write_text(summary(rows, clock.perf_counter() - started, repetitions,
                                        seed))
    return {"files": files, "rows": len(rows), "seconds": clock.perf_counter() - started}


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


def summary(rows: list[dict], seconds: float, repetitions: int, seed: int) -> str:
    lines = [
        "# gesto: the paper's robot assessment in simulation",
        "",
        f"{len(rows)} executions ({repetitions} repetitions each), seed {seed}, "
        f"{seconds:.0f} s. Profiles ProfileC1..3 and ProfileNC1..3 from the shipped generative "
        "model; retiming mode `closest`; MuJoCo with each robot's controller model. Pearson is "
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
        paper_pearson, paper_peak = PAPER.get((robot, style), ("", ""))
        lines.append(f"| {robot} | {style} | {plane} | {pearson_median:.3f} | {peak:.2f} | "
                     f"{tracked:.2f} | {lag:.0f} | {paper_pearson}; {paper_peak} | "
                     f"{shortfall_causes(group)} |")
    lines += ["", "## The paper's real-robot findings against the simulation", "",
              "| section | finding (real robot) | simulated | verdict | reason |",
              "|---|---|---|---|---|"]
    for finding in paper_findings(rows):
        lines.append(f"| {finding.section} | {finding.claim} | {finding.simulated} | "
                     f"{'agrees' if finding.agrees else 'disagrees'} | {finding.reason} |")
    lines += ["", "Figures: `velocity_<robot>_<style>.png` (the paper's Figures 4 and 5), "
              "`peaks_<robot>.png` (Figure 6), `pearson_<robot>.png` (Figure 7).", ""]
    return "\n".join(lines)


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
