"""The experiment's figures, in the paper's form (matplotlib, Agg, imported when drawing)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gesto.robots.spec import PLANE_NAMES

PLANE_COLORS = {"frontal": "tab:blue", "oblique": "tab:orange", "sagittal": "tab:green"}
# The paper shows ProfileNC2 / ProfileC1 on Baxter and ProfileNC3 / ProfileC3 on iCub.
SHOWN = {("baxter", "not_careful"): "ProfileNC2", ("baxter", "careful"): "ProfileC1",
         ("icub", "not_careful"): "ProfileNC3", ("icub", "careful"): "ProfileC3"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def draw_all(out: Path, rows: list[dict], curves: list) -> dict[str, Path]:
    files = {}
    robots = sorted({c.robot for c, _, _ in curves})
    for robot in robots:
        for style in ("not_careful", "careful"):
            path = velocity_figure(out, robot, style, curves)
            if path is not None:
                files[f"velocity_{robot}_{style}"] = path
        files[f"peaks_{robot}"] = box_figure(out, robot, rows, "peak_executed",
                                             "executed peak speed [m/s]", mark="peak_desired")
        files[f"pearson_{robot}"] = box_figure(out, robot, rows, "pearson",
                                               "Pearson (planned vs executed)")
    return files


def velocity_figure(out: Path, robot: str, style: str, curves: list) -> Path | None:
    """Executed speed (mean and spread over repetitions) against the desired, per plane."""
    wanted = SHOWN.get((robot, style))
    chosen = [(c, p, v) for c, p, v in curves if c.robot == robot and c.style == style]
    if not chosen:
        return None
    names = {c.profile_name for c, _, _ in chosen}
    name = wanted if wanted in names else sorted(names)[0]
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    for case, plan, check in chosen:
        if case.profile_name != name:
            continue
        color = PLANE_COLORS[case.plane]
        t = check.time
        speeds = check.executed_speeds()
        mean, std = speeds.mean(axis=0), speeds.std(axis=0)
        ax.plot(t, mean, color=color, label=f"{case.plane} executed (mean)")
        ax.fill_between(t, mean - std, mean + std, color=color, alpha=0.25)
        ax.plot(t, plan.desired.speed_at(t), color=color, linestyle="--", linewidth=1,
                label=f"{case.plane} desired")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("hand speed [m/s]")
    ax.set_title(f"{robot}: {name} ({style.replace('_', ' ')}), executed vs desired")
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / f"velocity_{robot}_{style}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def box_figure(out: Path, robot: str, rows: list[dict], key: str, label: str,
               mark: str | None = None) -> Path:
    """Boxplots of ``key`` per profile and plane; ``mark`` draws the desired value."""
    plt = _pyplot()
    mine = [r for r in rows if r["robot"] == robot]
    profiles = sorted({r["profile"] for r in mine}, key=lambda n: (n[:-1], n[-1]))
    planes = [p for p in PLANE_NAMES if any(r["plane"] == p for r in mine)]
    fig, ax = plt.subplots(figsize=(max(6, 1.4 * len(profiles)), 4))
    width = 0.8 / max(len(planes), 1)
    for j, plane in enumerate(planes):
        data, positions = [], []
        for i, profile in enumerate(profiles):
            values = [r[key] for r in mine if r["profile"] == profile and r["plane"] == plane]
            if not values:
                continue
            x = i + (j - (len(planes) - 1) / 2) * width
            data.append(values)
            positions.append(x)
            if mark is not None:
                target = float(np.median([r[mark] for r in mine if r["profile"] == profile
                                          and r["plane"] == plane]))
                ax.hlines(target, x - width / 2, x + width / 2, colors=PLANE_COLORS[plane],
                          linestyles="--", linewidth=1.2)
        if data:
            parts = ax.boxplot(data, positions=positions, widths=width * 0.8,
                               patch_artist=True, manage_ticks=False)
            for box in parts["boxes"]:
                box.set_facecolor(PLANE_COLORS[plane])
                box.set_alpha(0.5)
            ax.plot([], [], color=PLANE_COLORS[plane], label=plane, linewidth=6, alpha=0.5)
    ax.set_xticks(range(len(profiles)), profiles)
    ax.set_ylabel(label)
    title = f"{robot}: {label}" + (" (dashed: desired)" if mark else "")
    ax.set_title(title)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / f"{'peaks' if mark else 'pearson'}_{robot}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


MODE_COLORS = ("tab:gray", "tab:red", "tab:purple", "tab:cyan")


def draw_legibility(out: Path, rows: list[dict], modes) -> Path:
    """Executed legibility per case (plane, profile) in each mode: the median over the
    repetitions and their interquartile range, one panel per robot and judge, with the
    goal line."""
    from gesto.experiment import LEGIBLE_GOAL

    plt = _pyplot()
    robots = sorted({r["robot"] for r in rows})
    judges = (("legibility", "classifier"), ("legibility_style_judge", "style judge"))
    fig, axes = plt.subplots(len(robots), 2, figsize=(13, 3.6 * len(robots)), squeeze=False,
                             sharey=True)
    for i, robot in enumerate(robots):
        mine = [r for r in rows if r["robot"] == robot]
        keys = sorted({(r["plane"], r["profile"]) for r in mine},
                      key=lambda k: (k[1][:-1], PLANE_NAMES.index(k[0]), k[1]))
        for j, (column, judge) in enumerate(judges):
            ax = axes[i][j]
            for m, mode in enumerate(modes):
                x, median, low, high = [], [], [], []
                for n, (plane, profile) in enumerate(keys):
                    values = [r[column] for r in mine if r["mode"] == mode
                              and r["plane"] == plane and r["profile"] == profile]
                    if not values:
                        continue
                    q1, q2, q3 = np.percentile(values, [25, 50, 75])
                    x.append(n + (m - (len(modes) - 1) / 2) * 0.3)
                    median.append(q2)
                    low.append(q2 - q1)
                    high.append(q3 - q2)
                ax.errorbar(x, median, yerr=[low, high], fmt="o", markersize=4, capsize=2,
                            color=MODE_COLORS[m % len(MODE_COLORS)], label=mode)
            ax.axhline(LEGIBLE_GOAL, color="black", linestyle=":", linewidth=1)
            ax.set_xticks(range(len(keys)), [f"{p[:3]} {n[7:]}" for p, n in keys],
                          rotation=60, fontsize=7)
            ax.set_ylim(-0.02, 1.02)
            ax.set_title(f"{robot}: executed P(style) by the {judge}", fontsize=9)
            if j == 0:
                ax.set_ylabel("P(requested style)")
            ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    path = out / "legibility.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
