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
    "peak_planned", "peak_executed", "peak_ratio", "delay", "speed_rmse", "path_deviation",
    "torque_fraction", "torque_joint", "limits_exceeded", "legibility", "plan_pearson",
    "plan_peak_ratio", "binding",
)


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
                **{k: v for k, v in metrics.as_dict().items()},
                "plan_pearson": plan.distortion.pearson,
                "plan_peak_ratio": plan.distortion.peak_speed_ratio,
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
    plan_peak = float(np.median([r["plan_peak_ratio"] for r in group]))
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
    tracked = float(np.median([r["peak_ratio"] for r in group]))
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
        "model; retiming mode `closest`; MuJoCo with each robot's controller model. Peak ratio is "
        "executed over desired peak speed; Pearson is planned against executed speed (the "
        "paper's measure).",
        "",
        "| robot | style | plane | median Pearson | median peak ratio | median delay [ms] | "
        "paper (real robot): Pearson; peaks | departures caused by |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for (robot, style, plane), group in sorted(_group(rows, "robot", "style", "plane").items(),
                                               key=lambda kv: (kv[0][0], kv[0][1],
                                                               PLANE_NAMES.index(kv[0][2]))):
        pearson_median = np.median([r["pearson"] for r in group])
        peak = np.median([r["peak_executed"] / r["peak_desired"] for r in group])
        lag = np.median([r["delay"] for r in group]) * 1000
        paper_pearson, paper_peak = PAPER.get((robot, style), ("", ""))
        lines.append(f"| {robot} | {style} | {plane} | {pearson_median:.3f} | {peak:.2f} | "
                     f"{lag:.0f} | {paper_pearson}; {paper_peak} | "
                     f"{shortfall_causes(group)} |")
    lines += ["", "Figures: `velocity_<robot>_<style>.png` (the paper's Figures 4 and 5), "
              "`peaks_<robot>.png` (Figure 6), `pearson_<robot>.png` (Figure 7).", ""]
    return "\n".join(lines)
