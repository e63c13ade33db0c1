"""Every output the README and the docs quote is what gesto gives now (``quoted_outputs``): each
quoted region computed again from a live run, and each committed experiment run made again,
compared at the digits quoted."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

import tests.quoted_outputs as quoted

ROOT = Path(__file__).resolve().parents[1]
REGIONS = quoted.all_regions()


def test_every_region_has_a_source_and_every_source_is_quoted():
    assert set(REGIONS) == set(quoted.SOURCES), (
        f"regions without a source: {sorted(set(REGIONS) - set(quoted.SOURCES))}; sources "
        f"quoted nowhere: {sorted(set(quoted.SOURCES) - set(REGIONS))}")
    for name, (page, body) in REGIONS.items():
        assert body.strip(), f"{page.name}: region {name} is empty: run tests/quoted_outputs.py"


def test_the_comparison_is_at_the_digits_quoted():
    assert quoted.differences("Pearson 0.95, 12 of 12", "Pearson 0.96, 12 of 12") == []
    assert quoted.differences("Pearson 0.95", "Pearson 0.97")  # two units of the last digit
    assert quoted.differences("12 of 12 cells", "11 of 12 cells")  # counts exactly
    assert quoted.differences("1.5e-05 degrees", "1.6e-05 degrees") == []
    assert quoted.differences("1.5e-05 degrees", "1.8e-05 degrees")
    assert quoted.differences("| baxter | agrees |", "| baxter | disagrees |")
    assert quoted.differences("a\nb 1.0", "a\nb 1.0\nc")


def test_the_readme_quotes_the_request_it_shows():
    readme = (ROOT / "README.md").read_text()
    start = re.search(r"^START='(.*)'$", readme, re.M)
    assert start and json.loads(start[1]) == quoted.START
    assert '\\"target\\": [0.7, -0.3, 0.1]' in readme and '\\"style\\": \\"careful\\"' in readme
    assert " ".join(quoted.README_FILTER.split()) in " ".join(readme.split())


@pytest.mark.slow
@pytest.mark.parametrize("name", ["readme-target", "style-judge"])
def test_a_quoted_output_is_what_a_live_run_gives(name):
    page, body = REGIONS[name]
    problems = quoted.differences(body, quoted.SOURCES[name]())
    assert not problems, f"{page.name}, region {name}: {problems[:5]} (rerun " \
                         f"tests/quoted_outputs.py --write if the change is meant)"


def test_the_readme_example_lists_the_torque_overrun():
    _, body = REGIONS["readme-target"]
    answer = json.loads(body.split("```json\n")[1].split("```")[0])
    passed = answer["validation"]["median"]["limits_exceeded"]
    assert any(item["quantity"] == "effort" and item["ratio"] > 1 for item in passed)
    assert any(note.startswith(f"in simulation, {passed[0]['joint']} torque")
               for note in answer["warnings"])


@pytest.mark.parametrize("name", sorted(quoted.SECTIONS))
def test_a_quoted_section_is_the_committed_runs(name):
    page, body = REGIONS[name]
    assert body == quoted.SOURCES[name](), (
        f"{page.name}, region {name} is not results/{quoted.SECTIONS[name][0]}/summary.md's: "
        f"run tests/quoted_outputs.py --write")


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(quoted.RUNS))
def test_a_committed_experiment_run_is_what_a_live_run_gives(name, tmp_path):
    live = quoted.run_experiment(name, tmp_path)
    committed = ROOT / "results" / name / "summary.md"
    problems = quoted.differences(quoted.summary_text(committed), quoted.summary_text(live))
    assert not problems, (f"results/{name}/summary.md: {problems[:5]} (rerun "
                          f"tests/quoted_outputs.py --write if the change is meant)")
