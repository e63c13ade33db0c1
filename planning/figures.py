"""Figures of a plan (matplotlib, Agg backend, imported only when a figure is drawn)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gesto.planning.errors import InvalidArgument
from gesto.planning.metrics import common_time_speeds
from gesto.planning.plan import Plan

FIGURE_FORMATS = ("png", "svg", "pdf")  # a figure file's suffix names its format


def figure_format(path) -> str:
    """The format that the suffix of the file name ``path`` names, one of ``FIGURE_FORMATS``
    (in any case: ``.PNG`` is png); ``InvalidArgument`` naming the accepted suffixes for any
    other, so that a figure is never written in a format its name does not say."""
    suffix = Path(path).suffix
    if suffix[1:].lower() not in FIGURE_FORMATS:
        accepted = ", ".join(f".{f}" for f in FIGURE_FORMATS)
        got = f"it ends in {suffix!r}" if suffix else "it has no suffix"
        raise InvalidArgument(f"cannot write the figure to {path}: {got}; the file name must "
                              f"end in one of {accepted}")
    return suffix[1:].lower()


def plot_speeds(plan: Plan, path):
    """Desired, planned and envelope (TOPP-RA sdot_max at the planned position) end-effector
    speed against time [m/s vs s], with the spans where a joint runs at a limit shaded, and
    the executed speed (mean and spread) when the plan was validated; written to ``path``, a
    file name in the format its suffix names (``figure_format``: PNG, SVG or PDF), or a
    binary file object (PNG), which is returned."""
    file_format = "png" if hasattr(path, "write") else figure_format(path)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, wanted, planned = common_time_speeds(plan.desired, plan.trajectory, plan.duration)
    envelope = np.interp(t, plan.trajectory.time, plan.envelope_speed)
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    try:
        for binding in plan.bindings:
            ax.axvspan(binding.start, max(binding.end, binding.start + 0.5 / t.size * t[-1]),
                       color="tab:red", alpha=0.08, lw=0)
        ax.plot(t, envelope, color="tab:red", lw=1.2, ls=":",
                label="envelope sdot_max (TOPP-RA)")
        ax.plot(t, wanted, color="black", lw=1.5, ls="--", label="desired")
        ax.plot(t, planned, color="tab:blue", lw=2.0, label=f"planned ({plan.mode})")
        top_executed = 0.0
        if plan.validation is not None:
            t_exec = plan.validation.time
            executed = plan.validation.executed_speeds()
            mean, std = executed.mean(axis=0), executed.std(axis=0)
            n = executed.shape[0]
            ax.plot(t_exec, mean, color="tab:green", lw=1.8,
                    label=f"executed in MuJoCo ({'mean of ' + str(n) if n > 1 else 'one run'})")
            if n > 1:
                ax.fill_between(t_exec, mean - std, mean + std, color="tab:green", alpha=0.25,
                                lw=0, label="executed ± 1 std")
            top_executed = float((mean + std).max())
            t = t_exec if t_exec[-1] > t[-1] else t
        ax.set_xlabel("time [s]")
        ax.set_ylabel("end-effector speed [m/s]")
        top = max(float(wanted.max()), float(planned.max()), top_executed)
        ax.set_ylim(0.0, 1.25 * top)
        ax.set_xlim(0.0, float(t[-1]))
        d = plan.distortion
        ax.set_title(f"{plan.robot}, {plan.plane} plane, {plan.length:.2f} m: "
                     f"Pearson {d.pearson:.3f}, peak ratio {d.peak_speed_ratio:.2f}, "
                     f"duration ratio {d.duration_ratio:.2f}", fontsize=10)
        ax.legend(loc="upper right", fontsize=9)
        ax.grid(alpha=0.3)
        out = path if hasattr(path, "write") else Path(path)
        fig.savefig(out, dpi=120, format=file_format)
    finally:
        plt.close(fig)
    return out
