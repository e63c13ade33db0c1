"""Legibility: whether a movement still reads as the style it was asked for, by two judges.

``planning`` does not import ``generative``: the judges come in from the composing layer as
callables ``(speed [m/s], dt [s]) -> P(careful)``:

- ``classifier``, the primary judge (``generative.classifier``: a logistic regression on the
  speed's shape at fixed instants of the movement and its duration). The ``legible`` mode
  steers by it;
- ``judge``, the second, independent one (``generative.style_judge``: gradient-boosted trees on
  timing and smoothness statistics). Nothing steers by it: it is the check that a movement
  chosen to please the first judge has kept the style and not only fooled one model.

A judge returns NaN for a movement it cannot read (too short to measure): such a reading is
None here. Legibility is P(requested style): P(careful) for a careful movement, 1 - P(careful) for a
not-careful one. Every movement is judged on the same kind of signal, the hand's speed
sampled uniformly: the desired profile at ``READ_DT``, the planned one at the control rate, the
executed one at the simulation's record rate (``tracking``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from gesto.planning.errors import InvalidArgument
from gesto.planning.profile import DesiredMotion
from gesto.styles import STYLES

Classifier = Callable[[np.ndarray, float], float]  # (speed [m/s], dt [s]) -> P(careful)
READ_DT = 0.01  # [s]: the desired profile is judged sampled at this period


def check_style(style) -> str:
    if style not in STYLES:
        raise InvalidArgument(f"legibility needs style 'careful' or 'not_careful', got "
                              f"{style!r}")
    return style


def legibility(p_careful: float, style: str) -> float:
    """P(``style``) from P(careful)."""
    p = float(p_careful)
    return p if check_style(style) == "careful" else 1.0 - p


@dataclass(frozen=True)
class Reading:
    """P(requested style) of one movement by each judge (None if not given, or where the
    judge cannot read the movement)."""

    classifier: float | None
    style_judge: float | None

    def as_dict(self) -> dict:
        return {"classifier": self.classifier, "style_judge": self.style_judge}


def read(speed: np.ndarray, dt: float, style: str, classifier: Classifier,
         judge: Classifier | None = None) -> Reading:
    """Both judges' legibility of the speed series ``speed`` [m/s] sampled every ``dt`` [s]."""
    def one(predict):
        if predict is None:
            return None
        value = legibility(predict(speed, dt), style)
        return value if np.isfinite(value) else None

    return Reading(one(classifier), one(judge))


def desired_speed(desired: DesiredMotion) -> tuple[np.ndarray, float]:
    """The desired speed sampled uniformly every ``READ_DT`` (its own time stamps are not
    uniform across the ramps to rest), ending at rest."""
    time = np.arange(0.0, desired.duration + READ_DT, READ_DT)
    return desired.speed_at(time), READ_DT
