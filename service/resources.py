"""What the service loads once at start-up: the profile sampler, the classifier and the robots."""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass, field

import robots
from generative import CarefulnessClassifier, Sampler
from service.settings import Settings

log = logging.getLogger("gesto.service")


@dataclass(frozen=True)
class Resources:
    sampler: Sampler
    classifier: CarefulnessClassifier
    robots: dict[str, robots.Robot]
    settings: Settings
    loaded_in: float  # [s]


def single_threaded_kernels() -> None:
    """Requests already run in parallel (threads, workers): torch's and BLAS's own thread pools
    would only oversubscribe the cores, so each process keeps one thread per kernel."""
    import torch
    from threadpoolctl import threadpool_limits

    torch.set_num_threads(1)
    threadpool_limits(limits=1)


def load_resources(settings: Settings) -> Resources:
    started = time.perf_counter()
    single_threaded_kernels()
    sampler = Sampler.load(settings.model_path)
    classifier = CarefulnessClassifier.load(settings.classifier_path or settings.model_path)
    arms = {name: robots.get_robot(name) for name in robots.list_robots()}
    return Resources(sampler, classifier, arms, settings, time.perf_counter() - started)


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
            log.info("resources loaded in %.2f s", self.resources.loaded_in)
        except Exception as error:  # reported by /readyz, which stays 503
            self.error = f"{type(error).__name__}: {error}"
            log.exception("loading resources failed")

    def wait(self, timeout: float | None = None) -> bool:
        if self._thread is not None:
            self._thread.join(timeout)
        return self.resources is not None
