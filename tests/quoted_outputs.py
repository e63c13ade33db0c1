"""What the README and the docs quote as gesto's output, computed from a live run, so that a
quoted number cannot go stale.

A page quotes an output in a region

    <!-- quoted: NAME -->
    ...
    <!-- /quoted -->

whose text ``SOURCES[NAME]`` computes from a live run: the README's start-to-target request
answered by the app, the style judge's accuracy, and sections of the experiment's
``summary.md``. The experiment's committed runs (``results/experiment*/``) are outputs too:
``RUNS`` says how each was made, and a live run must give the committed ``summary.md``.

    .venv/bin/python tests/quoted_outputs.py --write        # rerun everything, rewrite it
    .venv/bin/python tests/quoted_outputs.py --write --regions-only   # not the experiments

``tests/test_quoted_outputs.py`` runs them again and compares at the digits quoted: the words
exactly, each decimal number within one unit of its last digit (the torch draws differ across
CPUs in the seventh significant digit, which can move a rounding by one), each whole number
exactly.
"""

from __future__ import annotations

import json
import re
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
REGION = re.compile(r"(<!-- quoted: (?P<name>[\w./-]+) -->\n)(?P<body>.*?)(<!-- /quoted -->)",
                    re.S)
NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e[-+]?\d+)?(?![\w])")

# The README's start-to-target example: its request, and the jq filter that trims the answer.
START = {"right_s0": -0.06, "right_s1": 0.02, "right_e0": 0.1, "right_e1": 1.75,
         "right_w0": -0.02, "right_w1": -0.07, "right_w2": -0.71}
README_REQUEST = {"robot": "baxter", "start": START, "target": [0.7, -0.3, 0.1],
                  "style": "careful", "validate": True}
README_FILTER = ("{path: (.path | del(.hand, .start)), validation: {median: (.validation.median | "
                 "{pearson, peak_ratio, delay, limits_exceeded})}, legibility: {executed: "
                 ".legibility.executed}, warnings}")

# How each committed experiment run was made (the command docs/validation.md gives).
RUNS = {
    "experiment": {"modes": ("closest", "legible")},
    "experiment_panda_ur5e": {"modes": ("closest", "legible"), "robot_names": ["panda", "ur5e"]},
    "experiment_seed200": {"modes": ("closest", "legible"), "seed": 200},
}


# --- comparing ------------------------------------------------------------------------------


def differences(quoted: str, live: str) -> list[str]:
    """Where ``quoted`` is not ``live`` at the digits quoted: words exactly, a decimal within
    one unit of its last digit, a whole number exactly."""
    words_q, words_l = NUMBER.sub("#", quoted), NUMBER.sub("#", live)
    if words_q != words_l:
        for line_q, line_l in zip(words_q.splitlines(), words_l.splitlines(), strict=False):
            if line_q != line_l:
                return [f"the words differ: {line_q.strip()!r} against the live "
                        f"{line_l.strip()!r}"]
        return [f"the text differs in length: {len(words_q.splitlines())} lines against the "
                f"live {len(words_l.splitlines())}"]
    out = []
    for q, v in zip(NUMBER.findall(quoted), NUMBER.findall(live), strict=True):
        mantissa = q.split("e")[0]
        decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
        exponent = int(q.split("e")[1]) if "e" in q else 0
        unit = 10.0 ** (exponent - decimals)
        if decimals == 0 and "e" not in q:
            if q != v:
                out.append(f"{q} is {v} now")
        elif abs(float(q) - float(v)) > unit * (1 + 1e-9):
            out.append(f"{q} is {v} now (more than one unit of its last digit)")
    return out


def regions(page: Path) -> dict[str, str]:
    return {m["name"]: m["body"] for m in REGION.finditer(page.read_text())}


def all_regions() -> dict[str, tuple[Path, str]]:
    found = {}
    for page in PAGES:
        for name, body in regions(page).items():
            found[name] = (page, body)
    return found


def write_regions(texts: dict[str, str]) -> None:
    for page in PAGES:
        text = page.read_text()

        def replace(match):
            name = match["name"]
            return match[1] + texts[name] + match[4] if name in texts else match[0]

        new = REGION.sub(replace, text)
        if new != text:
            page.write_text(new)
            print(f"rewrote {page.relative_to(ROOT)}")


# --- the README's example ------------------------------------------------------------------


def _rounded(value, digits: int = 4):
    """``value`` with every float to ``digits`` significant digits."""
    if isinstance(value, float):
        return float(f"{value:.{digits}g}")
    if isinstance(value, dict):
        return {k: _rounded(v, digits) for k, v in value.items()}
    if isinstance(value, list):
        return [_rounded(v, digits) for v in value]
    return value


def compact_json(value, indent: int = 0, width: int = 96) -> str:
    """JSON as people write it in a README: a value on one line when it fits, else broken
    into one key or item a line."""
    flat = json.dumps(value)
    if len(flat) + indent <= width or not isinstance(value, dict | list) or not value:
        return flat
    pad = " " * (indent + 2)
    if isinstance(value, dict):
        items = [f"{pad}{json.dumps(k)}: {compact_json(v, indent + 2, width)}"
                 for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + " " * indent + "}"
    items = [pad + compact_json(v, indent + 2, width) for v in value]
    return "[\n" + ",\n".join(items) + "\n" + " " * indent + "]"


def readme_answer() -> dict:
    """The README's request answered by the app (the shipped model), trimmed as its jq filter
    does."""
    from fastapi.testclient import TestClient

    from gesto.service.app import create_app

    with TestClient(create_app(wait=True)) as client:
        response = client.post("/v1/trajectories", json=README_REQUEST)
    response.raise_for_status()
    body = response.json()
    median = body["validation"]["median"]
    return {
        "path": {k: v for k, v in body["path"].items() if k not in ("hand", "start")},
        "validation": {"median": {k: median[k] for k in ("pearson", "peak_ratio", "delay",
                                                         "limits_exceeded")}},
        "legibility": {"executed": body["legibility"]["executed"]},
        "warnings": body["warnings"],
        "_first_point": body["trajectory"]["positions"][0],
        "_joints": body["trajectory"]["joint_names"],
    }


def readme_target() -> str:
    answer = readme_answer()
    first = dict(zip(answer.pop("_joints"), answer.pop("_first_point"), strict=True))
    off = max(abs(first[name] - value) for name, value in START.items())
    if off > 1e-9:
        raise AssertionError(f"the trajectory starts {off:.3g} rad from `start`")
    shown = _rounded(answer)
    median = answer["validation"]["median"]
    path = answer["path"]
    executed = answer["legibility"]["executed"]
    reads = all(p is not None and p >= 0.5 for p in executed.values())
    lines = ["```json", compact_json(shown), "```", "",
             "- The trajectory's first point (`path.start`, left out above) equals `start` to "
             "1e-9 rad.",
             f"- The hand goes {path['length']:.2f} m to the target, its orientation held to "
             f"{path['tilt']:.1e} degrees.",
             f"- No joint steps more than {path['largest_joint_step']:.3f} rad between IK "
             f"nodes.",
             f"- In simulation, the arm follows the planned speed with Pearson "
             f"{median['pearson']:.2f}, and the executed movement "
             f"{'still reads' if reads else 'no longer reads'} as careful to both judges."]
    for item in median["limits_exceeded"]:
        what = {"effort": "torque", "velocity": "velocity", "position": "position"}
        size = (f"{item['ratio']:.2f} of its limit" if item["ratio"] is not None
                else f"{item['excess']:.3g} rad past its limit")
        lines.append(f"- On the way, {item['joint']}'s {what[item['quantity']]} reaches {size}: "
                     f"`limits_exceeded` lists it and a warning says what it means for the "
                     f"real arm.")
    return "\n".join(lines) + "\n"


# --- the style judge --------------------------------------------------------------------------


def style_judge() -> str:
    from gesto.generative.style_judge import evaluate_judge

    result = evaluate_judge()
    lines = ["| split | judge accuracy | classifier accuracy | agreement |", "|---|---|---|---|"]
    for part in ("validation", "test"):
        lines.append(f"| {part} | {result[f'judge_{part}_accuracy']:.3f} | "
                     f"{result[f'classifier_{part}_accuracy']:.3f} | "
                     f"{result[f'{part}_agreement']:.3f} |")
    return "\n".join(lines) + "\n"


# --- the experiment -------------------------------------------------------------------------


def run_experiment(name: str, out: Path) -> Path:
    """The committed run ``name`` of ``RUNS``, made again into ``out``; its summary's path."""
    from gesto import experiment
    from gesto.generative import CarefulnessClassifier, Sampler
    from gesto.generative.style_judge import StyleJudge
    from gesto.service.resources import single_threaded_kernels

    single_threaded_kernels()  # as `gesto experiment` runs
    options = dict(RUNS[name])
    result = experiment.run(out, Sampler.load(), CarefulnessClassifier.load(),
                            judge=StyleJudge.shipped(), **options)
    return result["files"]["summary"]


def summary_text(path: Path) -> str:
    """A summary.md without its wall time (how long the run took is not an output)."""
    return re.sub(r"seed (\d+), \d+ s\.", r"seed \1.", Path(path).read_text())


def section(text: str, heading: str | None, table_only: bool) -> str:
    """The part of a summary.md under ``heading`` (None: before the first "## "), up to the
    next heading; its first table alone if ``table_only``."""
    parts = re.split(r"^## ", text, flags=re.M)
    if heading is None:
        body = parts[0].split("\n", 1)[1]
    else:
        body = next(p.split("\n", 1)[1] for p in parts[1:] if p.startswith(heading))
    if table_only:
        rows = [line for line in body.splitlines() if line.startswith("|")]
        return "\n".join(rows) + "\n"
    body = body.split("\nFigures: ")[0]  # the run's figure files: not the docs' business
    return body.strip("\n") + "\n"


# NAME -> (run, heading, table only): a section of a committed run's summary.md.
SECTIONS = {
    "experiment/medians": ("experiment", None, True),
    "experiment/findings": ("experiment", "The paper's real-robot findings", True),
    "experiment/legibility": ("experiment", "Legibility", False),
    "experiment_panda_ur5e/medians": ("experiment_panda_ur5e", None, True),
    "experiment_panda_ur5e/legibility": ("experiment_panda_ur5e", "Legibility", False),
    "experiment_seed200/legibility": ("experiment_seed200", "Legibility", False),
}


def section_source(name: str) -> Callable[[], str]:
    run, heading, table_only = SECTIONS[name]
    return lambda: section(summary_text(ROOT / "results" / run / "summary.md"), heading,
                           table_only)


SOURCES: dict[str, Callable[[], str]] = {
    "readme-target": readme_target,
    "style-judge": style_judge,
    **{name: section_source(name) for name in SECTIONS},
}


def write(runs: bool = True) -> None:
    import shutil

    import torch

    torch.set_num_threads(1)
    for name in RUNS if runs else ():
        out = ROOT / "results" / name
        with tempfile.TemporaryDirectory() as folder:
            run_experiment(name, Path(folder))
            out.mkdir(parents=True, exist_ok=True)
            for produced in Path(folder).iterdir():
                shutil.copy2(produced, out / produced.name)
        print(f"rewrote results/{name}/")
    write_regions({name: source() for name, source in SOURCES.items()})


if __name__ == "__main__":
    if sys.argv[1:] not in (["--write"], ["--write", "--regions-only"]):
        sys.exit(__doc__)
    write(runs="--regions-only" not in sys.argv)
