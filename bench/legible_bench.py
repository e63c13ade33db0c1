"""The ``legible`` mode's cost against ``closest``: in-process plan time (no validation) on the
experiment's cases (both robots, three planes, ProfileC1..3 and ProfileNC1..3 of seed 0), with
the shipped judges, and the slow-down each case took.

    .venv/bin/python -m bench.legible_bench [--repeat 3]

Each case is planned ``repeat`` times per mode, the median kept; the table gives the median and
the largest over the cases, and the ratio legible / closest measured in the same run.
"""

from __future__ import annotations

import argparse
import statistics
import time

from gesto import experiment, planning, robots
from gesto.generative import CarefulnessClassifier, Sampler
from gesto.generative.style_judge import StyleJudge
from gesto.robots.spec import PLANE_NAMES
from gesto.service.resources import unreadable_as_nan


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    classifier = unreadable_as_nan(CarefulnessClassifier.load().predict_proba)
    judge = unreadable_as_nan(StyleJudge.shipped().predict_proba)
    named = experiment.profiles(Sampler.load(), 0)
    seconds: dict[str, list[float]] = {"closest": [], "legible": []}
    slow_downs = []
    for name in robots.list_robots():
        robot = robots.get_robot(name)
        for plane in PLANE_NAMES:
            for profile in named.values():
                for mode in seconds:
                    runs = []
                    for _ in range(args.repeat):
                        started = time.perf_counter()
                        result = planning.plan(robot, plane, profile, mode=mode,
                                               classifier=classifier, judge=judge)
                        runs.append(time.perf_counter() - started)
                    seconds[mode].append(statistics.median(runs))
                slow_downs.append(result.time_scale)
    print(f"{len(slow_downs)} cases, {args.repeat} runs each; plan only, in process [ms]")
    print("| mode | median | largest |")
    print("|---|---|---|")
    for mode, values in seconds.items():
        print(f"| {mode} | {1000 * statistics.median(values):.0f} | {1000 * max(values):.0f} |")
    ratios = [b / a for a, b in zip(seconds["closest"], seconds["legible"], strict=True)]
    print(f"legible / closest: median {statistics.median(ratios):.1f}, largest {max(ratios):.1f}")
    print(f"slow-down: {sum(k > 1 for k in slow_downs)} of {len(slow_downs)} cases slowed, "
          f"largest {max(slow_downs):g}")


if __name__ == "__main__":
    main()
