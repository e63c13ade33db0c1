"""Stage 2: the paper's remapping of a speed profile onto a path of another length.

The duration is kept and the speeds are scaled so that the integral of speed over time equals
the path length. ``planning`` does not import ``generative``: a profile is anything with a
sample period ``dt`` [s] and a ``speed`` series [m/s] (``generative.SpeedProfile`` is one).

Three things are done to a profile here, once, for every retiming mode:

- **Rest is rest.** Speeds below ``REST_SPEED`` (a ten-thousandth) of the peak are set to
  zero: that is round-off (``sin(pi)``) or a noise floor, below anything an arm tracks (0.1
  mm/s for a 1 m/s peak), and a crawl at 1e-30 m/s would otherwise be timed as a crawl, on grid
  intervals too short for TOPP-RA's arithmetic. Consecutive samples at rest are a pause, whose
  time the plan keeps (``retiming.grid``).

- **Brought to rest.** A robot starts and ends a movement at rest, and the recorded human
  movements were cut where the hand's speed crossed 5% of its peak, so sampled profiles start
  and end at a few percent of their peak, not at zero. A profile that does not start (end) at
  rest gets a linear ramp from rest to its first speed (from its last speed to rest), at the
  acceleration ``2 peak / duration``: the mean acceleration of a symmetric bell from rest to
  its peak. A ramp therefore lasts ``(v_end / peak) * duration / 2``, a few percent of the
  movement for a sampled profile, and depends on neither the sample period nor the control
  rate. The ramps add time; the speeds are scaled afterwards, so the path length is covered.
- **Resampled when long.** Planning costs grow with the number of samples; a profile of more
  than ``MAX_PLANNED_SAMPLES`` samples is resampled, linearly in time, onto that many samples
  over its own duration (``DesiredMotion.resampled_from`` says so). Every profile the shipped
  generator draws, and a 10 s recording at 100 Hz, is planned as it is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np

from gesto.planning.errors import InvalidArgument
from gesto.robots.arrays import frozen

MIN_SAMPLES = 3
MAX_DURATION = 60.0  # [s]: a transport movement, not a day's work
MIN_DT = 1e-4  # [s]
MAX_PLANNED_SAMPLES = 1001  # longer profiles are resampled onto this many samples
RAMP_ACCELERATION = 2.0  # ramps to rest accelerate at this times peak / duration
REST_SPEED = 1e-4  # speeds below this fraction of the peak are rest


class Profile(Protocol):
    dt: float
    speed: np.ndarray


@dataclass(frozen=True)
class DesiredMotion:
    """Desired arc length s(t) [m] and speed v(t) [m/s] at the profile's own time stamps,
    from rest to rest (see the module docstring).

    ``time`` is the profile's sample times, shifted by the leading ramp, with the ramps' ends
    added: it is uniform at ``dt`` except across the ramps. ``ramps`` are the durations [s]
    of the ramps added at the start and at the end (0 where the profile was at rest).
    """

    time: np.ndarray  # [s], shape (k,), time[0] = 0
    speed: np.ndarray  # [m/s], shape (k,), speed[0] = speed[-1] = 0
    arc_length: np.ndarray  # [m], shape (k,), arc_length[-1] = length
    length: float  # [m]
    scale: float  # speed factor applied to the profile (length over the profile's own integral)
    dt: float = 0.0  # [s]: the profile's sample period (after resampling, if any)
    ramps: tuple[float, float] = (0.0, 0.0)
    resampled_from: int | None = None  # the profile's own sample count, when resampled

    @property
    def duration(self) -> float:
        return float(self.time[-1])

    def slowed(self, factor: float) -> DesiredMotion:
        """The same motion played ``factor`` (>= 1) times slower: every instant is ``factor``
        times later and every speed ``factor`` times lower, so the path is the same and the
        shape in normalized time (time to peak over duration, mean over peak) is unchanged."""
        return replace(self, time=frozen(self.time * factor), speed=frozen(self.speed / factor),
                       dt=self.dt * factor,
                       ramps=(self.ramps[0] * factor, self.ramps[1] * factor))

    def speed_at(self, t) -> np.ndarray:
        """Desired speed at times ``t`` [s], linear between samples and 0 outside."""
        return np.interp(t, self.time, self.speed, left=0.0, right=0.0)


def check_profile(dt, speed) -> tuple[float, np.ndarray]:
    """``(dt, speed)`` as floats, or ``InvalidArgument`` naming what is wrong and where."""
    if isinstance(dt, bool) or not isinstance(dt, int | float | np.floating) \
            or not np.isfinite(dt) or dt < MIN_DT:
        raise InvalidArgument(f"profile dt must be a finite number of at least {MIN_DT} s, "
                              f"got {dt!r}")
    try:
        values = np.asarray(speed, dtype=float)
    except (TypeError, ValueError):
        raise InvalidArgument("profile speed must be a list of numbers [m/s]") from None
    if values.ndim != 1:
        raise InvalidArgument(f"profile speed must be one series, got shape {values.shape}")
    if values.size < MIN_SAMPLES:
        raise InvalidArgument(f"profile speed needs at least {MIN_SAMPLES} samples, got "
                              f"{values.size}")
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise InvalidArgument(f"profile speed[{bad[0]}] is {float(values[bad[0]])!r}; speeds "
                              f"must be finite")
    negative = np.flatnonzero(values < 0)
    if negative.size:
        raise InvalidArgument(f"profile speed[{negative[0]}] is {float(values[negative[0]])!r} "
                              f"m/s; speeds must be non-negative")
    duration = float(dt) * (values.size - 1)
    if duration > MAX_DURATION:
        raise InvalidArgument(f"profile lasts {duration:.1f} s, more than {MAX_DURATION:.0f} s")
    return float(dt), values


def rescale(profile: Profile, length: float) -> DesiredMotion:
    """Scale ``profile`` so it covers ``length`` [m] in its own duration (the paper's remap),
    resampled when long and brought to rest at both ends (see the module docstring)."""
    dt, speed = check_profile(profile.dt, profile.speed)
    if not np.isfinite(length) or length <= 0:
        raise InvalidArgument(f"length must be a positive number of metres, got {length!r}")
    if not np.any(speed > 0):
        raise InvalidArgument("profile speed is zero throughout: it covers no distance")
    time = np.arange(speed.size) * dt
    resampled_from = None
    if speed.size > MAX_PLANNED_SAMPLES:
        resampled_from = int(speed.size)
        duration = float(time[-1])
        time = np.linspace(0.0, duration, MAX_PLANNED_SAMPLES)
        speed = np.interp(time, np.arange(resampled_from) * dt, speed)
        dt = duration / (MAX_PLANNED_SAMPLES - 1)
    peak = float(speed.max())
    # Shape first, amplitude last: speeds near the float maximum stay finite when integrated.
    unit = np.where(speed < REST_SPEED * peak, 0.0, speed / peak)
    time, unit, ramps = to_rest(time, unit)
    travelled = np.concatenate([[0.0], np.cumsum(0.5 * (unit[1:] + unit[:-1]) * np.diff(time))])
    factor = float(length) / float(travelled[-1]) if travelled[-1] > 0 else math.inf
    if not math.isfinite(factor):
        raise InvalidArgument("profile speed is zero throughout: it covers no distance")
    arc = travelled * factor
    arc[-1] = float(length)  # exact, not up to round-off
    return DesiredMotion(
        time=frozen(time),
        speed=frozen(unit * factor),
        arc_length=frozen(arc),
        length=float(length),
        scale=factor / peak,
        dt=float(dt),
        ramps=ramps,
        resampled_from=resampled_from,
    )


def to_rest(time: np.ndarray, speed: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    """``(time, speed, ramps)``: the profile with a linear ramp from rest before its first
    sample and to rest after its last one, where it is not at rest there (module docstring)."""
    duration = float(time[-1] - time[0])
    peak = float(speed.max())
    acceleration = RAMP_ACCELERATION * peak / duration
    lead = float(speed[0]) / acceleration
    tail = float(speed[-1]) / acceleration
    if lead > 0:
        time = np.concatenate([[0.0], time + lead])
        speed = np.concatenate([[0.0], speed])
    if tail > 0:
        time = np.append(time, time[-1] + tail)
        speed = np.append(speed, 0.0)
    return time, speed, (lead, tail)
