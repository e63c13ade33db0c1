"""A synthesized stand-in for the paper's human transport recording.

The recording the paper trained on (1001 hand movements carrying a glass, 22 Hz, active
infrared markers; Garello, Lastrico et al.) is not public. This module synthesizes a
stand-in with the same counts, rate and labels, from published findings on human arm
kinematics. It is a plausible dataset, not a measured one: figures computed on it say
how well the model learns *this* distribution, not how people move.

What it follows, and from where:

* Bell-shaped, asymmetric speed profiles. Each stroke is a lognormal speed impulse, the
  kinematic theory of rapid movements (Plamondon 1995, "A kinematic theory of rapid human
  movements", Biol. Cybern. 72:295-320; Plamondon et al. 2014, "Recent developments in the
  study of rapid human movements with the kinematic theory", Pattern Recognit. Lett.
  35:225-235). A small log-time spread ``sigma`` gives the near-symmetric bell of the
  minimum-jerk model (Flash & Hogan 1985, J. Neurosci. 5:1688-1703); a larger one skews
  the profile to an early peak and a long deceleration.
* Duration grows with amplitude and precision demand, Fitts' law (Fitts 1954, J. Exp.
  Psychol. 47:381-391): ``T = a + b log2(2 D / W)``. A full glass leaves a smaller
  tolerance ``W`` (spilling), so careful movements last longer.
* Precision and fragility lengthen the deceleration phase rather than scaling the whole
  movement (MacKenzie et al. 1987, Q. J. Exp. Psychol. 39A:629-647; Marteniuk et al.
  1987, Can. J. Psychol. 41:365-378): careful strokes get a larger ``sigma``.
* Corrective submovements near the end are more frequent under precision demands (Meyer
  et al. 1988, Psychol. Rev. 95:340-370): a second, small lognormal stroke, more often in
  careful movements.
* Carefulness is visible in the hand's kinematics while the object's weight barely is
  (Lastrico et al. 2021, "Careful with That! Observation of Human Movements to Estimate
  Objects Properties", HFR 2021, arXiv:2103.01555): the heavy glass (667 g against 167 g)
  only slows movements slightly (a few percent, as mass effects on transport kinematics
  reported by Eastough & Edwards 2007, Exp. Brain Res. 176:193-198).
* Variability: per participant (overall speed, how much slower they get when careful,
  profile skew), per repetition (duration, amplitude, direction: left or right, lower or
  higher shelf, the heterogeneity the paper describes), a curved hand path, and marker
  noise (0.5 mm RMS per axis, the order of active-marker optical systems).
* Segmentation from rest to rest: from one sample before the speed exceeds 5 % of its
  peak to one sample after it falls below, sampled at 22 Hz with a random phase.

The stand-in stores hand positions ``x, y, z``; the loader derives the speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import ndtr

from gesto.generative.dataset import Movement
from gesto.generative.features import REST_FRACTION

SAMPLE_RATE = 22.0
"""Hz, the paper's marker rate."""
COUNTS: dict[tuple[str, str], int] = {
    ("not_careful", "light"): 248,
    ("not_careful", "heavy"): 251,
    ("careful", "light"): 254,
    ("careful", "heavy"): 248,
}
"""Movements per (style, weight), as in the paper's dataset description."""


@dataclass(frozen=True)
class SynthesisConfig:
    """Parameters of the stand-in. Lengths in m, times in s.

    Fitts: ``T = fitts_a + fitts_b log2(2 D / W)`` with ``W`` the tolerance per style.
    """

    participants: int = 15
    distance_range: tuple[float, float] = (0.22, 0.55)
    fitts_a: float = 0.35
    fitts_b: float = 0.25
    tolerance_not_careful: float = 0.10
    tolerance_careful: float = 0.02
    heavy_slowdown: float = 1.05
    repetition_duration_sd: float = 0.10  # log scale
    participant_speed_sd: float = 0.12  # log scale
    participant_care_sd: float = 0.10  # log scale
    sigma_not_careful: float = 0.19
    sigma_careful: float = 0.36
    sigma_heavy_shift: float = 0.01
    sigma_repetition_sd: float = 0.03
    sigma_participant_sd: float = 0.025
    corrective_probability_not_careful: float = 0.12
    corrective_probability_careful: float = 0.5
    corrective_share: tuple[float, float] = (0.03, 0.10)
    path_bulge: tuple[float, float] = (0.04, 0.15)
    marker_noise: float = 0.0005
    sample_rate: float = SAMPLE_RATE


def _lognormal_speed(t: np.ndarray, distance: float, t0: float, mu: float, sigma: float):
    """Speed [m/s] and distance covered [m] of one lognormal stroke at times ``t`` [s]."""
    lag = np.maximum(t - t0, 1e-12)
    z = (np.log(lag) - mu) / sigma
    speed = np.where(
        t > t0, distance / (sigma * np.sqrt(2 * np.pi) * lag) * np.exp(-0.5 * z * z), 0
    )
    covered = np.where(t > t0, distance * ndtr(z), 0.0)
    return speed, covered


def _stroke_mu(duration: float, sigma: float) -> float:
    """``mu`` such that the stroke's +-2.5 sigma span in log time lasts ``duration`` [s]."""
    return float(np.log(duration / (2.0 * np.sinh(2.5 * sigma))))


def synthesize_movement(
    rng: np.random.Generator,
    config: SynthesisConfig,
    movement_id: str,
    participant: dict,
    style: str,
    weight: str,
) -> Movement:
    """One rest-to-rest movement with noisy marker positions at ``config.sample_rate``."""
    careful = style == "careful"
    distance = rng.uniform(*config.distance_range)
    tolerance = config.tolerance_careful if careful else config.tolerance_not_careful
    duration = config.fitts_a + config.fitts_b * np.log2(2 * distance / tolerance)
    duration *= participant["slowness"] * (participant["care"] if careful else 1.0)
    if weight == "heavy":
        duration *= config.heavy_slowdown
    duration *= np.exp(rng.normal(0.0, config.repetition_duration_sd))

    sigma = (config.sigma_careful if careful else config.sigma_not_careful) + participant["skew"]
    sigma += config.sigma_heavy_shift if weight == "heavy" else 0.0
    sigma = float(np.clip(sigma + rng.normal(0.0, config.sigma_repetition_sd), 0.15, 0.6))

    corrective = rng.uniform() < (
        config.corrective_probability_careful
        if careful
        else config.corrective_probability_not_careful
    )
    share = rng.uniform(*config.corrective_share) if corrective else 0.0
    mu = _stroke_mu(duration, sigma)
    peak_time = np.exp(mu - sigma**2)
    strokes = [(distance * (1.0 - share), 0.0, mu, sigma)]
    if corrective:
        # The correction starts during the primary stroke's deceleration (Meyer et al.).
        start = peak_time + rng.uniform(0.35, 0.7) * (np.exp(mu + 2.5 * sigma) - peak_time)
        sigma2 = rng.uniform(0.2, 0.3)
        strokes.append((distance * share, start, _stroke_mu(rng.uniform(0.3, 0.5), sigma2), sigma2))

    dt = 1.0 / config.sample_rate
    horizon = max(s[1] + np.exp(s[2] + 4.0 * s[3]) for s in strokes) + 2 * dt
    t = rng.uniform(-dt, 0.0) + np.arange(-2, int(horizon / dt) + 3) * dt
    speed = np.zeros_like(t)
    covered = np.zeros_like(t)
    for stroke in strokes:
        v, s = _lognormal_speed(t, *stroke)
        speed += v
        covered += s

    # Hand path: a straight segment towards a shelf (left/right, lower/higher) bent into a
    # lifting arc; arc length parameter is the covered distance.
    azimuth = rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 1.4)
    elevation = rng.uniform(-0.35, 0.35)
    direction = np.array(
        [
            np.cos(elevation) * np.cos(azimuth),
            np.cos(elevation) * np.sin(azimuth),
            np.sin(elevation),
        ]
    )
    up = np.array([0.0, 0.0, 1.0]) - direction[2] * direction
    up /= np.linalg.norm(up)
    bulge = rng.uniform(*config.path_bulge) * distance
    start = np.array([0.35, -0.1, 0.8]) + rng.normal(0.0, 0.05, size=3)
    phase = np.pi * covered / distance
    position = start + np.outer(covered, direction) + np.outer(bulge * np.sin(phase), up)
    # Tangential speed of the bent path: |dp/ds| * ds/dt.
    stretch = np.sqrt(1.0 + (bulge * np.pi / distance * np.cos(phase)) ** 2)
    tangential = stretch * speed

    segment = np.flatnonzero(tangential >= REST_FRACTION * tangential.max())
    first, last = max(segment[0] - 1, 0), min(segment[-1] + 1, t.size - 1)
    position = position[first : last + 1] + rng.normal(
        0.0, config.marker_noise, (last - first + 1, 3)
    )
    time = np.arange(last - first + 1) * dt
    velocity = np.gradient(position, time, axis=0)
    return Movement(
        movement_id=movement_id,
        participant=participant["id"],
        style=style,
        weight=weight,
        time=time,
        speed=np.linalg.norm(velocity, axis=1),
        position=position,
    )


def synthesize_dataset(seed: int = 0, config: SynthesisConfig | None = None) -> list[Movement]:
    """The stand-in dataset: ``sum(COUNTS.values())`` = 1001 movements, ids ``m0001``...

    Movements are spread evenly over participants within each (style, weight) condition,
    and listed participant by participant. Same seed, same movements.
    """
    config = config or SynthesisConfig()
    rng = np.random.default_rng(seed)
    participants = [
        {
            "id": f"p{i + 1:02d}",
            "slowness": float(np.exp(rng.normal(0.0, config.participant_speed_sd))),
            "care": float(np.exp(rng.normal(0.0, config.participant_care_sd))),
            "skew": float(rng.normal(0.0, config.sigma_participant_sd)),
        }
        for i in range(config.participants)
    ]
    trials: list[tuple[int, str, str]] = []
    for (style, weight), count in COUNTS.items():
        owners = np.resize(rng.permutation(config.participants), count)
        trials += [(int(p), style, weight) for p in owners]
    order = rng.permutation(len(trials))
    trials = sorted((trials[i] for i in order), key=lambda trial: trial[0])
    return [
        synthesize_movement(rng, config, f"m{k + 1:04d}", participants[p], style, weight)
        for k, (p, style, weight) in enumerate(trials)
    ]


def dataset_comments(seed: int) -> tuple[str, ...]:
    """Header comments written into the stand-in's file."""
    return (
        "gesto human object-transport movements: a SYNTHESIZED STAND-IN, not a recording.",
        "The paper's 22 Hz recording is not public; see generative/synthesize.py for the",
        f"published kinematics this follows. Generated by `gesto dataset --seed {seed}`.",
        "Columns: movement_id, participant, style, weight, time [s], x, y, z [m].",
    )
