"""A real server with GESTO_ROBOTS_DIR: a good user spec is served beside the shipped robots,
bad ones are left out, named by /readyz and logged, and never stop the others."""

import json
import shutil
import urllib.error
import urllib.request
from pathlib import Path

import yaml

from tests.localserver import serve

EXAMPLE = Path(__file__).parents[1] / "robots" / "specs" / "ur5.yaml"


def _get(url):
    try:
        with urllib.request.urlopen(url, timeout=60) as response:
            return response.status, json.loads(response.read())
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read())


def _post(url, body):
    request = urllib.request.Request(url, data=json.dumps(body).encode(),
                                     headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=120) as response:
            return response.status, json.loads(response.read())
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read())


def _variant(folder: Path, name: str, edit) -> None:
    data = yaml.safe_load(EXAMPLE.read_text())
    data["name"] = name
    edit(data)
    (folder / f"{name}.yaml").write_text(yaml.safe_dump(data, sort_keys=False))


def test_user_robots_are_served_and_bad_specs_reported(model_path, tmp_path):
    folder = tmp_path / "robots"
    folder.mkdir()
    shutil.copy(EXAMPLE, folder / "ur5.yaml")
    # Reads, but its sagittal line is longer than the arm reaches from its start.
    _variant(folder, "far", lambda d: d["planes"]["sagittal"].update(length=1.8))
    # Does not read: a negative limit.
    _variant(folder, "broken", lambda d: d["joints"][3].update(effort=-28.0))
    log = tmp_path / "server.log"
    env = {"GESTO_ROBOTS_DIR": str(folder), "GESTO_LOG_LEVEL": "info"}
    with serve(model_path, env=env, log=log) as (url, _):
        status, ready = _get(f"{url}/readyz")
        assert status == 200 and ready["status"] == "ready"
        assert ready["robots"] == ["baxter", "icub", "panda", "ur5", "ur5e"]
        problems = {Path(p["file"]).name: p for p in ready["spec_problems"]}
        assert set(problems) == {"far.yaml", "broken.yaml"}
        assert problems["far.yaml"]["field"] == "planes.sagittal.length"
        assert "1.8 m is not reachable" in problems["far.yaml"]["problem"]
        assert problems["broken.yaml"]["field"] == "joints[3].effort"

        status, listed = _get(f"{url}/v1/robots")
        assert [r["name"] for r in listed["robots"]] == ["baxter", "icub", "panda", "ur5",
                                                         "ur5e"]
        status, body = _post(f"{url}/v1/trajectories",
                             {"robot": "ur5", "plane": "oblique", "style": "careful",
                              "repetitions": 1})
        assert status == 200, body
        assert len(body["trajectory"]["joint_names"]) == 6
        assert body["validation"]["median"]["pearson"] > 0.9
        status, body = _post(f"{url}/v1/trajectories",
                             {"robot": "far", "plane": "frontal", "style": "careful"})
        assert status == 404 and "far" in body["detail"]
    text = log.read_text()
    assert "robot spec left out" in text and "far.yaml" in text and "broken.yaml" in text
