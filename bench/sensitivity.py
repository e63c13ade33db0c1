"""How much each prediction depends on the controller-model parameters nobody publishes.

    .venv/bin/python -m bench.sensitivity      # writes results/sensitivity/{sensitivity.csv,.png}

For each unpublished parameter (robots/specs: Baxter's spring stiffness and damping, the
rotor inertia behind each spring, the servo gains (published only for Rethink's rigid Gazebo
arm); iCub's passive joint damping and friction), the parameter is scaled by 1/4 ... 4 around
the spec's value, every other one kept, and the shipped experiment's ProfileC1 and ProfileNC1
are planned (`closest`) and run nominally on the frontal and oblique planes. The predictions
plotted are the paper's Pearson (planned vs executed), peak executed / planned, and delay.
Nothing here changes a spec: the sweep shows what the figures in the README would be if a
parameter were off by that much.
"""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

import numpy as np

from gesto import planning
from gesto.generative import Sampler
from gesto.robots.robot import Robot
from gesto.robots.spec import load_spec, spec_files

OUT = Path(__file__).resolve().parent.parent / "results" / "sensitivity"
SCALES = (0.25, 0.5, 1.0, 2.0, 4.0)
PLANES = ("frontal", "oblique")
# (robot, label, joint fields scaled together)
PARAMETERS = (
    ("baxter", "spring stiffness", ("spring",)),
    ("baxter", "spring damping", ("spring_damping",)),
    ("baxter", "rotor inertia", ("armature",)),
    ("baxter", "servo gains", ("kp", "kv")),
    ("icub", "joint damping and friction", ("damping", "friction")),
    ("icub", "rotor inertia", ("armature",)),
)
METRICS = (("pearson", "Pearson (planned vs executed)"),
           ("peak_ratio", "peak executed / planned"),
           ("delay", "delay [ms]"))


def scaled_robot(name: str, fields: tuple[str, ...], scale: float) -> Robot:
    spec = load_spec(spec_files()[name])
    joints = tuple(dataclasses.replace(j, **{f: getattr(j, f) * scale for f in fields})
                   for j in spec.joints)
    return Robot(dataclasses.replace(spec, joints=joints))


def main() -> None:
    sampler = Sampler.load()
    profiles = {"careful": sampler.sample("careful", 1, 0)[0],
                "not_careful": sampler.sample("not_careful", 1, 1)[0]}
    rows = []
    for robot_name, label, fields in PARAMETERS:
        for scale in SCALES:
            robot = scaled_robot(robot_name, fields, scale)
            for style, profile in profiles.items():
                for plane in PLANES:
                    result = planning.plan(robot, plane, profile, validate=True)
                    m = result.validation.median
                    rows.append({"robot": robot_name, "parameter": label, "scale": scale,
                                 "style": style, "plane": plane, "pearson": m["pearson"],
                                 "peak_ratio": m["peak_ratio"], "delay": m["delay"] * 1000})
            print(f"{robot_name} {label} x{scale:g} done", flush=True)
    OUT.mkdir(parents=True, exist_ok=True)
    with (OUT / "sensitivity.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    draw(rows, OUT / "sensitivity.png")
    spans = {}
    for r in rows:
        key = (r["robot"], r["parameter"])
        spans.setdefault(key, {k: [] for k, _ in METRICS})
        for k, _ in METRICS:
            spans[key][k].append(r[k])
    print("\nrange of each prediction over the sweep (all cases):")
    for (robot, label), values in spans.items():
        text = ", ".join(f"{k} {min(v):.3f}..{max(v):.3f}" for k, v in values.items())
        print(f"  {robot} {label}: {text}")


def draw(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(METRICS), len(PARAMETERS), figsize=(3.0 * len(PARAMETERS), 7.5),
                             sharex=True, squeeze=False)
    for col, (robot, label, _) in enumerate(PARAMETERS):
        for row, (metric, title) in enumerate(METRICS):
            ax = axes[row, col]
            for style, color in (("careful", "tab:blue"), ("not_careful", "tab:red")):
                for plane, line in zip(PLANES, ("-", "--"), strict=True):
                    pts = [(r["scale"], r[metric]) for r in rows
                           if r["robot"] == robot and r["parameter"] == label
                           and r["style"] == style and r["plane"] == plane]
                    xs, ys = zip(*sorted(pts), strict=True)
                    ax.plot(xs, ys, line, color=color, marker="o", ms=3,
                            label=f"{style} {plane}")
            ax.set_xscale("log", base=2)
            ax.axvline(1.0, color="0.6", lw=0.8)
            if row == 0:
                ax.set_title(f"{robot}: {label}", fontsize=9)
            if col == 0:
                ax.set_ylabel(title, fontsize=9)
            if row == len(METRICS) - 1:
                ax.set_xlabel("scale of the spec's value", fontsize=9)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Sensitivity of the predictions to the unpublished controller-model parameters")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
