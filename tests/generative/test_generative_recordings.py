"""generative.recordings: the public motion-capture layout, on a synthesized fixture."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from gesto.cli.main import main
from gesto.generative.dataset import Dataset, load_dataset, write_dataset
from gesto.generative.errors import InvalidDataset
from gesto.generative.recordings import (
    ANNOTATION,
    DT,
    RecordingsDataset,
    fill_gaps,
    load_annotation,
    load_any,
    load_recordings,
    movement_phases,
    sort_samples,
    transport_segment,
    trial_numbers,
)
from tests.generative.recording_fixture import write_fixture


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    fixture = write_fixture(tmp_path_factory.mktemp("recordings"))
    return fixture, load_recordings(fixture.mocap, progress=False)


def _layout(tmp_path, fixture, movement_id, name=None):
    """A one-participant, one-trial copy of a fixture file; returns (mocap dir, the file)."""
    source = fixture.files[movement_id]
    folder = tmp_path / "mocap" / source.parent.name
    folder.mkdir(parents=True)
    target = folder / (name or source.name)
    shutil.copyfile(source, target)
    return tmp_path / "mocap", target


def test_movements_and_labels_match_the_annotation(recorded):
    fixture, dataset = recorded
    assert isinstance(dataset, Dataset) and isinstance(dataset, RecordingsDataset)
    assert [m.movement_id for m in dataset] == sorted(fixture.truths)
    annotation = load_annotation()
    for movement in dataset:
        truth = fixture.truths[movement.movement_id]
        assert movement.participant == truth.participant
        assert (movement.style, movement.weight) == (truth.style, truth.weight)
        info = annotation[truth.trial]
        assert (movement.style, movement.weight) == (info.style, info.weight)
        np.testing.assert_allclose(movement.time, np.arange(movement.time.size) * DT)
        assert movement.position.shape == (movement.time.size, 3)
    assert dataset.dt == 1 / 22 and dataset.path == str(fixture.mocap)
    assert len(dataset.sha256) == 64
    report = dataset.report
    assert {f"p{s.participant[1:]}-t{s.trial:03d}": s.kind for s in report.skipped} == (
        fixture.skipped
    )
    assert report.reasons() == {"familiarization": 6, "occlusion": 1}
    assert "23 trial(s) used, 7 skipped (familiarization 6, occlusion 1)" in report.summary()
    assert not any("careful transports" in w for w in report.warnings)


def test_trial_selection_and_familiarization(recorded):
    fixture, _ = recorded
    dataset = load_recordings(
        fixture.mocap, trials=[1, 17], include_familiarization=True, progress=False
    )
    assert [m.movement_id for m in dataset] == [
        f"p0{p}-t{t:03d}" for p in (1, 2, 3) for t in (1, 17)
    ]
    assert {m.style for m in dataset} == {"not_careful"} and not dataset.report.skipped
    with pytest.raises(InvalidDataset, match="no trial 81"):
        load_recordings(fixture.mocap, trials=[81], progress=False)


def test_transports_match_the_ground_truth(recorded):
    fixture, dataset = recorded
    for movement in dataset:
        truth = fixture.truths[movement.movement_id]
        # rest_to_rest adds one sample at each end to the 5 % span: on average one period.
        assert abs(movement.duration - (truth.duration + DT)) <= 1.5 * DT, movement.movement_id
        assert movement.speed.max() == pytest.approx(truth.peak_speed, rel=0.05)
        assert movement.speed[0] < 0.1 * truth.peak_speed > movement.speed[-1]


def test_occlusions_are_filled_or_the_trial_skipped(recorded):
    fixture, dataset = recorded
    used = {u.movement_id: u for u in dataset.report.used}
    for movement_id, truth in fixture.truths.items():
        assert used[movement_id].markers == truth.markers
    # Dropped rows inside the transport, a long gap at rest: kept.
    assert {"p01-t022", "p01-t019"} <= set(used)
    # Marker 1 lost mid-transport: the whole trial uses marker 3.
    assert used["p03-t018"].markers == (3,)
    (skip,) = [s for s in dataset.report.skipped if s.kind == "occlusion"]
    assert (skip.participant, skip.trial, skip.file) == ("P02", 21, "P02/trial_21.csv")
    assert "inside the transport" in skip.reason


def test_fill_gaps_fills_short_gaps_only():
    time = np.arange(0.0, 3.0, 0.01)
    truth = np.stack([np.sin(time), np.cos(2 * time), time**2], axis=1)
    points = truth.copy()
    short, long, edge = (time > 0.5) & (time < 0.6), (time > 1.5) & (time < 1.9), time < 0.05
    points[short | long | edge] = np.nan
    filled = fill_gaps(time, points, max_gap=0.2)
    np.testing.assert_allclose(filled[short], truth[short], atol=2e-3)
    assert np.isnan(filled[long]).all() and np.isnan(filled[edge]).all()
    np.testing.assert_array_equal(filled[~(short | long | edge)], truth[~(short | long | edge)])


def test_sort_samples_orders_and_merges_repeated_stamps():
    time = np.array([2.0, 1.0, 1.0, 3.0])
    xyz = np.array([[2.0, 0, 0], [1.0, 0, 0], [np.nan, np.nan, np.nan], [3.0, 0, 0]])
    xyz2 = np.array([[2.0, 0, 0], [1.0, 0, 0], [1.5, 0, 0], [3.0, 0, 0]])
    sorted_time, markers = sort_samples(time, {1: xyz, 2: xyz2})
    np.testing.assert_array_equal(sorted_time, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(markers[1][:, 0], [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(markers[2][:, 0], [1.25, 2.0, 3.0])


def test_units_are_detected(recorded, tmp_path):
    _, dataset = recorded
    assert {u.units for u in dataset.report.used} == {"mm"}
    # Metres, in the capture frame: the fixture's origin is 1.1 m and 2.4 m away.
    assert 0.5 < np.abs(dataset.movements[0].position).max() < 5.0
    metres = write_fixture(tmp_path / "m", participants=("P01",), trials=(17, 18), units="m")
    in_metres = load_recordings(metres.mocap, progress=False)
    assert {u.units for u in in_metres.report.used} == {"m"}
    by_id = {m.movement_id: m for m in dataset}
    for movement in in_metres:
        np.testing.assert_allclose(movement.speed, by_id[movement.movement_id].speed, atol=1e-6)
    millimetres = write_fixture(tmp_path / "mm", participants=("P01",), trials=(17,))
    forced = load_recordings(millimetres.mocap, units="mm", progress=False)
    np.testing.assert_allclose(forced.movements[0].speed, by_id["p01-t017"].speed, atol=1e-9)
    with pytest.raises(InvalidDataset, match="implausible"):
        load_recordings(millimetres.mocap, units="m", progress=False)


def test_a_non_numeric_cell_names_file_row_and_column(recorded, tmp_path):
    fixture, _ = recorded
    mocap, path = _layout(tmp_path, fixture, "p01-t017")
    lines = path.read_text().splitlines()
    fields = lines[10].split(",")
    fields[7] = "abc"  # mkr2_y of data row 10 (line 11)
    lines[10] = ",".join(fields)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InvalidDataset) as error:
        load_recordings(mocap, progress=False)
    message = str(error.value)
    assert str(path) in message and "row 10 (line 11)" in message
    assert "column mkr2_y: 'abc' is not a number" in message


def test_empty_coordinates_are_missing_and_a_headerless_file_reads_the_same(recorded, tmp_path):
    fixture, dataset = recorded
    mocap, path = _layout(tmp_path, fixture, "p01-t017")
    lines = path.read_text().splitlines()
    for i in range(200, 205):  # marker 1 coordinates left empty for 5 samples
        fields = lines[i].split(",")
        fields[2:5] = ["", "", ""]
        lines[i] = ",".join(fields)
    path.write_text("\n".join(lines[1:]) + "\n")  # and no header line
    (movement,) = load_recordings(mocap, progress=False).movements
    reference = {m.movement_id: m for m in dataset}["p01-t017"]
    np.testing.assert_allclose(movement.speed, reference.speed, atol=0.01)


@pytest.mark.parametrize(
    ("damage", "text"),
    [
        ("no folders", "no participant folders"),
        ("no csv", "no CSV files"),
        ("missing column", "missing column(s) mkr3_z"),
        ("short row", "row 5 (line 6): 61 field(s), the header has 62"),
        ("not in annotation", "trial 99 (from the number in its name) is not in the annotation"),
        ("bad time", "column timestamp_yarp: 'nan' is not a finite number"),
    ],
)
def test_layout_errors(recorded, tmp_path, damage, text):
    fixture, _ = recorded
    mocap, path = _layout(tmp_path, fixture, "p01-t017")
    lines = path.read_text().splitlines()
    if damage == "no folders":
        shutil.rmtree(path.parent)
    elif damage == "no csv":
        path.rename(path.with_suffix(".txt"))
    elif damage == "missing column":
        column = lines[0].split(",").index("mkr3_z")
        lines = [
            ",".join(f for i, f in enumerate(line.split(",")) if i != column) for line in lines
        ]
    elif damage == "short row":
        lines[5] = lines[5].rsplit(",", 1)[0]
    elif damage == "not in annotation":
        path = path.rename(path.with_name("P01_trial99.csv"))
    elif damage == "bad time":
        fields = lines[3].split(",")
        fields[1] = "nan"
        lines[3] = ",".join(fields)
    if path.exists():
        path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InvalidDataset) as error:
        load_recordings(mocap, progress=False)
    assert text in str(error.value)


def test_a_trial_missing_from_the_annotation(recorded, tmp_path):
    fixture, _ = recorded
    mocap, path = _layout(tmp_path, fixture, "p01-t017")
    lines = ANNOTATION.read_text().splitlines()
    annotation = tmp_path / "annotation.csv"
    annotation.write_text("\n".join(line for line in lines if ",17," not in line) + "\n")
    with pytest.raises(InvalidDataset, match=r"trial 17 .* is not in the annotation") as error:
        load_recordings(mocap, annotation=annotation, progress=False)
    assert str(path) in str(error.value) and str(annotation) in str(error.value)


def test_a_warning_when_labels_look_shifted(recorded, tmp_path):
    fixture, _ = recorded
    swap = {",C,": ",NC,", ",NC,": ",C,"}
    lines = ANNOTATION.read_text().splitlines()
    for old, new in swap.items():  # one pass: NC -> C and C -> NC
        lines = [line.replace(old, new.lower()) for line in lines]
    annotation = tmp_path / "swapped.csv"
    annotation.write_text("\n".join(lines) + "\n")
    report = load_recordings(fixture.mocap, annotation=annotation, progress=False).report
    shifted = [w for w in report.warnings if "careful transports are not slower" in w]
    assert [w.split(":")[0] for w in shifted] == ["P01", "P02", "P03"]


def test_trial_numbers_from_names_or_natural_order():
    assert trial_numbers(["trial10", "trial2", "P3_trial1"]) == ([10, 2, 1], True)
    assert trial_numbers(["t0", "t1", "t2"]) == ([1, 2, 3], True)  # zero-based
    assert trial_numbers(["b10", "a", "b2"]) == ([3, 1, 2], False)  # one without a number
    assert trial_numbers(["P3_x", "P3_y"]) == ([1, 2], False)  # the same number


def test_segmentation_needs_three_phases():
    t = np.arange(0.0, 8.0, DT)

    def bump(centre, width, height):
        return height * np.exp(-0.5 * ((t - centre) / width) ** 2)

    speed = bump(1.5, 0.15, 1.0) + bump(4.0, 0.25, 0.6) + bump(6.5, 0.15, 0.9)
    speed += bump(2.7, 0.05, 0.03)  # a fidget while grasping: not a phase
    assert len(movement_phases(speed)) == 3
    segment = transport_segment(speed)
    assert 3.0 < segment.start * DT < 3.5 and 4.5 < (segment.stop - 1) * DT < 5.0
    assert speed[segment.start] < 0.05 * 0.6 <= speed[segment.start + 1]
    with pytest.raises(Exception, match="2 movement phase"):
        transport_segment(bump(1.5, 0.15, 1.0) + bump(4.0, 0.25, 0.6))


def test_load_any_picks_the_reader(recorded, tmp_path):
    fixture, dataset = recorded
    small = tmp_path / "small.csv"
    write_dataset(small, dataset.movements[:4])
    assert len(load_any(small)) == 4 and not hasattr(load_any(small), "report")
    mocap, _ = _layout(tmp_path, fixture, "p01-t017")
    assert [m.movement_id for m in load_any(mocap, progress=False)] == ["p01-t017"]


def test_dataset_command_converts_recordings(recorded, tmp_path, capsys):
    fixture, dataset = recorded
    out = tmp_path / "converted.csv.gz"
    argv = ["dataset", "--from-recordings", str(fixture.mocap), "--out", str(out)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "23 trial(s) used, 7 skipped (familiarization 6, occlusion 1)" in printed
    assert f"wrote {out}: 23 movements at 22 Hz" in printed
    converted = load_dataset(out)
    assert converted.dt == dataset.dt
    for mine, theirs in zip(dataset, converted, strict=True):
        assert (mine.movement_id, mine.participant, mine.style, mine.weight) == (
            theirs.movement_id,
            theirs.participant,
            theirs.style,
            theirs.weight,
        )
        np.testing.assert_allclose(theirs.time, mine.time, atol=1e-6)
        np.testing.assert_allclose(theirs.position, mine.position, atol=1e-5)
        np.testing.assert_allclose(theirs.speed, mine.speed, atol=5e-4)


def test_train_command_reads_a_recordings_folder(recorded, tmp_path, capsys):
    fixture, _ = recorded
    checkpoint = tmp_path / "recorded.pt"
    argv = ["train", "--data", str(fixture.mocap), "--out", str(checkpoint), "--quiet"]
    argv += ["--steps", "20", "--batch-size", "8"]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "23 trial(s) used" in printed and f"wrote {checkpoint}" in printed
    assert checkpoint.stat().st_size > 0
