"""What the service loads once at start-up: the profile sampler, the two legibility judges and
the robots."""

from __future__ import annotations

import functools
import logging
import threading
import time
from dataclasses import dataclass, field

from gesto import robots
from gesto.generative import CarefulnessClassifier, Sampler
from gesto.generative.style_judge import StyleJudge
from gesto.robots import simulation
from gesto.service.settings import Settings

log = logging.getLogger("gesto.service")


@dataclass(frozen=True)
class Resources:
    sampler: Sampler
    classifier: CarefulnessClassifier
    style_judge: StyleJudge  # the second, independent legibility judge
    robots: dict[str, robots.Robot]
    settings: Settings
    loaded_in: float  # [s]
    # User spec files (GESTO_ROBOTS_DIR) left out, each with its reason; the others serve.
    spec_problems: tuple[robots.SpecProblem, ...] = ()

    @property
    def limits(self):
        """The service's limits on one request (``service.pipeline.Limits``)."""
        from gesto.service.pipeline import Limits

        return Limits(max_duration=self.settings.max_duration,
                      max_answer_bytes=self.settings.max_answer_bytes)

    def robot(self, name: str) -> robots.Robot:
        """The robot this service plans for called ``name``, in any case (``Baxter``); else
        ``UnknownRobot`` suggesting the closest names."""
        from gesto.robots.registry import lookup_name

        found = lookup_name(name, self.robots)
        if found is None:
            raise robots.UnknownRobot(name, sorted(self.robots))
        return self.robots[found]

    @functools.cached_property
    def judges(self):
        """(classifier, style judge) as ``planning.legibility`` takes them."""
        return (unreadable_as_nan(self.classifier.predict_proba),
                unreadable_as_nan(self.style_judge.predict_proba))


def unreadable_as_nan(predict):
    """``predict`` (speed, dt) -> P(careful), answering NaN for a movement too short for it to
    read, as ``planning.legibility`` expects of a judge."""
    from gesto.generative.errors import InvalidProfile

    def judge(speed, dt) -> float:
        try:
            return float(predict(speed, dt))
        except InvalidProfile:
            return float("nan")

    return judge


def single_threaded_kernels() -> None:
    """Requests already run in parallel (threads, workers): torch's and BLAS's own thread pools
    would only oversubscribe the cores, so each process keeps one thread per kernel.

    The command line's sampling commands (``gesto sample``, ``plan``, ``experiment``) run
    this too: torch's float32 kernels round differently with another thread count (at two
    threads, half of 400 sampled profiles moved by up to 2e-7 m/s, 86 of their 12,515
    values in the JSON's six decimals), so a seed gives the same profile to the last bit
    from the CLI and from the service."""
    import torch
    from threadpoolctl import threadpool_limits

    torch.set_num_threads(1)
    threadpool_limits(limits=1)


def load_resources(settings: Settings) -> Resources:
    started = time.perf_counter()
    single_threaded_kernels()
    # Repetitions one after the other: requests run in parallel already (compute threads,
    # workers), and roll-out threads on top cost throughput under load.
    simulation.set_physics_threads(settings.physics_threads)
    sampler = Sampler.load(settings.model_path)
    classifier = CarefulnessClassifier.load(settings.classifier_path or settings.model_path)
    style_judge = StyleJudge.shipped()  # fitted on the shipped human data (about 1.5 s)
    arms, problems = load_robots()
    return Resources(sampler, classifier, style_judge, arms, settings,
                     time.perf_counter() - started, tuple(problems))


def load_robots() -> tuple[dict[str, robots.Robot], list[robots.SpecProblem]]:
    """The shipped robots, and each user spec that passes every check of
    ``gesto robots check`` (``service.robot_check``); a user spec that fails is left out with
    its problems, and never stops the others."""
    from gesto.robots.spec import spec_files
    from gesto.service.robot_check import BUILD_ERRORS, build_problem, check_robot

    shipped = set(spec_files())
    arms, problems = {}, list(robots.spec_problems())
    for name in robots.list_robots():
        if name in shipped:
            arms[name] = robots.get_robot(name)
            continue
        try:
            robot = robots.get_robot(name)
        except BUILD_ERRORS as error:
            problems.append(build_problem(error, spec_files(robots.registry.robots_dir())[name]))
            continue
        report = check_robot(robot)
        if report.ok:
            arms[name] = robot
        else:
            problems.extend(report.problems)
    for problem in problems:
        log.warning("robot spec left out: %s", problem)
    return arms, problems


LOADED = "resources loaded"  # logged at info level once a worker can plan (localserver waits)


@dataclass
class Loader:
    """Loads the resources in a background thread so the process answers /healthz at once."""

    settings: Settings
    resources: Resources | None = None
    error: str | None = None
    _thread: threading.Thread | None = field(default=None, repr=False)

    def start(self) -> None:
        self._thread = threading.Thread(target=self._load, name="gesto-loader", daemon=True)
        self._thread.start()

    def _load(self) -> None:
        try:
            self.resources = load_resources(self.settings)
            log.info("%s in %.2f s", LOADED, self.resources.loaded_in)
        except Exception as error:  # reported by /readyz, which stays 503
            self.error = f"{type(error).__name__}: {error}"
            log.exception("loading resources failed")

    def wait(self, timeout: float | None = None) -> bool:
        if self._thread is not None:
            self._thread.join(timeout)
        return self.resources is not None
