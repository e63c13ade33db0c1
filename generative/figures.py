"""PNG figures of an evaluation. matplotlib is imported inside each function, with the
Agg backend, so that nothing else in the package pays for it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gesto.generative.features import summary
from gesto.generative.profile import STYLES

COLORS = {"real": "#444444", "synthetic": "#d95f02"}
STYLE_COLORS = {"not_careful": "#1b9e77", "careful": "#7570b3"}
LABELS = {"not_careful": "Not careful", "careful": "Careful"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _pyplot().close(fig)
    return path


def profiles(
    real: dict[str, list[np.ndarray]],
    synthetic: dict[str, list[np.ndarray]],
    dt: float,
    path: Path,
    count: int = 25,
    seed: int = 0,
) -> Path:
    """The paper's Figure 2: real and synthetic speed profiles [m/s] per style, ``count``
    of each picked at random (seeded); no one-to-one correspondence."""
    plt = _pyplot()
    rng = np.random.default_rng(seed)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, style in zip(axes, STYLES, strict=True):
        for kind, series in (("real", real[style]), ("synthetic", synthetic[style])):
            picks = rng.choice(len(series), size=min(count, len(series)), replace=False)
            for i, index in enumerate(picks):
                speed = series[index]
                ax.plot(
                    np.arange(speed.size) * dt,
                    speed,
                    color=COLORS[kind],
                    alpha=0.45,
                    lw=1,
                    label=kind.capitalize() if i == 0 else None,
                )
        ax.set_title(LABELS[style])
        ax.set_xlabel("time [s]")
        ax.legend(loc="upper right")
    axes[0].set_ylabel("hand speed [m/s]")
    return _save(fig, path)


def pca(real: dict[str, np.ndarray], synthetic: dict[str, np.ndarray], path: Path) -> Path:
    """The paper's Figure 3: the first two principal components (fitted on the real
    movements) of zero-padded speed series, real and synthetic, per style.

    Args:
        real, synthetic: per style, (N, T) padded speed [m/s], same T.
    """
    from sklearn.decomposition import PCA

    plt = _pyplot()
    pca_model = PCA(n_components=2, random_state=0).fit(np.concatenate(list(real.values())))
    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    for style in STYLES:
        for kind, data, marker in (("real", real, "o"), ("synthetic", synthetic, "x")):
            points = pca_model.transform(data[style])
            ax.scatter(
                points[:, 0],
                points[:, 1],
                s=10,
                marker=marker,
                alpha=0.5,
                color=STYLE_COLORS[style]
                if kind == "real"
                else COLORS["synthetic"]
                if style == "not_careful"
                else "#e7298a",
                label=f"{LABELS[style]}, {kind}",
            )
    ax.set_xlabel("PC 1")
    ax.set_ylabel("PC 2")
    ax.legend()
    ax.set_title("PCA of speed series")
    return _save(fig, path)


def distributions(
    real: dict[str, list[np.ndarray]],
    synthetic: dict[str, list[np.ndarray]],
    dt: float,
    ks: dict[str, dict[str, float]],
    path: Path,
) -> Path:
    """Histograms of peak speed, duration and time-to-peak fraction, real against
    synthetic, per style, with the KS statistic in each title."""
    plt = _pyplot()
    keys = (
        ("peak_speed", "peak speed [m/s]"),
        ("duration", "duration [s]"),
        ("time_to_peak_fraction", "time to peak / duration"),
    )
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5))
    for row, style in enumerate(STYLES):
        real_s = [summary(s, dt) for s in real[style]]
        syn_s = [summary(s, dt) for s in synthetic[style]]
        for col, (key, label) in enumerate(keys):
            ax = axes[row, col]
            a = np.array([s[key] for s in real_s])
            b = np.array([s[key] for s in syn_s])
            bins = np.histogram_bin_edges(np.concatenate([a, b]), bins=25)
            ax.hist(a, bins=bins, density=True, alpha=0.55, color=COLORS["real"], label="real")
            ax.hist(
                b, bins=bins, density=True, alpha=0.55, color=COLORS["synthetic"], label="synthetic"
            )
            ax.set_title(f"{LABELS[style]}: KS = {ks[style][key]:.3f}", fontsize=10)
            ax.set_xlabel(label)
            if col == 0:
                ax.legend()
    return _save(fig, path)


def carefulness_sweep(sweep: dict[str, list[float]], path: Path) -> Path:
    """Median (and quartiles of) peak speed [m/s] and duration [s] of samples against
    the carefulness c."""
    plt = _pyplot()
    c = np.array(sweep["carefulness"])
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for ax, key, label in (
        (axes[0], "peak_speed", "peak speed [m/s]"),
        (axes[1], "duration", "duration [s]"),
    ):
        ax.plot(c, sweep[f"{key}_median"], color="black", marker="o", label="median")
        ax.fill_between(
            c, sweep[f"{key}_q25"], sweep[f"{key}_q75"], color="grey", alpha=0.3, label="quartiles"
        )
        ax.set_xlabel("carefulness c (0 not careful, 1 careful)")
        ax.set_ylabel(label)
        ax.legend()
    return _save(fig, path)


def losses(history: dict[str, list[float]], path: Path) -> Path:
    """Training losses per epoch: the autoencoder's; the GAN's adversarial terms; the
    paired L2 and the KL; and the snapshot selection score."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 3.8))
    axes[0].semilogy(history["autoencoder"], color="black")
    axes[0].set_title("autoencoder reconstruction")
    for key in ("discriminator", "generator_adversarial"):
        axes[1].plot(history[key], label=key.replace("_", " "))
    twin = axes[1].twinx()
    twin.semilogy(history["generator_l2"], color="grey", ls="--", label="paired L2 (right)")
    axes[1].set_title("GAN")
    axes[1].legend(loc="upper left")
    twin.legend(loc="upper right")
    axes[2].plot(history["selection_epochs"], history["selection_scores"], marker="o", ms=3)
    if history.get("selected_epoch"):
        axes[2].axvline(history["selected_epoch"], color="black", ls=":", label="kept")
        axes[2].legend()
    axes[2].set_title("selection score (training split, lower is better)")
    for ax in axes:
        ax.set_xlabel("epoch")
    return _save(fig, path)


def judges(report: dict, path: Path) -> Path:
    """Discriminative score (mean and std over judge seeds) of each judge, per generator
    of an evaluation report: 0 the judge cannot tell real from synthetic, 0.5 it always can."""
    plt = _pyplot()
    names = list(report["generators"])
    judge_names = [
        k
        for k in report["generators"][names[0]]["discriminative"]
        if k not in ("worst", "worst_judge")
    ]
    fig, ax = plt.subplots(figsize=(1.6 * len(names) + 3, 3.8))
    width = 0.8 / len(judge_names)
    for k, judge in enumerate(judge_names):
        blocks = [report["generators"][n]["discriminative"][judge] for n in names]
        ax.bar(
            np.arange(len(names)) + (k - (len(judge_names) - 1) / 2) * width,
            [b["mean"] for b in blocks],
            width,
            yerr=[b["std"] for b in blocks],
            capsize=3,
            label=judge,
        )
    ax.set_xticks(np.arange(len(names)), names)
    ax.set_ylim(0, 0.52)
    ax.set_ylabel("|accuracy - 0.5|")
    ax.set_title(f"discriminative score on the {report['protocol']['split']} split")
    ax.legend()
    return _save(fig, path)


def peak_law(
    real: dict[str, tuple[np.ndarray, np.ndarray]],
    draws: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]],
    path: Path,
    bins: int = 6,
) -> Path:
    """Peak speed [m/s] against duration [s] per style: the real movements as dots, and for
    them and each set of ``draws`` (name -> style -> (durations, peaks)) the mean and the
    standard deviation of the peak in ``bins`` duration bins of equal real counts: what the
    peak calibration (``generative.amplitude``) corrects."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    palette = ("#d95f02", "#1b9e77", "#7570b3")
    for ax, style in zip(axes, STYLES, strict=True):
        durations, peaks = real[style]
        ax.scatter(durations, peaks, s=6, color=COLORS["real"], alpha=0.35, lw=0)
        edges = np.quantile(durations, np.linspace(0.0, 1.0, bins + 1))
        centres = 0.5 * (edges[:-1] + edges[1:])
        series = {"real": (durations, peaks), **{k: v[style] for k, v in draws.items()}}
        for i, (name, (d, p)) in enumerate(series.items()):
            index = np.clip(np.searchsorted(edges, d, side="right") - 1, 0, bins - 1)
            mean = np.array([p[index == b].mean() if np.any(index == b) else np.nan
                             for b in range(bins)])
            std = np.array([p[index == b].std() if np.any(index == b) else np.nan
                            for b in range(bins)])
            color = COLORS["real"] if name == "real" else palette[(i - 1) % len(palette)]
            ax.errorbar(centres + 0.004 * i, mean, yerr=std, color=color, lw=1.5, capsize=3,
                        label=f"{name}: mean ± std per bin")
        ax.set_title(LABELS[style])
        ax.set_xlabel("duration [s]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("peak speed [m/s]")
    axes[0].legend(fontsize=8)
    return _save(fig, Path(path))
