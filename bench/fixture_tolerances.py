"""The stored-output fixtures' tolerances, measured.

For each fixture family (the validated plans of ``tests/planning/hot_path_cases.py``, the
draws of ``tests/generative/sample_cases.py``, the peak calibration refitted as
``tests/generative/test_generative_amplitude.py`` does) the largest difference from the stored
values, per field, over every case:

- ``here``: this machine, with the locked libraries (0 when the fixture was written here);
- ``other cpu``: a subprocess with another CPU's arithmetic, as far as one machine can show
  it: numpy's baseline SIMD only (``NPY_DISABLE_CPU_FEATURES``), OpenBLAS's Sandybridge
  kernels (``OPENBLAS_CORETYPE``), torch's default ATen kernels (``ATEN_CPU_CAPABILITY``);
- ``round-off``: plans only, every start moved by 1e-9 rad (how much the physics amplifies
  a round-off-sized difference);
- the changes of behaviour the tests make on purpose: one servo gain 1 % higher, an IK grid
  of 1.1 cm; a guidance of 1.05; the calibration refitted on another draw of the noise.

Beside each, the tolerance the test uses. A tolerance is sound when it is far above the
``other cpu`` and ``round-off`` columns and below every change of behaviour.

    .venv/bin/python -m bench.fixture_tolerances [--out results/fixture_tolerances.txt]
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from tests.stored_outputs import OTHER_CPU

ROOT = Path(__file__).resolve().parents[1]


def plans() -> dict[str, np.ndarray]:
    import tests.planning.hot_path_cases as cases
    return {f"{cases.key(c)}/{field}": value for c in cases.CASES
            for field, value in cases.run(c).items()}


def draws(sampler=None) -> dict[str, np.ndarray]:
    import tests.generative.sample_cases as cases
    out = {}
    for case in cases.CASES:
        out[f"{cases.key(case)}/speed"], out[f"{cases.key(case)}/lengths"] = \
            cases.run(case, sampler)
    return out


def calibration() -> dict[str, np.ndarray]:
    from gesto.generative.checkpoint import SHIPPED_CHECKPOINTS, load_checkpoint
    from gesto.generative.dataset import load_dataset
    from gesto.generative.flow_train import recalibrate

    refit = recalibrate(load_checkpoint(SHIPPED_CHECKPOINTS["flow"]), load_dataset())
    return {f"{part}[{style}].{key}": np.array(value)
            for part in ("real", "sampled")
            for style, law in enumerate(refit["amplitude"][part]) for key, value in law.items()}


def stored_calibration() -> dict[str, np.ndarray]:
    from gesto.generative.checkpoint import SHIPPED_CHECKPOINTS, load_checkpoint

    amplitude = load_checkpoint(SHIPPED_CHECKPOINTS["flow"])["amplitude"]
    return {f"{part}[{style}].{key}": np.array(value)
            for part in ("real", "sampled")
            for style, law in enumerate(amplitude[part]) for key, value in law.items()}


FAMILIES = {"plans": plans, "draws": draws, "calibration": calibration}


def differences(now: dict, stored) -> dict[str, float]:
    """The largest |now - stored| of each stored array (NaN = NaN; inf where a shape
    differs)."""
    out: dict[str, float] = {}
    for name, value in now.items():
        before = np.asarray(stored[name], dtype=float)
        value = np.asarray(value, dtype=float)
        if value.shape != before.shape:
            out[name] = float("inf")
            continue
        both = np.isnan(value) & np.isnan(before)
        out[name] = float(np.max(np.where(both, 0.0, np.abs(value - before)), initial=0.0))
    return out


def by_field(diffs: dict[str, float], split) -> dict[str, float]:
    """The largest difference of each field over the cases; ``split(name)`` is (case,
    field)."""
    out: dict[str, float] = {}
    for name, d in diffs.items():
        field = split(name)[1]
        out[field] = max(out.get(field, 0.0), d)
    return out


def weakest(diffs: dict[str, float], split, tolerances: dict[str, float]) -> float:
    """The smallest, over the cases, of a case's largest difference over its tolerance: above
    1, every case fails the comparison."""
    per_case: dict[str, float] = {}
    for name, d in diffs.items():
        case, field = split(name)
        ratio = d / tolerances[field] if tolerances[field] > 0 else (np.inf if d > 0 else 0.0)
        per_case[case] = max(per_case.get(case, 0.0), ratio)
    return min(per_case.values())


def in_subprocess(family: str) -> dict[str, np.ndarray]:
    """``family`` computed by this script in a subprocess with ``OTHER_CPU``'s settings."""
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "out.npz"
        env = {**os.environ, **OTHER_CPU}
        subprocess.run([sys.executable, "-m", "bench.fixture_tolerances", "--child", family,
                        str(out)], env=env, cwd=ROOT,
                       check=True)
        with np.load(out) as loaded:
            return {name: loaded[name] for name in loaded.files}


@contextlib.contextmanager
def start_moved(offset: float):
    import gesto.robots.simulation as simulation
    draw = simulation.Perturbation.draw.__func__

    def moved(cls, robot, seed):
        p = draw(cls, robot, seed)
        return dataclasses.replace(p, start_offset=p.start_offset + offset)

    simulation.Perturbation.draw = classmethod(moved)
    try:
        yield
    finally:
        simulation.Perturbation.draw = classmethod(draw)


@contextlib.contextmanager
def other_calibration_seed():
    from gesto.generative import amplitude

    defaults = amplitude.fit_calibration.__defaults__
    amplitude.fit_calibration.__defaults__ = (amplitude.CALIBRATION_DRAWS,
                                              amplitude.CALIBRATION_SEED - 1)
    try:
        yield
    finally:
        amplitude.fit_calibration.__defaults__ = defaults


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "fixture_tolerances.txt")
    parser.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()

    import torch

    torch.set_num_threads(1)  # as the tests and the service run
    if args.child:
        family, out = args.child
        np.savez(out, **FAMILIES[family]())
        return

    import tests.generative.sample_cases as sample_cases
    import tests.planning.hot_path_cases as hot_path_cases
    from tests.stored_outputs import version_changes

    lines = [__doc__.split("\n\n")[0], ""]

    def report(title: str, columns: dict[str, dict[str, float]], split,
               tolerances: dict[str, float]) -> None:
        head = len(lines)
        lines.append(f"{title}: the largest difference from the stored values over the cases")
        lines.append(f"  {'field':<14}" + "".join(f"{c:>14}" for c in columns)
                     + f"{'tolerance':>12}")
        fields = {name: by_field(diffs, split) for name, diffs in columns.items()}
        for field in tolerances:
            lines.append(f"  {field:<14}" + "".join(f"{fields[c].get(field, 0.0):>14.3g}"
                                                   for c in columns)
                         + f"{tolerances[field]:>12.3g}")
        lines.append(f"  {'weakest case':<14}" + "".join(
            f"{weakest(diffs, split, tolerances):>13.3g}x" for diffs in columns.values())
            + "   (its largest difference over the tolerance: > 1 fails)")
        lines.append("")
        print("\n".join(lines[head:]), flush=True)

    path_split = lambda name: tuple(name.rsplit("/", 1))  # noqa: E731
    plan_store = np.load(hot_path_cases.FIXTURE)
    lines.append(f"plans: {version_changes(plan_store)}")
    columns = {"here": differences(plans(), plan_store),
               "other cpu": differences(in_subprocess("plans"), plan_store)}
    with start_moved(1e-9):
        columns["round-off"] = differences(plans(), plan_store)
    with hot_path_cases.one_gain_changed(1.01):
        columns["gain +1%"] = differences(plans(), plan_store)
    with hot_path_cases.grid_spacing(0.011):
        columns["grid 1.1 cm"] = differences(plans(), plan_store)
    report("plans", columns, path_split, hot_path_cases.TOLERANCES)

    draw_store = np.load(sample_cases.FIXTURE)
    lines.append(f"draws: {version_changes(draw_store)}")
    columns = {"here": differences(draws(), draw_store),
               "other cpu": differences(in_subprocess("draws"), draw_store),
               "guidance 1.05": differences(draws(sample_cases.with_guidance(1.05)),
                                            draw_store)}
    report("draws", columns, path_split,
           {"speed": sample_cases.SPEED_TOLERANCE, "lengths": 0})

    from tests.generative.test_generative_amplitude import REFIT_TOLERANCE

    stored = stored_calibration()
    law_split = lambda name: ("refit", name.split("[")[0])  # noqa: E731
    columns = {"here": differences(calibration(), stored),
               "other cpu": differences(in_subprocess("calibration"), stored)}
    with other_calibration_seed():
        columns["other seed"] = differences(calibration(), stored)
    report("calibration refit", columns, law_split,
           {"real": REFIT_TOLERANCE, "sampled": REFIT_TOLERANCE})

    args.out.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
