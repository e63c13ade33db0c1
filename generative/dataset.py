"""Human object-transport movements: the on-disk format, its loader and validator.

Format
------
A CSV file (UTF-8, optionally gzip-compressed: a name ending in ``.gz``), one row per
sample, the rows of one movement contiguous and in time order. Lines starting with
``#`` are comments. The header names the columns, in any order:

=============  ==========================================================
movement_id    any non-empty text, unique per movement
participant    any non-empty text
style          ``careful`` or ``not_careful``
weight         ``light`` or ``heavy`` (the object's weight)
time           seconds, strictly increasing within a movement
speed          hand speed [m/s], non-negative; or, instead of it,
x, y, z        hand marker position [m], from which the speed is derived
               (central differences, one-sided at the ends)
=============  ==========================================================

If both ``speed`` and ``x, y, z`` are present, ``speed`` is used. A movement should be
segmented from rest to rest and needs at least ``MIN_SAMPLES`` samples. Sample times
need not be uniform; ``Movement.resampled(dt)`` puts a movement on a uniform grid.

The shipped file ``generative/data/human_transport_22hz.csv.gz`` is **not** the
recording used by the paper (that one is not public): it is a stand-in synthesized by
``generative.synthesize`` from published findings on human arm kinematics, with the
paper's counts and rate (1001 movements at 22 Hz; not careful: 248 light, 251 heavy;
careful: 254 light, 248 heavy).

Errors name the file, the movement, the data row (1 = first row after the header) and
the file line, e.g. ``data.csv: movement 'm0007', row 213 (line 216): time 0.5 s is
not after the previous sample's 0.5 s``.
"""

from __future__ import annotations

import csv
import gzip
import hashlib
import io
import math
import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gesto.generative.errors import InvalidDataset
from gesto.generative.profile import STYLES, SpeedProfile

WEIGHTS: tuple[str, str] = ("light", "heavy")
MIN_SAMPLES = 5
"""Fewest samples a usable movement has (at 22 Hz, about 0.2 s)."""
DEFAULT_DATASET = Path(__file__).parent / "data" / "human_transport_22hz.csv.gz"
REQUIRED_COLUMNS = ("movement_id", "participant", "style", "weight", "time")
POSITION_COLUMNS = ("x", "y", "z")
GRID_TOLERANCE = 1e-3
"""Share of a sample period by which a time may fall short of a grid point and still
count as on it (times written with 6 decimals are off by up to 5e-7 s, 1e-5 periods at
22 Hz)."""


@dataclass(frozen=True, eq=False)
class Movement:
    """One transport movement.

    Attributes:
        movement_id, participant: as in the file.
        style: ``careful`` or ``not_careful``; weight: ``light`` or ``heavy``.
        time: sample times [s], shape (N,), strictly increasing, starting where the file does.
        speed: hand speed [m/s], shape (N,), non-negative.
        position: hand marker position [m], shape (N, 3), or None if the file gave speed.
    """

    movement_id: str
    participant: str
    style: str
    weight: str
    time: np.ndarray = field(repr=False)
    speed: np.ndarray = field(repr=False)
    position: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        for name in ("time", "speed", "position"):
            array = getattr(self, name)
            if array is not None:
                array = np.array(array, dtype=np.float64)
                array.setflags(write=False)
                object.__setattr__(self, name, array)

    @property
    def duration(self) -> float:
        """Time from the first to the last sample [s]."""
        return float(self.time[-1] - self.time[0])

    def resampled(self, dt: float) -> np.ndarray:
        """Speed [m/s] linearly interpolated on ``0, dt, 2 dt, ...`` from the first sample;
        shape (M,), M = floor(duration / dt + GRID_TOLERANCE) + 1.

        The tolerance keeps the last sample of a movement whose times were written with a
        few decimals: 26 periods of 1/22 s stored as 1.181818 s are 25.99999 periods, and a
        plain floor would drop the last sample. A grid point that falls up to
        ``GRID_TOLERANCE`` periods after the last sample takes that sample's speed."""
        count = math.floor(self.duration / dt + GRID_TOLERANCE) + 1
        grid = self.time[0] + np.arange(count) * dt
        return np.interp(grid, self.time, self.speed)

    def profile(self, dt: float) -> SpeedProfile:
        """This movement as a ``SpeedProfile`` on a uniform grid of period ``dt`` [s]."""
        return SpeedProfile(dt=dt, speed=self.resampled(dt), style=self.style)


@dataclass(frozen=True, eq=False)
class Dataset:
    """The movements of one file.

    Attributes:
        path: where it was read from.
        sha256: hash of the file's text (after decompression), for reproducibility.
        movements: in file order.
        dt: the median sample period over all movements [s], snapped to a whole rate in Hz
            when within 0.1 % of one (exactly 1/22 s for the shipped file).
    """

    path: str
    sha256: str
    movements: tuple[Movement, ...]
    dt: float

    def __len__(self) -> int:
        return len(self.movements)

    def __iter__(self) -> Iterator[Movement]:
        return iter(self.movements)

    def counts(self) -> dict[tuple[str, str], int]:
        """Number of movements per (style, weight)."""
        result = {(s, w): 0 for s in STYLES for w in WEIGHTS}
        for movement in self.movements:
            result[movement.style, movement.weight] += 1
        return result

    def subset(self, movement_ids: list[str] | tuple[str, ...]) -> Dataset:
        """The movements with these ids, in the given order."""
        index = {m.movement_id: m for m in self.movements}
        missing = [i for i in movement_ids if i not in index]
        if missing:
            raise InvalidDataset(f"{self.path}: no movement {missing[0]!r}")
        return Dataset(self.path, self.sha256, tuple(index[i] for i in movement_ids), self.dt)


def read_text(path: str | Path) -> str:
    """The file's text, decompressing a ``.gz`` file."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise InvalidDataset(f"{path}: no such dataset file") from None
    except OSError as error:
        raise InvalidDataset(f"{path}: cannot be read ({error.strerror})") from None
    if raw[:2] == b"\x1f\x8b":
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError) as error:
            raise InvalidDataset(f"{path}: broken gzip data ({error})") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as error:
        message = f"{path}: not UTF-8 text ({error.reason} at byte {error.start})"
        raise InvalidDataset(message) from None


def load_dataset(path: str | Path | None = None, min_samples: int = MIN_SAMPLES) -> Dataset:
    """Read and validate a dataset file (the shipped stand-in when ``path`` is None).

    Raises:
        InvalidDataset: naming file, movement and row, for a missing column, an unknown
            style or weight, a non-numeric or NaN value, a negative speed, a time that does
            not increase, a movement whose rows are not contiguous or whose style, weight or
            participant changes, or a movement with fewer than ``min_samples`` samples.
    """
    path = Path(DEFAULT_DATASET if path is None else path)
    text = read_text(path)
    movements = _parse(path, text, min_samples)
    if not movements:
        raise InvalidDataset(f"{path}: no movements")
    sha256 = hashlib.sha256(text.encode("utf-8")).hexdigest()
    return Dataset(str(path), sha256, tuple(movements), _sample_period(movements))


def _sample_period(movements: list[Movement]) -> float:
    """Median sample period [s], snapped to a whole rate in Hz when within 0.1 % of one:
    time stamps written with a few decimals (22 Hz as 0.045455 s) should give 1/22 s."""
    period = float(np.median(np.concatenate([np.diff(m.time) for m in movements])))
    rate = round(1.0 / period)
    if rate > 0 and abs(1.0 / period - rate) <= 1e-3 * rate:
        return 1.0 / rate
    return period


def _data_lines(text: str) -> Iterator[tuple[int, list[str]]]:
    """(file line number, fields) of every non-empty, non-comment line; the format has
    no quoted newlines, so one line is one record."""
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            yield number, next(csv.reader([line]))


class _Where:
    """Formats the location part of an error message."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def __call__(self, movement: str | None, row: int, line: int) -> str:
        where = f"{self.path}:"
        if movement is not None:
            where += f" movement {movement!r},"
        return f"{where} row {row} (line {line}):"


def _parse(path: Path, text: str, min_samples: int) -> list[Movement]:
    where = _Where(path)
    lines = _data_lines(text)
    try:
        header_line, header = next(lines)
    except StopIteration:
        raise InvalidDataset(f"{path}: empty file, no header") from None
    header = [name.strip() for name in header]
    missing = [name for name in REQUIRED_COLUMNS if name not in header]
    has_speed = "speed" in header
    if not has_speed and not all(name in header for name in POSITION_COLUMNS):
        missing.append("speed (or x, y, z)")
    if missing:
        raise InvalidDataset(
            f"{path}: line {header_line}: missing column(s) {', '.join(missing)}; "
            f"the header has {', '.join(header) or 'nothing'}"
        )
    column = {name: header.index(name) for name in header}
    value_names = ("speed",) if has_speed else POSITION_COLUMNS

    movements: list[Movement] = []
    seen: set[str] = set()
    current: dict | None = None

    def finish(block: dict) -> None:
        if len(block["time"]) < min_samples:
            raise InvalidDataset(
                f"{where(block['id'], block['row'], block['line'])} the movement has "
                f"{len(block['time'])} sample(s), fewer than the {min_samples} needed"
            )
        time = np.array(block["time"])
        values = np.array(block["values"])
        if has_speed:
            speed, position = values[:, 0], None
        else:
            position = values
            velocity = np.gradient(position, time, axis=0)  # (N, 3) m/s
            speed = np.linalg.norm(velocity, axis=1)
        movements.append(
            Movement(
                block["id"],
                block["participant"],
                block["style"],
                block["weight"],
                time,
                speed,
                position,
            )
        )

    for row, (line, fields) in enumerate(lines, start=1):
        if len(fields) != len(header):
            raise InvalidDataset(
                f"{where(None, row, line)} {len(fields)} field(s), the header has {len(header)}"
            )
        record = {name: fields[index].strip() for name, index in column.items()}
        movement_id = record["movement_id"]
        if not movement_id:
            raise InvalidDataset(f"{where(None, row, line)} empty movement_id")
        here = where(movement_id, row, line)
        if record["style"] not in STYLES:
            raise InvalidDataset(
                f"{here} unknown style {record['style']!r}, expected one of "
                f"{', '.join(map(repr, STYLES))}"
            )
        if record["weight"] not in WEIGHTS:
            raise InvalidDataset(
                f"{here} unknown weight {record['weight']!r}, expected one of "
                f"{', '.join(map(repr, WEIGHTS))}"
            )
        if not record["participant"]:
            raise InvalidDataset(f"{here} empty participant")
        numbers = {}
        for name in ("time", *value_names):
            try:
                numbers[name] = float(record[name])
            except ValueError:
                raise InvalidDataset(f"{here} {name} {record[name]!r} is not a number") from None
            if not math.isfinite(numbers[name]):
                raise InvalidDataset(f"{here} {name} is {record[name]!r}, not a finite number")
        if has_speed and numbers["speed"] < 0.0:
            raise InvalidDataset(f"{here} speed {numbers['speed']!r} m/s is negative")

        if current is None or movement_id != current["id"]:
            if movement_id in seen:
                raise InvalidDataset(
                    f"{here} the rows of movement {movement_id!r} are not contiguous"
                )
            if current is not None:
                finish(current)
            seen.add(movement_id)
            current = {
                "id": movement_id,
                "row": row,
                "line": line,
                "style": record["style"],
                "weight": record["weight"],
                "participant": record["participant"],
                "time": [],
                "values": [],
            }
        else:
            for name, key in (
                ("style", "style"),
                ("weight", "weight"),
                ("participant", "participant"),
            ):
                if record[name] != current[key]:
                    raise InvalidDataset(
                        f"{here} {name} {record[name]!r} differs from the movement's "
                        f"{current[key]!r} (its first row is {current['row']})"
                    )
            if numbers["time"] <= current["time"][-1]:
                raise InvalidDataset(
                    f"{here} time {numbers['time']!r} s is not after the previous "
                    f"sample's {current['time'][-1]!r} s"
                )
        current["time"].append(numbers["time"])
        current["values"].append([numbers[name] for name in value_names])
    if current is not None:
        finish(current)
    return movements


def write_dataset(
    path: str | Path,
    movements: list[Movement] | tuple[Movement, ...],
    comments: tuple[str, ...] = (),
) -> None:
    """Write movements in the documented format; gzip-compressed if ``path`` ends in ``.gz``.

    Positions are written (``x, y, z``) when every movement has them, else speeds. The
    gzip header carries no time stamp, so the same movements give the same bytes.
    The file is written to a temporary name and renamed, so a failure never leaves half a file.
    """
    path = Path(path)
    with_position = all(m.position is not None for m in movements)
    buffer = io.StringIO()
    for comment in comments:
        buffer.write(f"# {comment}\n")
    writer = csv.writer(buffer, lineterminator="\n")
    values = list(POSITION_COLUMNS) if with_position else ["speed"]
    writer.writerow([*REQUIRED_COLUMNS, *values])
    for m in movements:
        for i in range(m.time.size):
            row = [m.movement_id, m.participant, m.style, m.weight, f"{m.time[i]:.6f}"]
            if with_position:
                row += [f"{v:.5f}" for v in m.position[i]]
            else:
                row.append(f"{m.speed[i]:.6f}")
            writer.writerow(row)
    data = buffer.getvalue().encode("utf-8")
    if path.suffix == ".gz":
        data = gzip.compress(data, compresslevel=9, mtime=0)
    temporary = path.with_name(f".{path.name}.tmp")
    try:
        temporary.write_bytes(data)
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)
