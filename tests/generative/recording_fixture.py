"""A small synthesized copy of the public motion-capture layout, with its ground truth.

``write_fixture(root)`` writes ``root/mocap/<participant>/<trial>.csv`` as the Multi-modal
Objects Manipulation Dataset lays them out (``ID``, ``timestamp_yarp``, 15 markers x
``x, y, z, visibility``) and ``root/annotation.csv`` (a copy of the shipped annotation).

Each trial: rest, reach to the glass, a pause while grasping, the transport, a pause while
releasing, the return, rest. Each stroke is a lognormal speed impulse along a lifted arc,
its duration from Fitts' law and its log-time spread from the style, with the parameters
of ``generative.synthesize.SynthesisConfig``. A rigid hand carries markers 1-3 (whose
centroid is the hand point) and the watch markers 4, 5, 6, 15 and turns a little while
moving; markers 7-10 are static, 11-14 never seen. Samples at 100-120 Hz, YARP time stamps
around 1.7e9 s with jitter, a few duplicated and swapped rows, 0.4 mm marker noise,
positions in millimetres in a frame that is not z-up. Short occlusions everywhere, and:

* ``P01`` trial 19: the hand markers lost for 0.7 s at rest before the reach (kept);
* ``P01`` trial 22: 0.12 s of rows dropped inside the transport (filled, kept);
* ``P02`` trial 21: markers 1-6 and 15 lost for 0.5 s mid-transport (skipped, occlusion);
* ``P03`` trial 18: marker 1 lost for 0.6 s mid-transport (kept, with marker 3 alone).

Every trial draws from its own seeded generator, so a subset of trials or participants, or
the same trials in metres, gives the same movements.
"""

from __future__ import annotations

import itertools
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.special import ndtr

from gesto.generative.features import crossing_span
from gesto.generative.recordings import ANNOTATION, COLUMNS, load_annotation
from gesto.generative.synthesize import SynthesisConfig

PARTICIPANTS = ("P01", "P02", "P03")
TRIALS = (1, 2, *range(17, 25))
"""Two Familiarization trials, then Block 1 - repetition 1's first eight (each of the four
weight x carefulness conditions twice)."""
RATES = {"P01": 100.0, "P02": 120.0, "P03": 110.0}
FILE_NAMES = {"P01": "P01_trial{n}.csv", "P02": "trial_{n:02d}.csv", "P03": "P3_T{n}.csv"}
MARKER_NOISE_MM = 0.4
JITTER_S = 0.0015
YARP_START = 1.7e9

# Hand frame [mm]: x towards the fingers, y towards the thumb, z out of the back of the hand.
_LOCAL = {
    1: (35.0, 25.0, 10.0),
    2: (30.0, -30.0, 8.0),
    3: (-5.0, 0.0, 15.0),
    4: (-60.0, 22.0, 18.0),
    5: (-60.0, -22.0, 18.0),
    6: (-65.0, 28.0, -12.0),
    15: (-65.0, -28.0, -12.0),
}
_CENTRE = np.mean([_LOCAL[k] for k in (1, 2, 3)], axis=0)
LOCAL_OFFSETS = {k: (np.array(v) - _CENTRE) / 1000.0 for k, v in _LOCAL.items()}
"""Marker offsets [m] from the hand point, the centroid of markers 1-3."""
STATIC = {k: np.array([0.2 + 0.1 * k, 0.3 - 0.05 * k, 0.0]) for k in range(7, 11)}
CAPTURE_ROTATION = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
"""World (z up) to capture frame: the capture's up is -y."""
CAPTURE_OFFSET_MM = np.array([-350.0, 1100.0, 2400.0])

SHELF_Y = {"far left": 0.45, "left": 0.2, "right": -0.2, "far right": -0.45}
SHELF_Z = {"high": 0.35, "low": 0.15}
SCALE = np.array([0.40, 0.0, 0.05])
REST = np.array([0.10, -0.30, 0.02])


@dataclass(frozen=True)
class Truth:
    """A transport the loader should find: the 5 %-of-peak span [s] and peak [m/s] of
    the true hand-point speed, and the marker set it should use."""

    movement_id: str
    participant: str
    trial: int
    style: str
    weight: str
    duration: float
    peak_speed: float
    markers: tuple[int, ...]


@dataclass(frozen=True)
class Fixture:
    root: Path
    mocap: Path
    annotation: Path
    truths: dict[str, Truth]
    skipped: dict[str, str]
    """movement id -> expected ``SkippedTrial.kind``."""
    files: dict[str, Path]


@dataclass(frozen=True)
class _Stroke:
    start: np.ndarray  # (3,) m
    end: np.ndarray
    t0: float
    mu: float
    sigma: float
    bulge: float  # m, height of the lifting arc at mid-path

    def progress(self, t: np.ndarray) -> np.ndarray:
        """Share of the path covered at times ``t``, the lognormal's cumulative."""
        lag = np.maximum(t - self.t0, 1e-12)
        return np.where(t > self.t0, ndtr((np.log(lag) - self.mu) / self.sigma), 0.0)

    @property
    def begin(self) -> float:
        return self.t0 + float(np.exp(self.mu - 3.5 * self.sigma))

    @property
    def finish(self) -> float:
        return self.t0 + float(np.exp(self.mu + 3.5 * self.sigma))


def _stroke(start, end, begin: float, duration: float, sigma: float, bulge: float) -> _Stroke:
    """A stroke whose +-2.5 sigma span lasts ``duration`` and that starts moving at ``begin``."""
    mu = float(np.log(duration / (2.0 * np.sinh(2.5 * sigma))))
    t0 = begin - float(np.exp(mu - 3.5 * sigma))
    return _Stroke(np.asarray(start), np.asarray(end), t0, mu, sigma, bulge)


def _path(stroke: _Stroke, t: np.ndarray) -> np.ndarray:
    """Displacement [m] (N, 3) of a stroke at times ``t``: the chord bent upwards."""
    f = stroke.progress(t)
    up = np.array([0.0, 0.0, 1.0])
    return np.outer(f, stroke.end - stroke.start) + np.outer(stroke.bulge * np.sin(np.pi * f), up)


def _fitts(config: SynthesisConfig, distance: float, tolerance: float) -> float:
    return config.fitts_a + config.fitts_b * np.log2(2.0 * distance / tolerance)


@dataclass(frozen=True)
class _Trial:
    strokes: tuple[_Stroke, _Stroke, _Stroke]  # reach, transport, return
    rest: np.ndarray
    yaw0: float
    length: float  # s

    def hand(self, t: np.ndarray) -> np.ndarray:
        """Hand point [m] (N, 3), world frame."""
        position = np.tile(self.rest, (t.size, 1))
        for stroke in self.strokes:
            position += _path(stroke, t)
        return position

    def rotations(self, t: np.ndarray) -> np.ndarray:
        """Hand orientation (N, 3, 3): turns while reaching, carrying and returning."""
        reach, carry, back = (s.progress(t) for s in self.strokes)
        yaw = self.yaw0 + 0.3 * (reach - back) + 0.25 * carry
        pitch = 0.15 * carry * (1.0 - back)
        cy, sy, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
        zero, one = np.zeros_like(t), np.ones_like(t)
        rz = np.stack(
            [
                np.stack([cy, -sy, zero], -1),
                np.stack([sy, cy, zero], -1),
                np.stack([zero, zero, one], -1),
            ],
            -2,
        )
        ry = np.stack(
            [
                np.stack([cp, zero, sp], -1),
                np.stack([zero, one, zero], -1),
                np.stack([-sp, zero, cp], -1),
            ],
            -2,
        )
        return rz @ ry

    def markers(self, t: np.ndarray) -> dict[int, np.ndarray]:
        """Every seen marker's position [m] (N, 3), world frame, without noise."""
        hand, rotations = self.hand(t), self.rotations(t)
        moving = {k: hand + rotations @ offset for k, offset in LOCAL_OFFSETS.items()}
        return moving | {k: np.tile(point, (t.size, 1)) for k, point in STATIC.items()}


def _design(rng: np.random.Generator, person: dict, info) -> _Trial:
    """The motion of one trial, from its annotation row."""
    config = SynthesisConfig()
    shelf = np.array([0.55, SHELF_Y[info.position.lower()], SHELF_Z[info.shelf_level.lower()]])
    glass, target = (shelf, SCALE) if info.object_position.lower() == "shelf" else (SCALE, shelf)
    glass = glass + rng.normal(0.0, 0.01, 3)
    target = target + rng.normal(0.0, 0.01, 3)
    rest = REST + person["rest"]
    careful = info.style == "careful"

    distance = float(np.linalg.norm(target - glass))
    tolerance = config.tolerance_careful if careful else config.tolerance_not_careful
    carry_time = _fitts(config, distance, tolerance) * person["slowness"]
    carry_time *= person["care"] if careful else 1.0
    carry_time *= config.heavy_slowdown if info.weight == "heavy" else 1.0
    carry_time *= float(np.exp(rng.normal(0.0, config.repetition_duration_sd)))
    sigma = config.sigma_careful if careful else config.sigma_not_careful
    sigma += config.sigma_heavy_shift if info.weight == "heavy" else 0.0

    def plain(start, end, begin):
        reach_time = _fitts(config, float(np.linalg.norm(end - start)), 0.1) * person["slowness"]
        return _stroke(start, end, begin, reach_time, 0.22, 0.05 * np.linalg.norm(end - start))

    reach = plain(rest, glass, rng.uniform(0.8, 1.1))
    carry = _stroke(
        glass, target, reach.finish + rng.uniform(0.45, 0.7), carry_time, sigma, 0.12 * distance
    )
    back = plain(target, rest, carry.finish + rng.uniform(0.45, 0.7))
    return _Trial((reach, carry, back), rest, rng.uniform(-0.3, 0.3), back.finish + 0.8)


def _truth(trial: _Trial, marker_set: tuple[int, ...]) -> tuple[float, float]:
    """5 %-of-peak span [s] and peak [m/s] of the true speed of the centroid of
    ``marker_set`` over the transport, from a 1 kHz evaluation."""
    carry = trial.strokes[1]
    t = np.arange(carry.begin - 0.3, carry.finish + 0.3, 0.001)
    markers = trial.markers(t)
    point = np.mean([markers[k] for k in marker_set], axis=0)
    speed = np.linalg.norm(np.gradient(point, 0.001, axis=0), axis=1)
    start, end = crossing_span(speed, 0.001)
    return end - start, float(speed.max())


def _occlusions(
    rng, trial: _Trial, key: tuple[str, int]
) -> list[tuple[tuple[int, ...], float, float]]:
    """(markers, start [s], end [s]) of every occlusion of one trial."""
    gaps = []
    edges = np.linspace(1.0, trial.length - 0.7, 4)
    for low, high in itertools.pairwise(edges):  # short, apart, not at the ends
        start = rng.uniform(low, high - 0.15)
        gaps.append(((int(rng.choice([1, 2, 3, 4, 5])),), start, start + rng.uniform(0.04, 0.12)))
    carry = trial.strokes[1]
    middle = carry.t0 + float(np.exp(carry.mu - carry.sigma**2))  # the peak
    if key == ("P01", 19):
        gaps.append(((1, 2, 3, 4, 5, 6, 15), 0.1, 0.8))
    if key == ("P02", 21):
        gaps.append(((1, 2, 3, 4, 5, 6, 15), middle - 0.25, middle + 0.25))
    if key == ("P03", 18):
        gaps.append(((1,), middle - 0.3, middle + 0.3))
    return gaps


def _rows(rng, trial: _Trial, rate: float, key, units: str) -> np.ndarray:
    """The file's table (rows, 62), in file order."""
    count = int(trial.length * rate)
    t = np.arange(count) / rate
    table = np.zeros((count, len(COLUMNS)))
    table[:, 0] = np.arange(count)
    jitter = np.clip(rng.normal(0.0, JITTER_S, count), -3 * JITTER_S, 3 * JITTER_S)
    table[:, 1] = YARP_START + rng.uniform(0.0, 1e5) + t + jitter
    occlusions = _occlusions(rng, trial, key)
    scale = 1000.0 if units == "mm" else 1.0
    positions = trial.markers(t)
    for k in range(1, 16):
        column = 2 + 4 * (k - 1)
        if 11 <= k <= 14:
            table[:, column + 3] = 1.0  # never seen, coordinates 0
            continue
        world = positions[k]
        capture = (world @ CAPTURE_ROTATION.T) * 1000.0 + CAPTURE_OFFSET_MM
        capture += rng.normal(0.0, MARKER_NOISE_MM, capture.shape)
        hidden = np.zeros(count, dtype=bool)
        for markers, start, end in occlusions:
            if k in markers:
                hidden |= (t >= start) & (t <= end)
        capture[hidden] = 0.0
        table[:, column : column + 3] = capture * (scale / 1000.0)
        table[:, column + 3] = hidden
    if key == ("P01", 22):  # rows lost inside the transport
        first = int(trial.strokes[1].t0 * rate + np.exp(trial.strokes[1].mu) * rate)
        table = np.delete(table, np.arange(first, first + round(0.12 * rate)), axis=0)
    for i in rng.choice(np.arange(5, len(table) - 5), 3, replace=False):
        table[[i, i + 1]] = table[[i + 1, i]]  # out of order
    repeats = rng.choice(len(table), max(1, len(table) // 100), replace=False)
    return np.insert(table, repeats, table[repeats], axis=0)  # repeated samples


def _write_csv(path: Path, table: np.ndarray, units: str) -> None:
    coordinate = "%.3f" if units == "mm" else "%.6f"
    row = ",".join(["%d", "%.6f"] + [coordinate, coordinate, coordinate, "%d"] * 15)
    # Formatting Python floats: several times faster than np.savetxt's numpy scalars.
    lines = [",".join(COLUMNS), *(row % tuple(values) for values in table.tolist())]
    path.write_text("\n".join(lines) + "\n")


def write_fixture(
    root: Path,
    participants: tuple[str, ...] = PARTICIPANTS,
    trials: tuple[int, ...] = TRIALS,
    units: str = "mm",
    seed: int = 0,
) -> Fixture:
    """Write the recordings under ``root/mocap`` and return what the loader should find."""
    root = Path(root)
    mocap = root / "mocap"
    annotation = root / "annotation.csv"
    root.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(ANNOTATION, annotation)
    table = load_annotation(annotation)
    truths, skipped, files = {}, {}, {}
    for participant in participants:
        index = PARTICIPANTS.index(participant)
        rng = np.random.default_rng([seed, index])
        person = {
            "slowness": float(np.exp(rng.normal(0.0, 0.12))),
            "care": float(np.exp(rng.normal(0.1, 0.05))),
            "rest": rng.normal(0.0, 0.02, 3),
        }
        folder = mocap / participant
        folder.mkdir(parents=True, exist_ok=True)
        for number in trials:
            rng = np.random.default_rng([seed, index, number])
            info = table[number]
            trial = _design(rng, person, info)
            path = folder / FILE_NAMES[participant].format(n=number)
            _write_csv(
                path, _rows(rng, trial, RATES[participant], (participant, number), units), units
            )
            movement_id = f"p{index + 1:02d}-t{number:03d}"
            files[movement_id] = path
            if info.familiarization:
                skipped[movement_id] = "familiarization"
                continue
            if (participant, number) == ("P02", 21):
                skipped[movement_id] = "occlusion"
                continue
            markers = (3,) if (participant, number) == ("P03", 18) else (1, 2, 3)
            duration, peak = _truth(trial, markers)
            truths[movement_id] = Truth(
                movement_id, participant, number, info.style, info.weight, duration, peak, markers
            )
    return Fixture(root, mocap, annotation, truths, skipped, files)
