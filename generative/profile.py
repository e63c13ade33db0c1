"""``SpeedProfile``: one end-effector (or hand) speed time series with its sample period."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gesto.generative.errors import InvalidCarefulness, InvalidProfile, UnknownStyle
from gesto.styles import STYLES  # index 0 not careful (c = 0), index 1 careful (c = 1)


def check_style(style: object) -> str:
    """Return ``style`` if it is one of ``STYLES``, else raise ``UnknownStyle``."""
    if not isinstance(style, str) or style not in STYLES:
        raise UnknownStyle(f"style {style!r} is not one of {', '.join(map(repr, STYLES))}")
    return style


def check_carefulness(carefulness: object) -> float:
    """Return ``carefulness`` as a float if it is a finite number in [0, 1]."""
    if isinstance(carefulness, bool) or not isinstance(carefulness, int | float | np.floating):
        raise InvalidCarefulness(f"carefulness {carefulness!r} is not a number in [0, 1]")
    value = float(carefulness)
    if not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise InvalidCarefulness(f"carefulness {carefulness!r} is outside [0, 1]")
    return value


def check_speed(speed: object, dt: object) -> tuple[np.ndarray, float]:
    """Validate a speed series and its sample period; return (float64 copy, dt).

    Args:
        speed: speed samples [m/s], shape (N,), N >= 2, finite and non-negative.
        dt: sample period [s], finite and positive.
    """
    if isinstance(dt, bool) or not isinstance(dt, int | float | np.floating):
        raise InvalidProfile(f"dt {dt!r} is not a number of seconds")
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0.0):
        raise InvalidProfile(f"dt {dt!r} s is not a positive, finite sample period")
    try:
        array = np.array(speed, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InvalidProfile(f"speed is not a numeric array: {error}") from None
    if array.ndim != 1:
        raise InvalidProfile(f"speed has shape {array.shape}, expected (N,)")
    if array.size < 2:
        raise InvalidProfile(f"speed has {array.size} sample(s), at least 2 are needed")
    if not np.all(np.isfinite(array)):
        index = int(np.flatnonzero(~np.isfinite(array))[0])
        raise InvalidProfile(f"speed[{index}] is {float(array[index])!r}, not a finite number")
    if np.any(array < 0.0):
        index = int(np.flatnonzero(array < 0.0)[0])
        raise InvalidProfile(f"speed[{index}] = {float(array[index])!r} m/s is negative")
    return array, dt


@dataclass(frozen=True, eq=False)
class SpeedProfile:
    """A speed profile sampled on a uniform grid.

    Attributes:
        dt: sample period [s].
        speed: speed magnitude [m/s], shape (N,), read-only, sample i at time i * dt.
        style: ``"careful"`` or ``"not_careful"``.
        carefulness: the carefulness in [0, 1] it was generated with (0 = not careful,
            1 = careful), or None for a recorded movement.

    ``duration`` is ``dt * (N - 1)``: the time from the first to the last sample.
    Compared by identity (``eq=False``): arrays have no single truth value.
    """

    dt: float
    speed: np.ndarray = field(repr=False)
    style: str
    carefulness: float | None = None

    def __post_init__(self) -> None:
        speed, dt = check_speed(self.speed, self.dt)
        speed.setflags(write=False)
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "dt", dt)
        check_style(self.style)
        if self.carefulness is not None:
            object.__setattr__(self, "carefulness", check_carefulness(self.carefulness))

    @property
    def duration(self) -> float:
        """Time from the first to the last sample [s]: ``dt * (len(speed) - 1)``."""
        return self.dt * (self.speed.size - 1)

    @property
    def time(self) -> np.ndarray:
        """Sample times [s], shape (N,), starting at 0."""
        return np.arange(self.speed.size) * self.dt

    @property
    def peak_speed(self) -> float:
        """Largest speed [m/s]."""
        return float(self.speed.max())

    @property
    def path_length(self) -> float:
        """Distance covered [m]: trapezoidal integral of the speed."""
        return float(np.trapezoid(self.speed, dx=self.dt))

    def __repr__(self) -> str:
        return (
            f"SpeedProfile(style={self.style!r}, carefulness={self.carefulness!r}, "
            f"dt={self.dt:.6g} s, n={self.speed.size}, duration={self.duration:.3f} s, "
            f"peak={self.peak_speed:.3f} m/s)"
        )
