"""Against a live server: a client generated from the committed spec, and a schemathesis fuzz
run that must find no 5xx and no response that breaks the spec."""

import importlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from service.localserver import serve

ROOT = Path(__file__).parents[2]


KEY = "live-test-key"


@pytest.fixture(scope="module")
def live(model_path):
    """A server with an API key: the spec declares its security schemes, and a fuzzer checks
    that requests without (or with a wrong) key are refused."""
    env = {"GESTO_MAX_BODY_BYTES": "100000", "GESTO_API_KEYS": KEY}
    with serve(model_path, env=env) as (url, _):
        yield url


def test_generated_client_plans_a_trajectory(live, tmp_path):
    tool = Path(sys.executable).with_name("openapi-python-client")
    env = {"PATH": f"{Path(sys.executable).parent}:/usr/bin:/bin"}
    subprocess.run([str(tool), "generate", "--path", str(ROOT / "openapi" / "openapi.json"),
                    "--output-path", str(tmp_path / "client")], check=True, env=env,
                   capture_output=True)
    sys.path.insert(0, str(tmp_path / "client"))
    try:
        client_module = importlib.import_module("gesto_client")
        plan = importlib.import_module("gesto_client.api.trajectories.plan_trajectory")
        models = importlib.import_module("gesto_client.models")
        client = client_module.AuthenticatedClient(base_url=live, token=KEY, timeout=60.0)
        request = models.TrajectoryRequest.from_dict(
            {"robot": "icub", "plane": "frontal", "style": "not_careful", "seed": 2,
             "repetitions": 2})
        response = plan.sync(client=client, body=request)
        assert isinstance(response, models.TrajectoryResponse), response
        assert response.robot == "icub"
        assert len(response.trajectory.joint_names) == 10
        assert len(response.validation.repetitions) == 2
        missing = plan.sync_detailed(client=client, body=models.TrajectoryRequest.from_dict(
            {"robot": "r2d2", "plane": "frontal", "style": "careful"}))
        assert missing.status_code == 404
    finally:
        sys.path.remove(str(tmp_path / "client"))
        for name in [m for m in sys.modules if m.startswith("gesto_client")]:
            del sys.modules[name]
        shutil.rmtree(tmp_path / "client", ignore_errors=True)


def test_fuzz_finds_no_server_error_and_no_spec_break(live, tmp_path):
    """schemathesis (its CLI: its pytest plugin does not run under this pytest) over every
    operation with all of its checks (server errors, status codes, content types, response
    schemas, negative data rejected, valid data accepted, authentication enforced, ...):
    examples, coverage, fuzzing and stateful phases, seeded. One exception, in
    ``schemathesis.toml`` beside this file: a 422 counts as accepting valid data on the
    operations whose feasibility depends on the arm's geometry (a target out of reach). A longer
    run: bench/fuzz.py."""
    tool = Path(sys.executable).with_name("schemathesis")
    run = subprocess.run(
        [str(tool), "--config-file", str(Path(__file__).with_name("schemathesis.toml")),
         "run", f"{live}/openapi.json", "--checks", "all",
         "--phases", "examples,coverage,fuzzing,stateful", "--max-examples", "12",
         "--seed", "0", "--request-timeout", "60", "--report-dir", str(tmp_path),
         "-H", f"X-API-Key: {KEY}"],
        capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert run.returncode == 0, run.stdout[-4000:]
    assert " passed" in run.stdout and "failures" not in run.stdout.split("SUMMARY")[-1]


def test_example_batch_script_writes_every_result(live, tmp_path):
    out = tmp_path / "results.jsonl"
    run = subprocess.run([sys.executable, str(ROOT / "examples" / "batch.py"), "--url", live,
                          "--count", "6", "--batch", "4", "--out", str(out),
                          "--api-key", KEY],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    lines = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(lines) == 6 and all(line["ok"] for line in lines)
    assert {line["request"]["robot"] for line in lines} == {"baxter", "icub"}
    assert "6 planned, 0 failed" in run.stdout


def test_example_shelves_script_chains_movements(live, tmp_path):
    """The glass round three shelves on both robots, over HTTP: each leg starts where the last
    ended (the script asserts it to 1e-9 rad), and the figure is a PNG matplotlib reads back."""
    out = tmp_path / "shelves.png"
    run = subprocess.run([sys.executable, str(ROOT / "examples" / "shelves.py"), "--url", live,
                          "--out", str(out), "--api-key", KEY],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr + run.stdout
    assert run.stdout.count(" leg ") == 8
    import matplotlib.image

    image = matplotlib.image.imread(out)
    assert image.shape[0] > 100 and image.std() > 0.01
