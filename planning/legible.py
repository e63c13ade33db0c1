"""``legible``: the retiming nearest the desired profile whose predicted execution still reads as
its style.

Why ``closest`` loses the style. ``closest`` keeps the human's speed wherever the limits allow
and clips it where they do not: the movement keeps its duration but its peak becomes a plateau,
and the robot's controller then smooths, delays and (on Baxter's springs) rings on top of it.
What a judge reads as careful or not careful is the shape in normalized time (the time to the
peak over the duration, how the speed rises and falls, mean over peak) and the duration: a
plateaued not-careful movement, executed through a lagging controller, reads as careful.

What ``legible`` does instead. It plays the human profile slower, uniformly, by a factor k
(``DesiredMotion.slowed``): every speed divided by k and every instant k times later, so the
path is the same and the shape in normalized time is exactly the human's, while joint
velocities fall with 1/k and accelerations with 1/k^2 (``scaled`` mode's argument). Each
slowed profile is retimed by ``closest`` (clipped where the limits still bite), so the family
runs from ``closest`` itself (k = 1) to ``scaled`` (k large enough that nothing is clipped),
and beyond it, never breaking a limit. The cost of k is duration, which the judges also read
(a slow movement looks careful), so the search takes the *smallest* k of ``SLOW_DOWNS`` whose
predicted execution reads as the requested style with P >= ``min_legibility``:

- the execution is predicted in MuJoCo through the robot's controller model
  (``robots.simulation``): the nominal robot first, and, when that reads well enough, the
  robot perturbed with each of ``SCORING_SEEDS``; a candidate's score is the lowest of these
  (a choice that holds only on the nominal robot is fragile on a real one);
- the score is the primary classifier's; the second judge is never consulted here, so that it
  stays an independent check of the choice (``planning.legibility``).

If no k reaches ``min_legibility``, the candidate with the best score is kept and the plan
says so (``LegibleSearch.reached``), with the arm's time-optimal duration over the path: when
the fastest the arm can do is already as slow as a careful person, no retiming reads as not
careful.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gesto import cancellation
from gesto.planning.errors import InvalidArgument
from gesto.planning.ik import JointPath
from gesto.planning.legibility import Classifier, legibility
from gesto.planning.profile import DesiredMotion
from gesto.planning.retiming import Retiming, retime
from gesto.planning.tracking import executed_speed
from gesto.robots import Robot
from gesto.robots.simulation import Perturbation, simulate_batch

SLOW_DOWNS = (1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.65, 1.8, 2.0)
MIN_LEGIBILITY = 0.9  # default: a margin over the 0.8 a caller is promised on the median
MIN_LEGIBILITY_RANGE = (0.5, 0.99)
SCORING_SEEDS = (1_000_000, 1_000_001)  # perturbed robots each accepted candidate must convince


@dataclass(frozen=True)
class Candidate:
    """One slowed profile, retimed: its slow-down factor, planned duration [s] and the
    classifier's P(style) of each predicted execution (the nominal one first)."""

    slow_down: float
    duration: float
    legibility: tuple[float, ...]

    @property
    def score(self) -> float:
        return min(self.legibility)


@dataclass(frozen=True)
class LegibleSearch:
    """The result of ``legible_retime``: the chosen ``retiming`` (of the profile slowed by
    ``slow_down``), whether its score reached ``min_legibility``, every candidate tried in
    order, and the arm's time-optimal duration over the path [s]."""

    retiming: Retiming
    slow_down: float
    score: float
    min_legibility: float
    reached: bool
    candidates: tuple[Candidate, ...]
    time_optimal_duration: float


def check_min_legibility(value) -> float:
    low, high = MIN_LEGIBILITY_RANGE
    if isinstance(value, bool) or not isinstance(value, int | float) \
            or not math.isfinite(value) or not low <= value <= high:
        raise InvalidArgument(f"min_legibility must be a number from {low:g} to {high:g}, got "
                              f"{value!r}")
    return float(value)


def legible_retime(robot: Robot, path: JointPath, desired: DesiredMotion, style: str,
                   classifier: Classifier, min_legibility: float = MIN_LEGIBILITY,
                   control_rate: float = 100.0) -> LegibleSearch:
    """Retime ``path`` after ``desired`` so that its predicted execution on ``robot`` reads
    as ``style`` by ``classifier`` (module docstring). Raises what ``retime`` raises."""
    target = check_min_legibility(min_legibility)
    extra = [Perturbation.draw(robot, seed) for seed in SCORING_SEEDS]
    nominal = [Perturbation.none(robot.dof)]
    candidates: list[Candidate] = []
    best: tuple[float, Retiming] | None = None
    for k in SLOW_DOWNS:
        cancellation.check()
        retiming = retime(path, desired.slowed(k), mode="closest", control_rate=control_rate)
        scores = _scores(robot, retiming, nominal, style, classifier)
        if scores[0] >= target:
            scores += _scores(robot, retiming, extra, style, classifier)
        candidate = Candidate(k, retiming.duration, tuple(scores))
        candidates.append(candidate)
        if best is None or candidate.score > best[0]:
            best = (candidate.score, retiming)
        if candidate.score >= target:
            break
    score, retiming = best
    chosen = next(c for c in candidates if c.score == score)
    return LegibleSearch(retiming=retiming, slow_down=chosen.slow_down, score=score,
                         min_legibility=target, reached=score >= target,
                         candidates=tuple(candidates),
                         time_optimal_duration=retiming.envelope.duration)


def _scores(robot: Robot, retiming: Retiming, perturbations: list[Perturbation], style: str,
            classifier: Classifier) -> list[float]:
    executions = simulate_batch(robot, retiming.trajectory, perturbations)
    scores = [legibility(classifier(executed_speed(e), float(e.time[1] - e.time[0])), style)
              for e in executions]
    return [p if math.isfinite(p) else 0.0 for p in scores]  # unreadable: not legible
