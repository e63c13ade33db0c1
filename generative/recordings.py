"""Read the public motion-capture recordings of glass transports directly.

The Multi-modal Objects Manipulation Dataset (Lastrico et al.; loaders and annotation in
the public repository ``lindalastrico/objectsManipulationDataset``, recordings hosted
elsewhere) has 15 participants performing the same 80 trials: reach for a glass, carry it
to a shelf or a scale, return to rest. ``load_recordings`` turns a downloaded copy of its
motion-capture folder into a ``generative.dataset.Dataset``: one rest-to-rest transport per
trial, hand speed on the 22 Hz grid of the seed paper, labelled from the trial annotation.

Using a downloaded copy
-----------------------
Convert once, train many times::

    gesto dataset --from-recordings /path/to/mocap --out data.csv.gz
    gesto train --data data.csv.gz

or read the folder on every run (``gesto train --data /path/to/mocap``; ``load_any`` picks
the reader from the path). ``/path/to/mocap`` is the folder that holds one folder per
participant. In Python: ``load_recordings(path)`` returns a ``RecordingsDataset`` (a
``Dataset``) whose ``report`` lists the trials used and those skipped, with the reason.

Layout read
-----------
``DIR/<participant>/<trial>.csv``: one folder per participant (its name becomes the
movement's ``participant``; names starting with ``.`` or ``_``, such as ``__MACOSX``, are
ignored), one CSV per trial. Columns ``ID``, ``timestamp_yarp`` [s], then ``mkrK_x,
mkrK_y, mkrK_z, mkrK_visibility`` for K = 1..15; a file without a header line is read in
that documented order. ``ID`` is not used: the time stamps order the samples. A marker is
missing where its visibility is not 0, where a coordinate is empty, NaN or infinite, or
where it sits at exactly (0, 0, 0) (what capture software writes for a lost marker). The
trial number is the last number in the file name when every file of the folder has a
distinct one (numbers from 0 are taken as zero-based), else the file's place in natural
sort order (``trial2`` before ``trial10``). Movement ids are ``p03-t017``: ``p`` and the
folder name's number when every folder has a distinct one, else the folder name. The
annotation (``ANNOTATION``, a copy of the dataset's ``trialSequence.xlsx``, or
``annotation=``) maps the trial number to weight (W1 light, W2 heavy), carefulness (C
careful, NC not careful) and block; the 16 Familiarization trials are skipped unless
``include_familiarization``.

Choices, and why
----------------
* **Hand point**: the centroid of markers 1, 2, 3 (index and little-finger MCP joints,
  third metacarpal): the back of the hand, which carries the glass, and the mean of three
  markers has sqrt(3) times less noise. The watch markers (4, 5, 6, 15) sit on the wrist
  and the straps, which slide. One marker set is used for the whole trial, never switched
  from sample to sample, since the centroid of another set is another point and switching
  would make the position jump: the set seen longest after gap filling, in the order of
  ``MARKER_SETS`` when equally seen ((1, 2, 3), then 3 alone, then the MCP midpoint, then
  the watch dial at the wrist, 4 and 5). ``UsedTrial.markers`` says which.
* **Gaps**: a marker missing for at most ``MAX_GAP_S`` = 0.2 s (from the last sample it
  was seen to the next) is filled by a PCHIP interpolant through its seen samples
  (``scipy.interpolate.PchipInterpolator``: shape-preserving, no overshoot, Fritsch &
  Carlson 1980, SIAM J. Numer. Anal. 17:238-246). 0.2 s is about one period at the
  low-pass cutoff below, so a gap that short hides little the filter would keep, while
  the error of interpolated gaps grows quickly with their length (Howarth & Callaghan
  2010, Comput. Methods Biomech. Biomed. Eng. 13:847-855). Dropped rows count as gaps.
  A longer gap is bridged only to find the phases; a trial with one inside the transport
  is skipped (reason ``occlusion``).
* **Units**: not stated by the dataset. ``units="auto"`` takes millimetres when the hand
  markers' range of motion over the trial exceeds ``MM_RANGE_THRESHOLD`` = 5 (a seated
  person's hand moves at most about 1.5 m, and a transport moves the glass by more than
  5 cm = 50 mm), else metres; ``units="mm"`` or ``"m"`` forces it. Positions are returned
  in metres **in the capture frame** (which is not z-up: the loaders plot x, -y, -z); the
  speed does not depend on the frame.
* **Time**: YARP time stamps are arrival times, irregular and possibly repeated or out of
  order. Samples are sorted by time stamp (stable) and samples with the same stamp are
  averaged. The hand point is put by PCHIP on a uniform grid at ``k`` x 22 Hz (``k``: the
  smallest making it at least the capture rate), low-passed there, and every ``k``-th
  sample kept: the 22 Hz grid of the seed paper, starting at the trial's first time stamp.
* **Low-pass**: a 2nd-order Butterworth run forward and backward (``scipy.signal.butter``
  and ``sosfiltfilt``: zero phase, 4th order overall) at ``CUTOFF_HZ`` = 6 Hz, the usual
  choice for limb kinematics (Winter 2009, Biomechanics and Motor Control of Human
  Movement, 4th ed., Wiley, ch. 3). The design frequency is divided by 0.802 so that the
  two passes together are -3 dB at 6 Hz (Winter 2009; Robertson & Dowling 2003,
  J. Electromyogr. Kinesiol. 13:569-573). 6 Hz keeps the few-hertz content of a transport
  and is well below the 11 Hz Nyquist frequency of the 22 Hz grid, so the decimation does
  not alias. Speed is the norm of the central-difference velocity (``np.gradient``).
* **Segmentation** (``transport_segment``): a trial is reach, grasp, transport, release,
  return. The hand is *moving* where its speed is at least ``REST_FRACTION`` (5 %) of the
  trial's peak; moving stretches separated by a dip shorter than ``MIN_REST_S`` = 0.15 s
  are merged (noise around the threshold, or a pause too short to be a grasp); a stretch
  is a *phase* if it also reaches ``PHASE_PEAK_FRACTION`` = 15 % of the peak and lasts
  ``MIN_PHASE_S`` = 0.2 s (hysteresis: enter at 15 %, leave at 5 %, so posture
  adjustments are not phases). Of the phases, the three covering the most distance are
  reach, transport and return; the middle one in time is the transport. Between the
  slowest samples of the rests either side of it (so that the tails of the reach and the
  return are left out), the transport is cut rest to rest as everywhere in the project
  (``generative.features.rest_to_rest``: from one sample before the speed rises above
  5 % of the transport's own peak to one sample after it falls below). Fewer
  than three phases: skipped (``segmentation``). A transport shorter than
  ``MIN_TRANSPORT_S`` or longer than ``MAX_TRANSPORT_S``, faster than
  ``MAX_PEAK_SPEED`` or moving the hand by less than ``MIN_TRANSPORT_M`` is skipped
  (``implausible``: usually a wrong phase or a marker glitch).
* **Annotation checks**: labels come from the annotation by trial number, so a folder
  whose files are not in trial order gets wrong labels. The report warns when a
  participant's careful transports are not slower than the not-careful ones (carefulness
  shows in the duration), and when files and annotation do not match one to one.
* **Movement arrays**: time ``0, 1/22, ...`` s; position (N, 3) m; speed (N,) m/s, the
  central differences of that position (one-sided at the ends), exactly what
  ``load_dataset`` derives from the ``x, y, z`` of a converted file. ``Dataset.dt`` is 1/22 s.
  ``Dataset.sha256`` hashes the sorted relative paths and contents of the trial files
  read and the annotation; the options are not part of it.

Not handled: marker swaps and ghost markers (a spike shows as an implausible speed), the
inertial and camera files.
"""

from __future__ import annotations

import csv
import hashlib
import math
import re
import statistics
from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.signal import butter, sosfiltfilt
from tqdm import tqdm

from gesto.generative.dataset import MIN_SAMPLES, Dataset, Movement, load_dataset, read_text
from gesto.generative.errors import GenerativeError, InvalidDataset
from gesto.generative.features import REST_FRACTION, rest_to_rest

SAMPLE_RATE = 22.0
"""Hz, the grid of the returned movements (the seed paper's rate)."""
DT = 1.0 / SAMPLE_RATE
ANNOTATION = Path(__file__).parent / "data" / "objects_manipulation_trials.csv"
"""The shipped copy of the dataset's trial annotation (80 trials)."""
MARKER_COUNT = 15
TIME_COLUMN = "timestamp_yarp"
COLUMNS = (
    "ID",
    TIME_COLUMN,
    *(f"mkr{k}_{c}" for k in range(1, MARKER_COUNT + 1) for c in ("x", "y", "z", "visibility")),
)
"""The documented column order (62 columns), used for files without a header line."""
MARKER_SETS: tuple[tuple[int, ...], ...] = ((1, 2, 3), (3,), (1, 2), (4, 5))
"""Hand-point candidates, preferred first: centroid of the three hand markers, the third
metacarpal alone, the midpoint of the two MCP joints, the watch dial at the wrist."""
USED_MARKERS = tuple(sorted({k for markers in MARKER_SETS for k in markers}))
MAX_GAP_S = 0.2
"""Longest marker gap [s] that is filled by interpolation."""
CUTOFF_HZ = 6.0
"""Low-pass cutoff [Hz] (-3 dB of the forward-backward filter)."""
DUAL_PASS_CORRECTION = 0.802
"""(sqrt(2) - 1) ** 0.25: a 2nd-order Butterworth run twice is -3 dB at 0.802 of its
design frequency (Winter 2009)."""
MM_RANGE_THRESHOLD = 5.0
"""A hand range of motion above this, in file units, means the file is in millimetres."""
MIN_REST_S = 0.15
"""s; moving stretches separated by a shorter dip below 5 % of the peak are one."""
MIN_PHASE_S = 0.2
"""s; shortest movement phase."""
PHASE_PEAK_FRACTION = 0.15
"""A movement phase reaches this fraction of the trial's peak speed."""
MIN_TRANSPORT_S = 0.25
MAX_TRANSPORT_S = 8.0
"""s; the plausible rest-to-rest durations of a transport."""
MAX_PEAK_SPEED = 4.0
"""m/s; human hand transports peak well below (about 0.3 to 2 m/s)."""
MIN_TRANSPORT_M = 0.05
"""m; shortest plausible distance from the transport's start to its end."""
MAX_TRIAL_S = 120.0
"""A trial whose time stamps span longer is taken as a clock glitch, not read further."""
MIN_COVERAGE = 0.5
"""Fewest share of samples in which the chosen hand markers are seen (after filling)."""
REPEATED_STAMPS_WARNING = 0.05
"""Share of samples repeating a time stamp above which the report warns."""
UNITS = ("auto", "mm", "m")
SKIP_KINDS = (
    "familiarization",
    "occlusion",
    "segmentation",
    "implausible",
    "too short",
    "time stamps",
)
"""The ``SkippedTrial.kind`` values."""
WEIGHT_CODES = {"w1": "light", "w2": "heavy"}
CAREFULNESS_CODES = {"c": "careful", "nc": "not_careful"}
ANNOTATION_COLUMNS = ("block", "trial", "weight", "carefulness")


# --------------------------------------------------------------------------- annotation


@dataclass(frozen=True)
class TrialInfo:
    """One row of the annotation; ``style``/``weight`` already in the project's words."""

    trial: int
    block: str
    weight: str
    style: str
    object_position: str = ""
    shelf_level: str = ""
    position: str = ""

    @property
    def familiarization(self) -> bool:
        return self.block.strip().lower().startswith("familiar")


def load_annotation(path: str | Path | None = None) -> dict[int, TrialInfo]:
    """The trial annotation (the shipped copy when ``path`` is None), by trial number.

    Raises:
        InvalidDataset: naming file, row and column, for a missing column, a trial number
            that is not a positive integer or repeats, an unknown weight or carefulness.
    """
    path = Path(ANNOTATION if path is None else path)
    rows = [
        (number, row)
        for number, row in enumerate(csv.reader(read_text(path).splitlines()), start=1)
        if any(cell.strip() for cell in row)
    ]
    if not rows:
        raise InvalidDataset(f"{path}: empty annotation")
    header_line, header = rows[0]
    header = [name.strip().lstrip("\ufeff").lower() for name in header]
    missing = [name for name in ANNOTATION_COLUMNS if name not in header]
    if missing:
        raise InvalidDataset(
            f"{path}: line {header_line}: missing column(s) {', '.join(missing)}; "
            f"the header has {', '.join(header) or 'nothing'}"
        )
    trials: dict[int, TrialInfo] = {}
    for row_number, (line, row) in enumerate(rows[1:], start=1):
        record = {name: (row[i].strip() if i < len(row) else "") for i, name in enumerate(header)}
        where = f"{path}: row {row_number} (line {line})"
        trial = _annotation_trial(record["trial"], where)
        if trial in trials:
            raise InvalidDataset(f"{where}, column trial: trial {trial} appears twice")
        trials[trial] = TrialInfo(
            trial=trial,
            block=record["block"],
            weight=_code(record["weight"], WEIGHT_CODES, f"{where}, column weight"),
            style=_code(record["carefulness"], CAREFULNESS_CODES, f"{where}, column carefulness"),
            object_position=record.get("object_position", ""),
            shelf_level=record.get("shelf_level", ""),
            position=record.get("position", ""),
        )
    if not trials:
        raise InvalidDataset(f"{path}: a header and no trials")
    return trials


def _annotation_trial(text: str, where: str) -> int:
    try:
        value = float(text)
    except ValueError:
        raise InvalidDataset(f"{where}, column trial: {text!r} is not a number") from None
    if not value.is_integer() or value < 1:
        raise InvalidDataset(f"{where}, column trial: {text!r} is not a positive integer")
    return int(value)


def _code(text: str, codes: dict[str, str], where: str) -> str:
    try:
        return codes[text.lower()]
    except KeyError:
        expected = ", ".join(code.upper() for code in codes)
        raise InvalidDataset(f"{where}: {text!r}, expected one of {expected}") from None


# --------------------------------------------------------------------------- file layout


def natural_key(name: str) -> list:
    """Sort key that orders the numbers in a name by value: ``t2`` before ``t10``."""
    return [
        (0, int(part), "") if part.isdigit() else (1, 0, part.lower())
        for part in re.split(r"(\d+)", name)
        if part
    ]


def _last_number(name: str) -> int | None:
    numbers = re.findall(r"\d+", name)
    return int(numbers[-1]) if numbers else None


def trial_numbers(names: Sequence[str]) -> tuple[list[int], bool]:
    """Trial number of each file name (stems, in any order) and whether they came from the
    names: the last number of each name when every name has a distinct one (shifted by one
    when they start at 0), else the place in natural sort order, from 1."""
    numbers = [_last_number(name) for name in names]
    if None not in numbers and len(set(numbers)) == len(numbers):
        shift = 1 if min(numbers) == 0 else 0
        return [n + shift for n in numbers], True
    order = sorted(range(len(names)), key=lambda i: natural_key(names[i]))
    places = [0] * len(names)
    for place, i in enumerate(order, start=1):
        places[i] = place
    return places, False


def _participant_ids(names: Sequence[str]) -> list[str]:
    """``p03`` from a folder ``P3`` or ``participant_03`` when every folder name has a
    distinct number, else the folder names themselves."""
    numbers = [_last_number(name) for name in names]
    if None not in numbers and len(set(numbers)) == len(numbers):
        return [f"p{n:02d}" for n in numbers]
    return list(names)


@dataclass(frozen=True)
class _Job:
    """One trial file to read."""

    folder: str
    participant_id: str
    trial: int
    path: Path
    relative: str


def _participant_folders(directory: Path) -> list[Path]:
    if not directory.is_dir():
        raise InvalidDataset(f"{directory}: no such directory")
    folders = [p for p in directory.iterdir() if p.is_dir() and not p.name.startswith((".", "_"))]
    if not folders:
        raise InvalidDataset(
            f"{directory}: no participant folders; expected one folder per participant, "
            "each holding one CSV file per trial"
        )
    return sorted(folders, key=lambda p: natural_key(p.name))


def _trial_files(folder: Path) -> list[Path]:
    files = [
        p
        for p in folder.iterdir()
        if p.is_file() and p.suffix.lower() == ".csv" and not p.name.startswith(".")
    ]
    if not files:
        raise InvalidDataset(
            f"{folder}: no CSV files; expected one CSV file per trial (is {folder.parent} "
            "the folder that holds one folder per participant?)"
        )
    return files


def _jobs(
    directory: Path, annotation: dict[int, TrialInfo], annotation_path: Path
) -> tuple[list[_Job], list[str]]:
    """Every trial file with its trial number, in participant then trial order, and
    warnings about files and annotation that do not match one to one."""
    folders = _participant_folders(directory)
    ids = _participant_ids([f.name for f in folders])
    jobs: list[_Job] = []
    warnings: list[str] = []
    for folder, participant_id in zip(folders, ids, strict=True):
        files = _trial_files(folder)
        numbers, from_names = trial_numbers([f.stem for f in files])
        for path, number in zip(files, numbers, strict=True):
            if number not in annotation:
                how = "the number in its name" if from_names else "its place in sorted order"
                raise InvalidDataset(
                    f"{path}: trial {number} (from {how}) is not in the annotation "
                    f"{annotation_path} (trials {min(annotation)} to {max(annotation)})"
                )
        if not from_names and len(files) != len(annotation):
            warnings.append(
                f"{folder.name}: {len(files)} files numbered by their sorted order, the "
                f"annotation has {len(annotation)} trials: a missing file shifts the labels"
            )
        for path, number in sorted(zip(files, numbers, strict=True), key=lambda item: item[1]):
            relative = path.relative_to(directory).as_posix()
            jobs.append(_Job(folder.name, participant_id, number, path, relative))
    return jobs, warnings


# --------------------------------------------------------------------------- one file


def read_trial(data: bytes, label: str) -> tuple[np.ndarray, dict[int, np.ndarray]]:
    """Parse one trial file.

    Args:
        data: the file's bytes (UTF-8 CSV).
        label: how errors name the file.

    Returns:
        time: YARP time stamps [s], shape (N,), in file order.
        markers: for each marker in ``USED_MARKERS``, its coordinates (N, 3) in file units,
            NaN where it was not seen.

    Raises:
        InvalidDataset: naming file, row (1 = first data row), line and column, for a
            missing column, a row with another number of fields than the header, a
            non-numeric value, or a time stamp that is not a finite number.
    """
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        message = f"{label}: not UTF-8 text ({error.reason} at byte {error.start})"
        raise InvalidDataset(message) from None
    lines = [(n, line) for n, line in enumerate(text.splitlines(), start=1) if line.strip()]
    if not lines:
        raise InvalidDataset(f"{label}: empty file")
    header, body = _header(lines)
    needed = [TIME_COLUMN]
    for k in USED_MARKERS:
        needed += [f"mkr{k}_x", f"mkr{k}_y", f"mkr{k}_z", f"mkr{k}_visibility"]
    index = {name.lower(): i for i, name in enumerate(header)}
    missing = [name for name in needed if name.lower() not in index]
    if missing:
        raise InvalidDataset(
            f"{label}: line {lines[0][0]}: missing column(s) {', '.join(missing)}; the header "
            f"has {', '.join(header)}"
        )
    if not body:
        raise InvalidDataset(f"{label}: a header and no samples")
    columns = [index[name.lower()] for name in needed]
    table = _numbers(label, header, body, columns)  # (N, 1 + 4 * markers)
    time = table[:, 0]
    bad = np.flatnonzero(~np.isfinite(time))
    if bad.size:
        row = int(bad[0])
        cell = body[row][1].split(",")[columns[0]].strip()
        raise InvalidDataset(
            f"{label}: row {row + 1} (line {body[row][0]}), column {TIME_COLUMN}: "
            f"{cell!r} is not a finite number"
        )
    markers = {}
    for j, k in enumerate(USED_MARKERS):
        block = table[:, 1 + 4 * j : 5 + 4 * j]
        xyz = block[:, :3].copy()
        unseen = (
            (block[:, 3] != 0.0)  # visibility 1: not seen; NaN: unknown
            | ~np.isfinite(xyz).all(axis=1)
            | (xyz == 0.0).all(axis=1)
        )
        xyz[unseen] = np.nan
        markers[k] = xyz
    return time, markers


def _header(lines: list[tuple[int, str]]) -> tuple[list[str], list[tuple[int, str]]]:
    """Column names and data lines; a first line of numbers only means no header."""
    first = [cell.strip().strip('"') for cell in lines[0][1].split(",")]
    if len(first) == len(COLUMNS) and all(_is_number(cell) for cell in first):
        return list(COLUMNS), lines
    return first, lines[1:]


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _numbers(
    label: str, header: list[str], body: list[tuple[int, str]], columns: list[int]
) -> np.ndarray:
    """The ``columns`` of every data line as floats, shape (N, len(columns)); empty cells
    are NaN except in the time column (the first of ``columns``)."""
    try:
        # The C parser reads a whole file in a few milliseconds.
        table = np.loadtxt([line for _, line in body], delimiter=",", usecols=columns, ndmin=2)
        widths = {line.count(",") + 1 for _, line in body}
        if widths == {len(header)}:
            return table
    except ValueError:
        pass
    # Empty cells or a bad value: cell by cell, to accept the first and name the second.
    table = np.empty((len(body), len(columns)))
    for row, (line_number, line) in enumerate(body):
        fields = line.split(",")
        if len(fields) != len(header):
            raise InvalidDataset(
                f"{label}: row {row + 1} (line {line_number}): {len(fields)} field(s), the "
                f"header has {len(header)}"
            )
        for j, column in enumerate(columns):
            cell = fields[column].strip()
            if not cell and j > 0:
                table[row, j] = np.nan
                continue
            try:
                table[row, j] = float(cell)
            except ValueError:
                raise InvalidDataset(
                    f"{label}: row {row + 1} (line {line_number}), column {header[column]}: "
                    f"{cell!r} is not a number"
                ) from None
    return table


# --------------------------------------------------------------------------- signals


class UnusableTrial(GenerativeError):
    """A trial that cannot be used; ``kind`` is one of ``SKIP_KINDS``. ``load_recordings``
    records it in the report and goes on."""

    def __init__(self, kind: str, reason: str) -> None:
        super().__init__(reason)
        self.kind = kind
        self.reason = reason


def sort_samples(
    time: np.ndarray, markers: dict[int, np.ndarray]
) -> tuple[np.ndarray, dict[int, np.ndarray]]:
    """Samples in time-stamp order (stable), those with the same stamp averaged over the
    markers seen in them; shapes (M,) and (M, 3) each, M <= N."""
    order = np.argsort(time, kind="stable")
    time = time[order]
    unique, first = np.unique(time, return_index=True)
    if unique.size == time.size:
        return time, {k: xyz[order] for k, xyz in markers.items()}
    merged = {}
    for k, xyz in markers.items():
        xyz = xyz[order]
        seen = np.isfinite(xyz).all(axis=1)
        total = np.add.reduceat(np.where(seen[:, None], xyz, 0.0), first, axis=0)
        count = np.add.reduceat(seen.astype(float), first)
        with np.errstate(invalid="ignore", divide="ignore"):
            merged[k] = np.where(count[:, None] > 0, total / count[:, None], np.nan)
    return unique, merged


def unit_scale(markers: dict[int, np.ndarray], units: str) -> tuple[float, str]:
    """Factor from file units to metres and the units' name (``mm`` or ``m``).

    ``auto``: millimetres when the hand markers' range of motion (the largest extent along
    an axis between the 1st and 99th percentiles, so a glitch does not decide) exceeds
    ``MM_RANGE_THRESHOLD``."""
    if units == "mm":
        return 1e-3, "mm"
    if units == "m":
        return 1.0, "m"
    ranges = []
    for xyz in markers.values():
        seen = xyz[np.isfinite(xyz).all(axis=1)]
        if len(seen) >= 2:
            low, high = np.percentile(seen, [1.0, 99.0], axis=0)
            ranges.append(float(np.max(high - low)))
    if not ranges:
        raise UnusableTrial("occlusion", "no hand marker is seen in two samples")
    return (1e-3, "mm") if max(ranges) > MM_RANGE_THRESHOLD else (1.0, "m")


def fill_gaps(time: np.ndarray, points: np.ndarray, max_gap: float = MAX_GAP_S) -> np.ndarray:
    """Fill a marker's short gaps by PCHIP through its seen samples.

    Args:
        time: sample times [s], shape (N,), strictly increasing.
        points: positions, shape (N, 3), rows of NaN where the marker was not seen.
        max_gap: longest gap filled [s], measured from the last sample seen before it to
            the first seen after it. Gaps at the start or the end stay NaN.

    Returns:
        a copy of ``points`` with the short gaps filled, shape (N, 3).
    """
    points = np.array(points, dtype=np.float64)
    seen = np.isfinite(points).all(axis=1)
    seen_index = np.flatnonzero(seen)
    missing = np.flatnonzero(~seen)
    if seen_index.size < 2 or missing.size == 0:
        return points
    after = np.searchsorted(seen_index, missing)  # position of the next seen sample
    inside = (after > 0) & (after < seen_index.size)
    missing, after = missing[inside], after[inside]
    span = time[seen_index[after]] - time[seen_index[after - 1]]
    fill = missing[span <= max_gap + 1e-9]
    if fill.size:
        interpolant = PchipInterpolator(time[seen_index], points[seen_index], axis=0)
        points[fill] = interpolant(time[fill])
    return points


def hand_track(
    markers: dict[int, np.ndarray],
) -> tuple[tuple[int, ...], np.ndarray]:
    """The marker set of ``MARKER_SETS`` seen in the most samples (the first when tied)
    and its centroid, shape (N, 3), NaN where one of its markers is missing."""
    best: tuple[float, tuple[int, ...], np.ndarray] | None = None
    for marker_set in MARKER_SETS:
        stacked = np.stack([markers[k] for k in marker_set])  # (S, N, 3)
        track = stacked.mean(axis=0)  # NaN wherever one marker is
        coverage = float(np.isfinite(track).all(axis=1).mean())
        if best is None or coverage > best[0] + 1e-12:
            best = (coverage, marker_set, track)
    assert best is not None
    return best[1], best[2]


def long_gaps(time: np.ndarray, seen: np.ndarray, max_gap: float) -> list[tuple[float, float]]:
    """Spans [s, from the first sample] longer than ``max_gap`` without a seen sample,
    including those at the start and the end of the trial."""
    t = time - time[0]
    times = t[seen]
    edges = np.concatenate([[t[0]], times, [t[-1]]])
    long = np.flatnonzero(np.diff(edges) > max_gap + 1e-9)
    return [(float(edges[i]), float(edges[i + 1])) for i in long]


def uniform_positions(
    time: np.ndarray, track: np.ndarray, cutoff_hz: float = CUTOFF_HZ
) -> np.ndarray:
    """Hand positions on the 22 Hz grid ``time[0] + i / 22``, low-passed.

    Args:
        time: sample times [s], shape (N,), strictly increasing.
        track: positions [m], shape (N, 3), NaN rows where not seen (bridged by PCHIP,
            held constant before the first and after the last seen sample).
        cutoff_hz: -3 dB frequency of the zero-phase Butterworth filter [Hz].

    Returns:
        shape (M, 3), M = floor((time[-1] - time[0]) * 22) + 1.
    """
    seen = np.isfinite(track).all(axis=1)
    seen_time, seen_track = time[seen], track[seen]
    raw_dt = float(np.median(np.diff(time)))
    factor = max(1, math.ceil(DT / raw_dt - 1e-6))  # fine grid at least the capture rate
    fine_dt = DT / factor
    count = math.floor((time[-1] - time[0]) / fine_dt + 1e-9) + 1
    grid = time[0] + np.arange(count) * fine_dt
    interpolant = PchipInterpolator(seen_time, seen_track, axis=0)
    fine = interpolant(np.clip(grid, seen_time[0], seen_time[-1]))
    design = cutoff_hz / DUAL_PASS_CORRECTION
    if design >= 0.5 / fine_dt:
        raise ValueError(f"cutoff {cutoff_hz} Hz is too high for a {1 / fine_dt:.4g} Hz grid")
    sos = butter(2, design, fs=1.0 / fine_dt, output="sos")
    if count <= 3 * (2 * len(sos) + 1):
        raise UnusableTrial("too short", f"{count * fine_dt:.2f} s of samples, too few to filter")
    fine = sosfiltfilt(sos, fine, axis=0)
    return fine[::factor]


def speed_of(position: np.ndarray, dt: float = DT) -> np.ndarray:
    """Speed [m/s], shape (N,), of positions [m] (N, 3) at period ``dt``: central
    differences, one-sided at the ends (as ``load_dataset`` derives it)."""
    return np.linalg.norm(np.gradient(position, dt, axis=0), axis=1)


def _moving_runs(speed: np.ndarray, dt: float) -> list[tuple[int, int]]:
    """[start, stop) of the stretches at or above 5 % of the peak speed, merged across
    dips shorter than ``MIN_REST_S``."""
    moving = speed >= REST_FRACTION * speed.max()
    edges = np.diff(np.concatenate([[0], moving.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    runs: list[tuple[int, int]] = []
    for start, stop in zip(starts.tolist(), stops.tolist(), strict=True):
        if runs and (start - runs[-1][1]) * dt < MIN_REST_S:
            runs[-1] = (runs[-1][0], stop)
        else:
            runs.append((start, stop))
    return runs


def movement_phases(speed: np.ndarray, dt: float = DT) -> list[slice]:
    """The movement phases of a trial, in time order: moving stretches (see
    ``_moving_runs``) that reach ``PHASE_PEAK_FRACTION`` of the peak speed and last at
    least ``MIN_PHASE_S``.

    Args:
        speed: hand speed [m/s], shape (N,), period ``dt`` [s].
    """
    speed = np.asarray(speed, dtype=np.float64)
    if speed.size == 0 or speed.max() <= 0.0:
        return []
    peak = speed.max()
    return [
        slice(start, stop)
        for start, stop in _moving_runs(speed, dt)
        if speed[start:stop].max() >= PHASE_PEAK_FRACTION * peak
        and (stop - start) * dt >= MIN_PHASE_S
    ]


def transport_segment(speed: np.ndarray, dt: float = DT) -> slice:
    """The transport of a reach-transport-return trial, rest to rest.

    Args:
        speed: hand speed [m/s] over the whole trial, shape (N,), period ``dt`` [s].

    Returns:
        the slice of ``speed`` from one sample before the transport's speed exceeds 5 % of
        its peak to one sample after it falls below.

    Raises:
        UnusableTrial: fewer than three movement phases.
    """
    speed = np.asarray(speed, dtype=np.float64)
    phases = movement_phases(speed, dt)
    if len(phases) < 3:
        raise UnusableTrial(
            "segmentation",
            f"{len(phases)} movement phase(s) found, need reach, transport and return "
            f"separated by rests of {MIN_REST_S} s below {REST_FRACTION:.0%} of the peak speed",
        )
    distance = [float(speed[p].sum()) * dt for p in phases]
    main = sorted(sorted(range(len(phases)), key=distance.__getitem__)[-3:])
    transport = phases[main[1]]
    runs = _moving_runs(speed, dt)
    i = runs.index((transport.start, transport.stop))
    # Cut the rests either side at their slowest sample: the tail of the reach or the
    # onset of the return may exceed 5 % of the transport's (lower) peak.
    low, high = 0, speed.size
    if i > 0:
        low = runs[i - 1][1] + int(np.argmin(speed[runs[i - 1][1] : transport.start]))
    if i + 1 < len(runs):
        high = transport.stop + int(np.argmin(speed[transport.stop : runs[i + 1][0]])) + 1
    inner = rest_to_rest(speed[low:high])
    return slice(low + inner.start, low + inner.stop)


@dataclass(frozen=True)
class Transport:
    """The transport of one trial: position [m] (N, 3) in the capture frame and speed
    [m/s] (N,) at 22 Hz, the hand-point marker set, the file's units (``mm`` or ``m``) and
    the start [s from the trial's first time stamp]."""

    position: np.ndarray
    speed: np.ndarray
    markers: tuple[int, ...]
    units: str
    start_s: float


def process_trial(
    time: np.ndarray,
    markers: dict[int, np.ndarray],
    units: str = "auto",
    max_gap_s: float = MAX_GAP_S,
    cutoff_hz: float = CUTOFF_HZ,
) -> Transport:
    """The transport of one trial (see the module docstring for each step).

    Args:
        time: time stamps [s], shape (N,), any order; markers: as ``read_trial`` returns.

    Raises:
        UnusableTrial: the trial cannot be used; its ``kind`` and ``reason`` say why.
    """
    time, markers = sort_samples(time, markers)
    if time.size < MIN_SAMPLES * 2:
        raise UnusableTrial("too short", f"{time.size} distinct time stamps")
    span = float(time[-1] - time[0])
    if span > MAX_TRIAL_S:
        raise UnusableTrial("time stamps", f"time stamps span {span:.4g} s (a clock glitch?)")
    scale, unit_name = unit_scale(markers, units)
    filled = {k: fill_gaps(time, xyz * scale, max_gap_s) for k, xyz in markers.items()}
    marker_set, track = hand_track(filled)
    seen = np.isfinite(track).all(axis=1)
    if seen.mean() < MIN_COVERAGE:
        raise UnusableTrial(
            "occlusion",
            f"the hand markers are seen in {seen.mean():.0%} of the samples only",
        )
    position = uniform_positions(time, track, cutoff_hz)
    segment = transport_segment(speed_of(position))
    start, end = segment.start * DT, (segment.stop - 1) * DT
    for gap_start, gap_end in long_gaps(time, seen, max_gap_s):
        if gap_start < end and gap_end > start:
            raise UnusableTrial(
                "occlusion",
                f"hand markers {marker_set} not seen for {gap_end - gap_start:.2f} s "
                f"(at {gap_start:.2f} to {gap_end:.2f} s), inside the transport "
                f"({start:.2f} to {end:.2f} s); gaps up to {max_gap_s} s are filled",
            )
    piece = position[segment]
    speed = speed_of(piece)
    _check_plausible(piece, speed)
    return Transport(piece, speed, marker_set, unit_name, start)


def _check_plausible(position: np.ndarray, speed: np.ndarray) -> None:
    duration = (len(speed) - 1) * DT
    chord = float(np.linalg.norm(position[-1] - position[0]))
    if len(speed) < MIN_SAMPLES:
        raise UnusableTrial(
            "too short", f"transport of {len(speed)} samples, fewer than {MIN_SAMPLES}"
        )
    if not MIN_TRANSPORT_S <= duration <= MAX_TRANSPORT_S:
        raise UnusableTrial(
            "implausible",
            f"transport lasts {duration:.2f} s, outside {MIN_TRANSPORT_S} to {MAX_TRANSPORT_S} s",
        )
    if speed.max() > MAX_PEAK_SPEED:
        raise UnusableTrial(
            "implausible",
            f"peak speed {speed.max():.3g} m/s above {MAX_PEAK_SPEED} m/s (wrong units or a "
            "marker glitch?)",
        )
    if chord < MIN_TRANSPORT_M:
        raise UnusableTrial(
            "implausible",
            f"the transport moves the hand by {chord * 100:.1f} cm, less than "
            f"{MIN_TRANSPORT_M * 100:.0f} cm",
        )


# --------------------------------------------------------------------------- dataset


@dataclass(frozen=True)
class UsedTrial:
    """A trial that gave a movement: which markers, in which units the file was, and where
    the transport starts [s from the trial's first time stamp]."""

    movement_id: str
    participant: str
    trial: int
    file: str
    markers: tuple[int, ...]
    units: str
    start_s: float


@dataclass(frozen=True)
class SkippedTrial:
    """A trial that gave no movement; ``kind`` is one of ``SKIP_KINDS``."""

    participant: str
    trial: int
    file: str
    kind: str
    reason: str


@dataclass(frozen=True)
class RecordingReport:
    """What ``load_recordings`` did with each trial file, and the settings it used."""

    directory: str
    used: tuple[UsedTrial, ...]
    skipped: tuple[SkippedTrial, ...]
    warnings: tuple[str, ...] = ()
    units: str = "auto"
    max_gap_s: float = MAX_GAP_S
    cutoff_hz: float = CUTOFF_HZ

    def reasons(self) -> dict[str, int]:
        """Skipped trials per kind, most frequent first."""
        return dict(Counter(s.kind for s in self.skipped).most_common())

    def summary(self) -> str:
        """A line of counts; a line on the hand-point markers when some trials needed
        another set than (1, 2, 3); then a line per warning."""
        lines = [f"{self.directory}: {len(self.used)} trial(s) used, {len(self.skipped)} skipped"]
        if self.skipped:
            lines[0] += " (" + ", ".join(f"{k} {n}" for k, n in self.reasons().items()) + ")"
        markers = Counter(u.markers for u in self.used).most_common()
        if any(marker_set != MARKER_SETS[0] for marker_set, _ in markers):
            sets = ", ".join(f"{'+'.join(map(str, m))} in {n}" for m, n in markers)
            lines.append(f"hand point from markers {sets}")
        return "\n".join([*lines, *(f"warning: {w}" for w in self.warnings)])


@dataclass(frozen=True, eq=False)
class RecordingsDataset(Dataset):
    """A ``Dataset`` read from recordings, with the report of how."""

    report: RecordingReport | None = None


def load_recordings(
    directory: str | Path,
    trials: Iterable[int] | None = None,
    units: str = "auto",
    *,
    annotation: str | Path | None = None,
    include_familiarization: bool = False,
    max_gap_s: float = MAX_GAP_S,
    cutoff_hz: float = CUTOFF_HZ,
    progress: bool = True,
) -> RecordingsDataset:
    """Read a folder of motion-capture recordings as a dataset of transports.

    Args:
        directory: the folder holding one folder per participant.
        trials: trial numbers to read (default: all of the annotation).
        units: ``auto``, ``mm`` or ``m``: the files' length unit.
        annotation: trial annotation CSV (default: the shipped copy, ``ANNOTATION``).
        include_familiarization: also use the Familiarization block.
        max_gap_s: longest marker gap filled [s]; cutoff_hz: low-pass cutoff [Hz].
        progress: show a tqdm bar on stderr.

    Returns:
        movements ``p03-t017`` in participant then trial order, ``dt`` = 1/22 s; its
        ``report`` lists used and skipped trials.

    Raises:
        InvalidDataset: a layout or file error (see ``read_trial``), a trial number not in
            the annotation, or no usable trial at all.
    """
    if units not in UNITS:
        raise ValueError(f"units {units!r}, expected one of {', '.join(UNITS)}")
    if not 0.0 < cutoff_hz < SAMPLE_RATE / 2:
        raise ValueError(f"cutoff_hz {cutoff_hz!r}, expected in (0, {SAMPLE_RATE / 2}) Hz")
    if not max_gap_s >= 0.0:
        raise ValueError(f"max_gap_s {max_gap_s!r}, expected >= 0")
    directory = Path(directory)
    annotation_path = Path(ANNOTATION if annotation is None else annotation)
    table = load_annotation(annotation_path)
    wanted = _wanted_trials(table, trials, annotation_path)
    jobs, warnings = _jobs(directory, table, annotation_path)
    warnings += _missing_files(jobs, wanted)
    movements: list[Movement] = []
    used: list[UsedTrial] = []
    skipped: list[SkippedTrial] = []
    digests: list[tuple[str, str]] = []
    selected = [job for job in jobs if job.trial in wanted]
    for job in tqdm(selected, desc="recordings", unit="file", disable=not progress):
        info = table[job.trial]
        if info.familiarization and not include_familiarization:
            reason = "familiarization trial (include_familiarization=True uses it)"
            skipped.append(
                SkippedTrial(job.folder, job.trial, job.relative, "familiarization", reason)
            )
            continue
        data = _read_bytes(job.path)
        digests.append((job.relative, hashlib.sha256(data).hexdigest()))
        time, markers = read_trial(data, str(job.path))
        warnings += _repeated_stamps(job, time)
        try:
            transport = process_trial(time, markers, units, max_gap_s, cutoff_hz)
        except UnusableTrial as skip:
            skipped.append(
                SkippedTrial(job.folder, job.trial, job.relative, skip.kind, skip.reason)
            )
            continue
        movement_id = f"{job.participant_id}-t{job.trial:03d}"
        movements.append(_movement(movement_id, job.folder, info, transport))
        used.append(
            UsedTrial(
                movement_id,
                job.folder,
                job.trial,
                job.relative,
                transport.markers,
                transport.units,
                transport.start_s,
            )
        )
    warnings += _style_warnings(movements)
    report = RecordingReport(
        str(directory),
        tuple(used),
        tuple(skipped),
        tuple(warnings),
        units,
        max_gap_s,
        cutoff_hz,
    )
    if not movements:
        raise InvalidDataset(f"no usable trial. {report.summary()}")
    sha256 = _dataset_hash(digests, annotation_path)
    return RecordingsDataset(str(directory), sha256, tuple(movements), DT, report)


def _wanted_trials(
    table: dict[int, TrialInfo], trials: Iterable[int] | None, annotation_path: Path
) -> set[int]:
    if trials is None:
        return set(table)
    wanted = {int(t) for t in trials}
    unknown = sorted(wanted - set(table))
    if unknown:
        raise InvalidDataset(f"{annotation_path}: no trial {unknown[0]} (asked for in trials)")
    return wanted


def _missing_files(jobs: list[_Job], wanted: set[int]) -> list[str]:
    """Warnings for participants without a file for some wanted trials."""
    have: dict[str, set[int]] = {}
    for job in jobs:
        have.setdefault(job.folder, set()).add(job.trial)
    warnings = []
    for folder, numbers in have.items():
        missing = sorted(wanted - numbers)
        if missing:
            shown = ", ".join(map(str, missing[:5])) + (", ..." if len(missing) > 5 else "")
            warnings.append(f"{folder}: no file for {len(missing)} trial(s) ({shown})")
    return warnings


def _repeated_stamps(job: _Job, time: np.ndarray) -> list[str]:
    """A warning when many samples share a time stamp: they are averaged into one, so
    bursts of samples stamped together lower the effective rate."""
    repeated = time.size - np.unique(time).size
    if repeated > REPEATED_STAMPS_WARNING * time.size:
        share = repeated / time.size
        return [f"{job.relative}: {share:.0%} of the samples repeat a time stamp (averaged)"]
    return []


def _read_bytes(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except OSError as error:
        raise InvalidDataset(f"{path}: cannot be read ({error.strerror})") from None


def _movement(movement_id: str, folder: str, info: TrialInfo, t: Transport) -> Movement:
    time = np.arange(len(t.speed)) * DT
    return Movement(movement_id, folder, info.style, info.weight, time, t.speed, t.position)


def _style_warnings(movements: list[Movement]) -> list[str]:
    """Careful transports last longer; a participant for whom they do not may have files
    that are not in trial order (labels shifted)."""
    durations: dict[str, dict[str, list[float]]] = {}
    for m in movements:
        durations.setdefault(m.participant, {}).setdefault(m.style, []).append(m.duration)
    warnings = []
    for participant, by_style in durations.items():
        careful, hasty = by_style.get("careful", []), by_style.get("not_careful", [])
        if len(careful) >= 3 and len(hasty) >= 3:
            slow, fast = statistics.median(careful), statistics.median(hasty)
            if slow <= fast:
                warnings.append(
                    f"{participant}: careful transports are not slower than not careful ones "
                    f"(median {slow:.2f} s against {fast:.2f} s): are its files in trial order?"
                )
    return warnings


def _dataset_hash(digests: list[tuple[str, str]], annotation_path: Path) -> str:
    """sha256 over the sorted relative paths and contents of the files read, then the
    annotation."""
    hasher = hashlib.sha256()
    for relative, digest in sorted(digests):
        hasher.update(f"{relative}\0{digest}\n".encode())
    hasher.update(b"annotation\0" + _read_bytes(annotation_path))
    return hasher.hexdigest()


def recording_comments(dataset: RecordingsDataset) -> tuple[str, ...]:
    """Header comments for a dataset file converted from recordings (``write_dataset``)."""
    lines = [
        "gesto human object-transport movements converted from motion-capture recordings",
        f"in {dataset.path} by generative.recordings: one rest-to-rest transport per trial",
        f"on a {SAMPLE_RATE:g} Hz grid, hand point = centroid of markers 1-3 (or a fallback).",
        f"Source sha256 {dataset.sha256}.",
    ]
    report = dataset.report
    if report is not None:
        lines.append(
            f"units {report.units}, gaps filled up to {report.max_gap_s:g} s, low-passed at "
            f"{report.cutoff_hz:g} Hz."
        )
        lines += report.summary().replace(f"{dataset.path}: ", "").splitlines()
    lines.append(
        "Columns: movement_id, participant, style, weight, time [s], x, y, z [m, in the "
        "capture frame]."
    )
    return tuple(lines)


def load_any(path: str | Path | None = None, progress: bool = True) -> Dataset:
    """A dataset from a CSV file (``load_dataset``; the shipped stand-in when None) or
    from a folder of recordings (``load_recordings`` with its defaults)."""
    if path is not None and Path(path).is_dir():
        return load_recordings(path, progress=progress)
    return load_dataset(path)
