"""The dataset format: the shipped stand-in, the synthesizer, the writer and the loader's errors."""

from __future__ import annotations

import gzip

import numpy as np
import pytest

from gesto.generative.dataset import DEFAULT_DATASET, Movement, load_dataset, write_dataset
from gesto.generative.errors import InvalidDataset
from gesto.generative.synthesize import COUNTS, synthesize_dataset

HEADER = "movement_id,participant,style,weight,time,speed"


def rows(movement_id: str, speeds, style="careful", weight="light", dt=0.05, participant="p1"):
    return [
        f"{movement_id},{participant},{style},{weight},{i * dt:.4f},{v}"
        for i, v in enumerate(speeds)
    ]


GOOD = [0.0, 0.2, 0.5, 0.3, 0.1, 0.0]


def write(tmp_path, lines, name="data.csv"):
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def shipped():
    return load_dataset()


def test_shipped_dataset_has_the_papers_counts_and_rate(shipped):
    assert len(shipped) == 1001
    assert shipped.counts() == COUNTS
    assert shipped.dt == pytest.approx(1 / 22, abs=1e-12)
    assert {m.participant for m in shipped} == {f"p{i:02d}" for i in range(1, 16)}
    assert len({m.movement_id for m in shipped}) == 1001


def test_shipped_movements_are_rest_to_rest_and_careful_ones_slower(shipped):
    peaks = {"careful": [], "not_careful": []}
    durations = {"careful": [], "not_careful": []}
    for m in shipped:
        assert m.position is not None and m.position.shape == (m.time.size, 3)
        assert np.all(m.speed >= 0)
        assert m.speed[0] < 0.2 * m.speed.max() and m.speed[-1] < 0.2 * m.speed.max()
        peaks[m.style].append(m.speed.max())
        durations[m.style].append(m.duration)
    assert np.median(peaks["careful"]) < 0.85 * np.median(peaks["not_careful"])
    assert np.median(durations["careful"]) > 1.2 * np.median(durations["not_careful"])


def test_shipped_file_is_small_and_says_it_is_synthesized():
    assert DEFAULT_DATASET.stat().st_size < 3_000_000
    head = gzip.decompress(DEFAULT_DATASET.read_bytes())[:400].decode()
    assert "SYNTHESIZED STAND-IN" in head


def test_synthesizer_is_seeded():
    a, b, c = synthesize_dataset(5), synthesize_dataset(5), synthesize_dataset(6)
    assert all(np.array_equal(x.position, y.position) for x, y in zip(a, b, strict=True))
    assert not np.allclose(a[0].position[:3], c[0].position[:3])


def test_shipped_file_is_what_the_seeded_command_writes(tmp_path, shipped):
    from gesto.generative.synthesize import dataset_comments

    path = tmp_path / "again.csv.gz"
    write_dataset(path, synthesize_dataset(0), dataset_comments(0))
    assert load_dataset(path).sha256 == shipped.sha256
    assert path.read_bytes() == DEFAULT_DATASET.read_bytes()


@pytest.mark.parametrize("name", ["round.csv", "round.csv.gz"])
def test_write_then_load_round_trip_with_speed_column(tmp_path, name):
    time = np.arange(6) * 0.01
    movements = [
        Movement("a", "p1", "careful", "heavy", time, np.array(GOOD)),
        Movement("b", "p2", "not_careful", "light", time + 1.0, np.array(GOOD) * 2),
    ]
    path = tmp_path / name
    write_dataset(path, movements)
    loaded = load_dataset(path)
    assert [m.movement_id for m in loaded] == ["a", "b"]
    assert loaded.movements[1].style == "not_careful" and loaded.movements[0].weight == "heavy"
    np.testing.assert_allclose(loaded.movements[1].speed, np.array(GOOD) * 2)
    assert loaded.dt == pytest.approx(0.01)
    assert loaded.movements[0].position is None


def test_speed_is_derived_from_positions(tmp_path):
    lines = ["movement_id,participant,style,weight,time,x,y,z"]
    for i in range(6):  # 0.3 m/s along x, 0.4 m/s along z: 0.5 m/s
        lines.append(f"m,p,careful,light,{i * 0.1:.1f},{0.03 * i:.3f},0,{0.04 * i:.3f}")
    loaded = load_dataset(write(tmp_path, lines))
    np.testing.assert_allclose(loaded.movements[0].speed, 0.5, rtol=1e-9)


def test_resampled_puts_a_movement_on_a_uniform_grid(tmp_path):
    lines = [HEADER] + [
        f"m,p,careful,light,{t},{v}" for t, v in [(0, 0), (0.1, 1), (0.15, 1), (0.3, 0), (0.4, 0)]
    ]
    movement = load_dataset(write(tmp_path, lines)).movements[0]
    np.testing.assert_allclose(movement.resampled(0.1), [0, 1, 2 / 3, 0, 0], atol=1e-12)
    assert movement.profile(0.1).duration == pytest.approx(0.4)


def test_comments_and_blank_lines_are_skipped(tmp_path):
    lines = ["# a comment", HEADER, "", *rows("m1", GOOD), "# another"]
    assert len(load_dataset(write(tmp_path, lines)).movements[0].time) == len(GOOD)


# -- errors: each names the file, the movement and the row --------------------------------


def load_error(tmp_path, lines, **kwargs) -> str:
    path = write(tmp_path, lines)
    with pytest.raises(InvalidDataset) as error:
        load_dataset(path, **kwargs)
    message = str(error.value)
    assert str(path) in message
    return message


def test_unknown_style(tmp_path):
    lines = [HEADER, *rows("m1", GOOD), *rows("m2", GOOD, style="hasty")]
    message = load_error(tmp_path, lines)
    assert "movement 'm2'" in message and "row 7 (line 8)" in message and "'hasty'" in message


def test_unknown_weight(tmp_path):
    message = load_error(tmp_path, [HEADER, *rows("m1", GOOD, weight="medium")])
    assert "movement 'm1'" in message and "row 1 (line 2)" in message and "'medium'" in message


def test_non_increasing_time(tmp_path):
    lines = [HEADER, *rows("m1", GOOD)]
    lines[4] = "m1,p1,careful,light,0.0500,0.3"  # row 4 repeats row 3's time
    message = load_error(tmp_path, lines)
    assert "movement 'm1'" in message and "row 4 (line 5)" in message and "not after" in message


def test_nan_value(tmp_path):
    lines = [HEADER, *rows("m1", GOOD)]
    lines[3] = "m1,p1,careful,light,0.1000,nan"
    message = load_error(tmp_path, lines)
    assert "movement 'm1'" in message and "row 3 (line 4)" in message and "speed" in message


def test_not_a_number(tmp_path):
    lines = [HEADER, *rows("m1", GOOD)]
    lines[2] = "m1,p1,careful,light,abc,0.2"
    message = load_error(tmp_path, lines)
    assert "row 2 (line 3)" in message and "time 'abc' is not a number" in message


def test_negative_speed(tmp_path):
    lines = [HEADER, *rows("m1", GOOD), *rows("m2", [0.0, 0.1, -0.2, 0.1, 0.0])]
    message = load_error(tmp_path, lines)
    assert "movement 'm2'" in message and "row 9 (line 10)" in message and "negative" in message


def test_too_short_movement(tmp_path):
    lines = [HEADER, *rows("m1", GOOD), *rows("m2", [0.0, 0.1, 0.0])]
    message = load_error(tmp_path, lines)
    assert "movement 'm2'" in message and "row 7 (line 8)" in message and "3 sample(s)" in message


def test_missing_columns(tmp_path):
    message = load_error(tmp_path, ["movement_id,participant,time,speed", "m1,p1,0,0.1"])
    assert "line 1" in message and "style" in message and "weight" in message


def test_missing_speed_and_position(tmp_path):
    message = load_error(
        tmp_path, ["movement_id,participant,style,weight,time,x,y", "m,p,careful,light,0,1,2"]
    )
    assert "speed (or x, y, z)" in message


def test_rows_of_a_movement_must_be_contiguous(tmp_path):
    lines = [HEADER, *rows("m1", GOOD), *rows("m2", GOOD), *rows("m1", GOOD)]
    message = load_error(tmp_path, lines)
    assert "movement 'm1'" in message and "row 13 (line 14)" in message and "contiguous" in message


def test_style_may_not_change_within_a_movement(tmp_path):
    lines = [HEADER, *rows("m1", GOOD)]
    lines[5] = lines[5].replace("careful", "not_careful")
    message = load_error(tmp_path, lines)
    assert "movement 'm1'" in message and "row 5 (line 6)" in message and "differs" in message


def test_wrong_field_count(tmp_path):
    lines = [HEADER, *rows("m1", GOOD)]
    lines[2] += ",extra"
    assert "row 2 (line 3)" in load_error(tmp_path, lines)


def test_missing_file_and_broken_gzip(tmp_path):
    with pytest.raises(InvalidDataset, match="no such dataset file"):
        load_dataset(tmp_path / "absent.csv")
    broken = tmp_path / "broken.csv.gz"
    broken.write_bytes(gzip.compress(b"movement_id,participant\n")[:12])
    with pytest.raises(InvalidDataset, match="broken gzip"):
        load_dataset(broken)


def test_resampling_keeps_every_sample_of_a_file_written_with_six_decimals(tmp_path):
    # 26 periods of 1/22 s are written as 1.181818 s: a plain floor(duration / dt) made 26
    # intervals 25 and dropped the last sample of 457 of the 1001 shipped movements.
    dt = 1 / 22
    speed = np.sin(np.linspace(0.0, np.pi, 27)) + 0.01
    movement = Movement("m1", "p1", "careful", "light", np.arange(27) * dt, speed)
    path = tmp_path / "six_decimals.csv"
    write_dataset(path, [movement])
    assert "1.181818" in path.read_text()
    loaded = load_dataset(path).movements[0]
    resampled = loaded.resampled(dt)
    assert resampled.size == 27
    np.testing.assert_allclose(resampled, speed, atol=1e-5)


def test_no_shipped_movement_loses_a_sample_when_resampled(shipped):
    assert all(m.resampled(shipped.dt).size == m.time.size for m in shipped)
