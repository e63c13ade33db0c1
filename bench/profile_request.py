"""Where a validated request's time goes: ``--requests`` validated plans (Baxter's oblique line,
a careful profile from the shipped model, one repetition, both legibility judges, as the
service runs them) under cProfile, the top functions by their own time. The README's "Where
the time goes" table is this script's output.

    .venv/bin/python -m bench.profile_request [--requests 20] [--top 10]
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--requests", type=int, default=20)
    parser.add_argument("--top", type=int, default=10)
    args = parser.parse_args()

    from gesto import robots
    from gesto.generative import CarefulnessClassifier, Sampler
    from gesto.generative.style_judge import StyleJudge
    from gesto.planning import plan
    from gesto.service.resources import single_threaded_kernels, unreadable_as_nan

    single_threaded_kernels()
    robot = robots.get_robot("baxter")
    profile = Sampler.load().sample("careful", 1, 0)[0]
    classifier = unreadable_as_nan(CarefulnessClassifier.load().predict_proba)
    judge = unreadable_as_nan(StyleJudge.shipped().predict_proba)

    def request():
        return plan(robot, "oblique", profile, validate=True, repetitions=1,
                    classifier=classifier, judge=judge, style="careful")

    request()  # warm: the models' workspaces, caches and imports
    profiler = cProfile.Profile()
    profiler.enable()
    for _ in range(args.requests):
        request()
    profiler.disable()
    text = io.StringIO()
    stats = pstats.Stats(profiler, stream=text)
    print(f"{args.requests} validated requests, Baxter oblique careful: "
          f"{stats.total_tt:.2f} s under cProfile")
    stats.sort_stats("tottime").print_stats(args.top)
    print("\n".join(line for line in text.getvalue().splitlines()
                    if line.strip() and not line.startswith(("   Ordered", "   List"))))


if __name__ == "__main__":
    main()
